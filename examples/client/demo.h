/* The demo application of examples/client (C99): the same code runs in its own process against
 * `rtgs-vp serve` (client_main.c) and inside the simulation process (inprocess_main.cpp), so
 * the two paths can be compared line by line. */
#ifndef RTGS_DEMO_H
#define RTGS_DEMO_H

#include <stdio.h>

#include <rtgs/driver/rtgs_driver.h>
#include <rtgs/driver/rtgs_wire.h>

#ifdef __cplusplus
extern "C" {
#endif

/* How the application starts the SMs' frame program and waits for them. */
typedef struct demo_sm_ops {
  void* ctx;
  int (*run_frame)(void* ctx, const rtgs_sm_frame* f);
  int (*join)(void* ctx, char* err, size_t err_len); /* 0 ok, 1 SM error (in err), -1 failure */
} demo_sm_ops;

typedef struct demo_params {
  int frames, width, height, gaussians;
  int interrupts; /* 1: sleep on the interrupt line, 0: poll */
  int crash_in_frame; /* >= 0: the process dies right after this frame's doorbell (a crashing driver) */
} demo_params;

/* Writes a scene's Gaussian store, renders `frames` render-only frames of a moving camera on
 * the RTGS units and prints one line per frame (checksum of the image, modelled cycles).
 * Returns 0, or 1 with the reason on stderr. */
int demo_run(const rtgs_port* port, const demo_sm_ops* sm, const demo_params* p, FILE* out);
/* Parses --frames N --size WxH --gaussians N --irq --crash-in-frame K; returns 0, or 2 with a message. */
int demo_parse(int argc, char** argv, int first, demo_params* p);

#ifdef __cplusplus
}
#endif
#endif
