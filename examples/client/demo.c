/* The demo application (demo.h): a driver program that uses only the C driver, the port and
 * the generated layouts. */
#include "demo.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <rtgs/rtgs_blocks.h>
#include <rtgs/rtgs_regs.h>

/* This program's DRAM layout (outside the FLAGS / DESC carve-outs). */
#define STORE_ADDR 0x00100000ull
#define BLOCK_ADDR 0x01000000ull
#define BLOCK_BYTES (16u << 20)
#define IMAGE_ADDR 0x02000000ull
#define STATS_ADDR 0x03000000ull
#define STATS_BYTES (1u << 20)

static uint32_t lcg(uint32_t* s) {
  *s = *s * 1664525u + 1013904223u;
  return *s >> 8;
}
static float unit(uint32_t* s) { return (float)lcg(s) / 16777216.0f; }

/* The Gaussian store image (rtgs_store_header, then xyz, f_dc, f_rest (none: degree 0),
 * opacity, scaling, rotation arrays): a slab of random Gaussians 2-3 m in front of the camera. */
static uint8_t* make_store(int n, size_t* bytes) {
  const size_t per = 3 + 3 + 1 + 3 + 4;
  uint8_t* img;
  float *xyz, *dc, *op, *sc, *rot;
  rtgs_store_header h;
  uint32_t seed = 12345u;
  int i;
  *bytes = sizeof h + (size_t)n * per * 4;
  img = (uint8_t*)calloc(1, *bytes);
  if (!img) return NULL;
  h.magic = RTGS_STORE_HEADER_MAGIC;
  h.n = (uint32_t)n;
  h.sh_degree = 0;
  h.isotropic = 0;
  memcpy(img, &h, sizeof h);
  xyz = (float*)(img + sizeof h);
  dc = xyz + 3 * n;
  op = dc + 3 * n; /* f_rest is empty at degree 0 */
  sc = op + n;
  rot = sc + 3 * n;
  for (i = 0; i < n; ++i) {
    xyz[3 * i + 0] = (unit(&seed) - 0.5f) * 2.4f;
    xyz[3 * i + 1] = (unit(&seed) - 0.5f) * 1.8f;
    xyz[3 * i + 2] = 2.0f + unit(&seed);
    dc[3 * i + 0] = unit(&seed) * 2.0f - 1.0f;
    dc[3 * i + 1] = unit(&seed) * 2.0f - 1.0f;
    dc[3 * i + 2] = unit(&seed) * 2.0f - 1.0f;
    op[i] = unit(&seed) * 4.0f - 1.0f;
    sc[3 * i + 0] = logf(0.01f + 0.04f * unit(&seed));
    sc[3 * i + 1] = logf(0.01f + 0.04f * unit(&seed));
    sc[3 * i + 2] = logf(0.01f + 0.04f * unit(&seed));
    rot[4 * i + 0] = 1.0f;
    rot[4 * i + 1] = unit(&seed) - 0.5f;
    rot[4 * i + 2] = unit(&seed) - 0.5f;
    rot[4 * i + 3] = unit(&seed) - 0.5f;
  }
  return img;
}

static uint64_t fnv1a(const uint8_t* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  size_t i;
  for (i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

int demo_run(const rtgs_port* port, const demo_sm_ops* sm, const demo_params* p, FILE* out) {
  const size_t px = (size_t)p->width * (size_t)p->height;
  size_t store_bytes = 0;
  uint8_t* store = make_store(p->gaussians, &store_bytes);
  float* image = (float*)malloc(px * 16);
  rtgs_frame_config fc;
  rtgs_buffers b;
  int f, rc = 0;
  if (!store || !image) {
    fprintf(stderr, "demo: out of memory\n");
    free(store);
    free(image);
    return 1;
  }
  rc = rtgs_init(port, 20000000ull, 500);
  if (rc) {
    fprintf(stderr, "demo: rtgs_init: %s\n", rtgs_strerror(rc));
    goto done;
  }
  if (p->interrupts && (rc = rtgs_set_interrupts(true, 0)) != 0) {
    fprintf(stderr, "demo: rtgs_set_interrupts: %s\n", rtgs_strerror(rc));
    goto done;
  }
  rtgs_set_poll_backoff(8000);
  if (port->mem_write(port->ctx, STORE_ADDR, store, store_bytes)) { /* a timed host write */
    fprintf(stderr, "demo: writing the Gaussian store failed\n");
    rc = 1;
    goto done;
  }
  memset(&fc, 0, sizeof fc);
  fc.gaussians_bytes = BLOCK_BYTES;
  fc.gradient_bytes = (uint32_t)(px * 16); /* render only: colour (3 planes) + depth */
  fc.max_iterations = 1;
  fc.tech_mask = RTGS_REG_TECH_RESET;
  fc.render_only = 1;
  rtgs_set_frame_config(&fc);
  memset(&b, 0, sizeof b);
  b.stats_addr = STATS_ADDR;
  b.stats_bytes = STATS_BYTES;
  rtgs_set_buffers(&b);
  for (f = 0; f < p->frames; ++f) {
    rtgs_sm_frame smf;
    rtgs_iteration_stats it;
    char err[256] = "";
    int st;
    memset(&smf, 0, sizeof smf);
    smf.seq = rtgs_next_seq();
    smf.frame_id = (uint32_t)f;
    smf.render_only = 1;
    smf.store_addr = STORE_ADDR;
    smf.block_addr = BLOCK_ADDR;
    smf.block_bytes = BLOCK_BYTES;
    smf.width = (uint32_t)p->width;
    smf.height = (uint32_t)p->height;
    smf.fx = smf.fy = 0.9f * (float)p->width;
    smf.cx = 0.5f * (float)p->width - 0.5f;
    smf.cy = 0.5f * (float)p->height - 0.5f;
    smf.T_cw[0] = smf.T_cw[5] = smf.T_cw[10] = smf.T_cw[15] = 1.0f;
    smf.T_cw[3] = 0.02f * (float)f; /* the camera moves 2 cm per frame */
    if (sm->run_frame(sm->ctx, &smf)) {
      fprintf(stderr, "demo: frame %d: starting the SMs failed\n", f);
      rc = 1;
      break;
    }
    st = RTGS_execute(f, false, (void*)(uintptr_t)BLOCK_ADDR, NULL, (void*)(uintptr_t)IMAGE_ADDR,
                      (void*)(uintptr_t)RTGS_DESC_BASE);
    if (f == p->crash_in_frame) {
      fprintf(stderr, "demo: dying in frame %d, as asked (--crash-in-frame)\n", f);
      fflush(out);
      abort();
    }
    if (st == 0) st = RTGS_check_status(f, true);
    if (sm->join(sm->ctx, err, sizeof err) < 0) {
      fprintf(stderr, "demo: frame %d: waiting for the SMs failed\n", f);
      rc = 1;
      break;
    }
    if (st != RTGS_IDLE) {
      uint64_t a = 0;
      const uint32_t code = rtgs_last_error(&a);
      fprintf(stderr, "demo: frame %d failed: %s (device error %u at 0x%llx)%s%s\n", f, rtgs_strerror(st), code,
              (unsigned long long)a, err[0] ? "; SMs: " : "", err);
      rc = 1;
      break;
    }
    if (port->mem_read(port->ctx, IMAGE_ADDR, image, px * 12) ||
        port->mem_read(port->ctx, STATS_ADDR + sizeof(rtgs_stats_header), &it, sizeof it)) {
      fprintf(stderr, "demo: frame %d: reading the results failed\n", f);
      rc = 1;
      break;
    }
    fprintf(out, "frame %d: image %016llx, %llu cycles, %llu fragments blended, %llu pixels\n", f,
            (unsigned long long)fnv1a((const uint8_t*)image, px * 12), (unsigned long long)it.cycles,
            (unsigned long long)it.fragments_blended, (unsigned long long)it.pixels);
  }
  if (rc == 0) {
    rtgs_perf perf;
    if (rtgs_read_perf(&perf) == 0)
      fprintf(out, "device: %llu busy cycles, %llu fragments, %llu DRAM bytes, %llu nJ; host at %.3f us\n",
              (unsigned long long)perf.cycles, (unsigned long long)perf.fragments, (unsigned long long)perf.memory_bytes,
              (unsigned long long)perf.energy_nj, (double)port->now_ns(port->ctx) / 1e3);
  }
done:
  free(store);
  free(image);
  return rc ? 1 : 0;
}

int demo_parse(int argc, char** argv, int first, demo_params* p) {
  int i;
  p->frames = 4;
  p->width = 64;
  p->height = 48;
  p->gaussians = 2000;
  p->interrupts = 0;
  p->crash_in_frame = -1;
  for (i = first; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    char tail;
    if (!strcmp(a, "--irq")) {
      p->interrupts = 1;
    } else if (!strcmp(a, "--crash-in-frame") && v && sscanf(v, "%d%c", &p->crash_in_frame, &tail) == 1) {
      ++i;
    } else if (!strcmp(a, "--frames") && v && sscanf(v, "%d%c", &p->frames, &tail) == 1 && p->frames >= 1) {
      ++i;
    } else if (!strcmp(a, "--gaussians") && v && sscanf(v, "%d%c", &p->gaussians, &tail) == 1 && p->gaussians >= 1 &&
               p->gaussians <= 1000000) {
      ++i;
    } else if (!strcmp(a, "--size") && v && sscanf(v, "%dx%d%c", &p->width, &p->height, &tail) == 2 && p->width >= 16 &&
               p->height >= 16 && p->width <= 1024 && p->height <= 1024) {
      ++i;
    } else {
      fprintf(stderr, "error: bad argument '%s'%s (options: --frames N, --size WxH (16..1024), --gaussians N, --irq, --crash-in-frame K)\n", a,
              v ? "" : " (or its value is missing)");
      return 2;
    }
  }
  return 0;
}
