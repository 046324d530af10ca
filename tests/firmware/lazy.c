/* A firmware plug-in that never writes Input_done (tests/e2e/serve_firmware.sh: the device's
 * watchdog must name it). */
#include <rtgs/firmware/rtgs_firmware.h>

static int run_frame(const rtgs_fw_sm* sm, const rtgs_sm_frame* f) {
  (void)f;
  sm->compute(sm->ctx, "lazy.nothing", 100.0);
  return 0; /* "done", without a single flag */
}
static const rtgs_fw_plugin kPlugin = {.abi_version = RTGS_FW_ABI_VERSION, .name = "lazy", .run_frame = run_frame};
__attribute__((visibility("default"))) const rtgs_fw_plugin* rtgs_firmware_plugin(void) { return &kPlugin; }
