/* The demo application in its own process: connects to `rtgs-vp serve --socket PATH` and runs
 * the C driver through the client library's port. Usage: demo_client PATH [demo options]. */
#include <stdio.h>

#include <rtgs/driver/rtgs_client.h>

#include "demo.h"

static int run_frame(void* ctx, const rtgs_sm_frame* f) { return rtgs_client_sm_run_frame((rtgs_client*)ctx, f); }
static int join(void* ctx, char* err, size_t n) { return rtgs_client_sm_join((rtgs_client*)ctx, err, n); }

int main(int argc, char** argv) {
  char err[512];
  demo_params p;
  demo_sm_ops ops;
  rtgs_client* c;
  int rc;
  if (argc < 2) {
    fprintf(stderr, "usage: %s SOCKET [--frames N] [--size WxH] [--gaussians N] [--irq]\n", argv[0]);
    return 2;
  }
  if ((rc = demo_parse(argc, argv, 2, &p)) != 0) return rc;
  c = rtgs_client_connect(argv[1], "demo_client", err, sizeof err);
  if (!c) {
    fprintf(stderr, "demo_client: %s\n", err);
    return 1;
  }
  ops.ctx = c;
  ops.run_frame = run_frame;
  ops.join = join;
  rc = demo_run(rtgs_client_port(c), &ops, &p, stdout);
  if (rc && rtgs_client_error(c)[0]) fprintf(stderr, "demo_client: last client error: %s\n", rtgs_client_error(c));
  rtgs_client_close(c);
  return rc;
}
