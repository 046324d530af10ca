/* The C side of the SDK: a C99 program against rtgs-vp-driver (pkg-config) that includes the
 * driver, the register map and the block layouts. Without a device it only shows what it
 * compiled against; the driver calls themselves need a port (the platform, or hardware). */
#include <stdio.h>

#include <rtgs/driver/rtgs_driver.h>
#include <rtgs/rtgs_blocks.h>
#include <rtgs/rtgs_regs.h>

int main(void) {
  rtgs_pose_block pose = {0};
  pose.magic = RTGS_POSE_BLOCK_MAGIC;
  printf("register map 0x%08x, block layouts v%u, pose block %u bytes (T_cw at %u), flags at 0x%x\n",
         (unsigned)RTGS_REGMAP_VERSION, (unsigned)RTGS_BLOCKS_VERSION, (unsigned)sizeof pose,
         (unsigned)RTGS_POSE_BLOCK_OFF_T_CW, (unsigned)RTGS_FLAGS_BASE);
  /* Without rtgs_init every call says so. */
  printf("RTGS_check_status without init: %s\n", rtgs_strerror(RTGS_check_status(0, false)));
  return 0;
}
