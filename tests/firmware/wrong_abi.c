/* A firmware plug-in built for another ABI version (it must be refused at load time). */
#include <rtgs/firmware/rtgs_firmware.h>

static const rtgs_fw_plugin kPlugin = {.abi_version = 99u, .name = "future"};
__attribute__((visibility("default"))) const rtgs_fw_plugin* rtgs_firmware_plugin(void) { return &kPlugin; }
