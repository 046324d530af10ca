/* A firmware plug-in whose keyframe insertion leaves no Gaussian store behind (the run must
 * fail naming it; tests/e2e/run_firmware.sh). Its Steps 1-2 are the built-in ones. */
#include <string.h>

#include <rtgs/firmware/rtgs_firmware.h>

static int preprocess(const rtgs_fw_sm* sm, const rtgs_sm_frame* f, uint32_t it) {
  (void)f;
  return sm->preprocess_builtin(sm->ctx, it);
}
static int insert(const rtgs_fw_sm* sm, const rtgs_fw_insert* in) {
  static const char junk[16] = "not a store";
  return sm->mem_write(sm->ctx, in->out_addr, junk, sizeof junk);
}
static const rtgs_fw_plugin kPlugin = {
    .abi_version = RTGS_FW_ABI_VERSION, .name = "bad_insert", .preprocess = preprocess, .insert = insert};
__attribute__((visibility("default"))) const rtgs_fw_plugin* rtgs_firmware_plugin(void) { return &kPlugin; }
