/* The SM firmware plug-in ABI (C99): SM kernels built outside rtgs-vp, loaded with
 * `--firmware lib.so`. The SM stand-in calls the plug-in for each frame's SM side; the
 * plug-in reaches memory, the RTGS registers, the flag buffers and SM time only through
 * rtgs_fw_sm, so everything it does is a timed transaction of the SMs. docs/firmware.md. */
#ifndef RTGS_FIRMWARE_H
#define RTGS_FIRMWARE_H

#include <stddef.h>
#include <stdint.h>

#include "rtgs/driver/rtgs_wire.h" /* rtgs_sm_frame: what the frame's SM side is to do */

#ifdef __cplusplus
extern "C" {
#endif

#define RTGS_FW_ABI_VERSION 1u

/* Results of wait_flag. */
enum { RTGS_FW_FLAG_OK = 0, RTGS_FW_FLAG_TIMEOUT = 1, RTGS_FW_FLAG_WRONG_FRAME = 2 };

/* A keyframe's Gaussian insertion (SLAM runs): new Gaussians from its colour and depth. */
typedef struct rtgs_fw_insert {
  uint64_t obs_addr;     /* the keyframe's observation (rtgs_observation_header, colour, depth) */
  uint64_t out_addr;     /* where the new Gaussians go: a Gaussian store image (rtgs_store_header) */
  uint64_t out_bytes;    /* its capacity */
  uint32_t width, height;
  float fx, fy, cx, cy;
  float T_cw[16];        /* the keyframe's world-to-camera pose, row-major */
  float exp_a, exp_b;    /* its exposure */
  uint32_t downsample;   /* keep about one valid pixel in this many */
  float point_size;      /* initial scale parameter (Dataset.point_size) */
  uint32_t sh_degree, isotropic; /* the map's layout: the store image must have it */
} rtgs_fw_insert;

/* What the SM stand-in offers a plug-in (valid during the call it is passed to). */
typedef struct rtgs_fw_sm {
  void* ctx;
  /* Timed transactions of the SMs on the SoC interconnect; 0 ok, -1 error response. */
  int (*mem_read)(void* ctx, uint64_t addr, void* dst, size_t len);
  int (*mem_write)(void* ctx, uint64_t addr, const void* src, size_t len);
  /* RTGS register (offset in REGS, rtgs_regs.h); a timed read. */
  uint32_t (*reg_read)(void* ctx, uint32_t offset);
  /* SM busy time of a kernel (it shows in the timeline and the SM statistics). */
  void (*compute)(void* ctx, const char* kernel, double ns);
  void (*wait_ns)(void* ctx, uint64_t ns);
  uint64_t (*now_ns)(void* ctx);
  /* Write the flag at flag_offset (RTGS_FLAG_*) for this frame's sequence number and the
   * iteration: payload first, sequence number last. 0 ok. */
  int (*write_flag)(void* ctx, uint32_t flag_offset, uint32_t iteration);
  /* Poll the flag until it carries this frame's sequence number and the iteration, up to the
   * configured flag timeout (sim.flag_timeout_us). RTGS_FW_FLAG_*. */
  int (*wait_flag)(void* ctx, uint32_t flag_offset, uint32_t iteration);
  /* The built-in Steps 1-2 for the iteration (project the store for the frame's camera, or the
   * pose block's pose; sort; write the sorted-Gaussian block). 0 ok, -1 failed (logged). */
  int (*preprocess_builtin)(void* ctx, uint32_t iteration);
  /* Log a line (level 0 debug, 1 info, 2 warning, 3 error) under the plug-in's name. */
  void (*log)(void* ctx, int level, const char* msg);
  /* The built-in insertion for the keyframe of an insert call: writes its store image at
   * out_addr. 0 ok, -1 failed (logged; also outside an insert call). */
  int (*insert_builtin)(void* ctx);
} rtgs_fw_sm;

/* A plug-in. Every callback may be NULL: the built-in one is used instead. */
typedef struct rtgs_fw_plugin {
  uint32_t abi_version; /* RTGS_FW_ABI_VERSION: another value is refused at load time */
  const char* name;     /* for logs and errors */
  /* Steps 1-2 of one iteration: write the sorted-Gaussian block. 0 ok; else the frame fails. */
  int (*preprocess)(const rtgs_fw_sm* sm, const rtgs_sm_frame* f, uint32_t iteration);
  /* After gradient_ready on a tracking frame, before pruning_done. 0 ok; else the frame fails. */
  int (*prune)(const rtgs_fw_sm* sm, const rtgs_sm_frame* f, uint32_t iteration);
  /* The frame's whole SM side (flags included), instead of the built-in loop around
   * preprocess and prune. Returns 0 when the frame went through. */
  int (*run_frame)(const rtgs_fw_sm* sm, const rtgs_sm_frame* f);
  /* A keyframe's Gaussian insertion (run): write the new Gaussians as a store image of the
   * map's layout at out_addr. 0 ok; else the run fails. */
  int (*insert)(const rtgs_fw_sm* sm, const rtgs_fw_insert* in);
} rtgs_fw_plugin;

/* The symbol a plug-in exports. */
typedef const rtgs_fw_plugin* (*rtgs_firmware_plugin_fn)(void);
#define RTGS_FIRMWARE_PLUGIN_SYMBOL "rtgs_firmware_plugin"

#ifdef __cplusplus
}
#endif
#endif /* RTGS_FIRMWARE_H */
