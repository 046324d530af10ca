/* An SM firmware plug-in built outside rtgs-vp (rtgs/firmware/rtgs_firmware.h): Steps 1-2 as
 * a bookkeeping kernel of its own around the built-in preprocessing and sorting, and its own
 * frame loop with a pruning step that keeps every Gaussian, a pruning of its own for SLAM
 * tracking frames (the lowest-scoring 5 %), and the built-in keyframe insertion after a
 * bookkeeping kernel. Load it with
 *   rtgs-vp serve --socket PATH --firmware ./libown_loop.so      (its frame loop)
 *   rtgs-vp run --firmware ./libown_loop.so      (its Steps 1-2, pruning and insertion in SLAM) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <rtgs/firmware/rtgs_firmware.h>
#include <rtgs/rtgs_regs.h>

static int follow_device(const rtgs_fw_sm* sm, uint32_t it) {
  /* Next iteration (CUR_ITER past `it` while EXECUTING) or the frame's end (IDLE). CUR_ITER
   * first: the device publishes the final CUR_ITER together with IDLE. */
  const uint64_t deadline = sm->now_ns(sm->ctx) + 10000000ull;
  for (;;) {
    const uint32_t cur = sm->reg_read(sm->ctx, RTGS_REG_CUR_ITER);
    const uint32_t st = sm->reg_read(sm->ctx, RTGS_REG_STATUS);
    if (st == RTGS_STATE_ERROR) return -1;
    if (st == RTGS_STATE_IDLE) return 0;
    if (cur > it && st == RTGS_STATE_EXECUTING) return 1;
    if (sm->now_ns(sm->ctx) >= deadline) return -1;
    sm->wait_ns(sm->ctx, 200);
  }
}

static int preprocess(const rtgs_fw_sm* sm, const rtgs_sm_frame* f, uint32_t it) {
  (void)f;
  sm->compute(sm->ctx, "own_loop.bookkeeping", 250.0); /* this firmware's own work */
  return sm->preprocess_builtin(sm->ctx, it);
}

static int cmp_float(const void* a, const void* b) {
  const float x = *(const float*)a, y = *(const float*)b;
  return (x > y) - (x < y);
}

/* Pruning of a SLAM tracking frame (`run`, adaptive pruning on): after the first iteration's
 * gradients, mask the lowest-scoring 5 % of the still-rendered Gaussians for the rest of the
 * frame. The mask (one byte per Gaussian) and the PEs' scores are in shared memory. */
static int prune(const rtgs_fw_sm* sm, const rtgs_sm_frame* f, uint32_t it) {
  uint8_t* mask;
  float *score, *live;
  uint32_t i, n = f->gaussians, m = 0, cut, masked = 0;
  float threshold;
  if (it != 0 || !f->mask_addr || !f->score_addr || n == 0) return 0;
  mask = (uint8_t*)malloc(n);
  score = (float*)malloc((size_t)n * sizeof(float));
  live = (float*)malloc((size_t)n * sizeof(float));
  if (!mask || !score || !live || sm->mem_read(sm->ctx, f->mask_addr, mask, n) ||
      sm->mem_read(sm->ctx, f->score_addr, score, (size_t)n * sizeof(float))) {
    free(mask); free(score); free(live);
    return 1;
  }
  for (i = 0; i < n; ++i)
    if (mask[i]) live[m++] = score[i];
  cut = m / 20;
  if (cut > 0) {
    qsort(live, m, sizeof(float), cmp_float);
    threshold = live[cut - 1];
    for (i = 0; i < n && masked < cut; ++i)
      if (mask[i] && score[i] <= threshold) {
        mask[i] = 0;
        ++masked;
      }
    sm->mem_write(sm->ctx, f->mask_addr, mask, n);
  }
  sm->compute(sm->ctx, "own_loop.prune", 2.0 * (double)n); /* ~2 ns per Gaussian on the SMs */
  free(mask); free(score); free(live);
  return 0;
}

static int run_frame(const rtgs_fw_sm* sm, const rtgs_sm_frame* f) {
  uint32_t it;
  char line[128];
  for (it = 0;; ++it) {
    int next;
    if (preprocess(sm, f, it) != 0) return 1;
    sm->write_flag(sm->ctx, RTGS_FLAG_INPUT_DONE, it);
    if (sm->wait_flag(sm->ctx, RTGS_FLAG_GRADIENT_READY, it) != RTGS_FW_FLAG_OK) {
      snprintf(line, sizeof line, "frame %u iteration %u: gradient_ready did not come", f->frame_id, it);
      sm->log(sm->ctx, 3, line);
      return 2;
    }
    if (!f->keyframe && !f->render_only) {
      sm->compute(sm->ctx, "own_loop.prune", 100.0); /* keeps every Gaussian */
      sm->write_flag(sm->ctx, RTGS_FLAG_PRUNING_DONE, it);
    }
    next = follow_device(sm, it);
    if (next <= 0) {
      snprintf(line, sizeof line, "frame %u done after %u iteration(s)", f->frame_id, it + 1);
      sm->log(sm->ctx, 0, line);
      return next < 0 ? 3 : 0;
    }
  }
}

/* Keyframe insertion: the built-in one, with a bookkeeping kernel of its own before it. */
static int insert(const rtgs_fw_sm* sm, const rtgs_fw_insert* in) {
  (void)in;
  sm->compute(sm->ctx, "own_loop.insert_bookkeeping", 500.0);
  return sm->insert_builtin(sm->ctx);
}

static const rtgs_fw_plugin kPlugin = {
    .abi_version = RTGS_FW_ABI_VERSION,
    .name = "own_loop",
    .preprocess = preprocess,
    .prune = prune,
    .run_frame = run_frame,
    .insert = insert,
};

__attribute__((visibility("default"))) const rtgs_fw_plugin* rtgs_firmware_plugin(void) { return &kPlugin; }
