// The demo application inside the simulation process: the same C code (demo.c) on the host
// CPU model's own port, the SM frame program launched directly. Usage: demo_inprocess [options].
#include <cstdio>
#include <memory>
#include <string>

#include <rtgs/soc/sm_program.hpp>
#include <rtgs/soc/soc.hpp>

#include "demo.h"

namespace {
struct Ctx {
  rtgs::soc::Soc* soc;
  rtgs::platform::HostCpu* host;
  std::shared_ptr<std::string> error;
};
int run_frame(void* ctx, const rtgs_sm_frame* f) {
  auto* c = static_cast<Ctx*>(ctx);
  if (!rtgs::soc::check_sm_frame(*c->soc, *f).empty()) return -1;
  c->error = std::make_shared<std::string>();
  rtgs::soc::launch_sm_frame(*c->soc, *f, c->error);
  return 0;
}
int join(void* ctx, char* err, size_t n) {
  auto* c = static_cast<Ctx*>(ctx);
  c->host->bus.sync();
  while (!c->soc->sm.idle()) sc_core::wait(c->soc->sm.idle_event());
  const std::string e = c->error ? *c->error : "";
  if (n) std::snprintf(err, n, "%s", e.c_str());
  return e.empty() ? 0 : 1;
}
}  // namespace

int sc_main(int argc, char** argv) {
  demo_params p;
  if (int rc = demo_parse(argc, argv, 1, &p)) return rc;
  rtgs::Config cfg;  // the paper's configuration, as `rtgs-vp serve` without --set
  rtgs::soc::Soc soc("soc", cfg);
  Ctx ctx{&soc, &soc.host, nullptr};
  int rc = 1;
  soc.host.app = [&](rtgs::platform::HostCpu&) {
    demo_sm_ops ops{&ctx, run_frame, join};
    rc = demo_run(soc.host.port(), &ops, &p, stdout);
  };
  sc_core::sc_start();
  return rc;
}
