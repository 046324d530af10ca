#include "rtgs/soc/tracer.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/rtgs_regs.h"
#include "rtgs/soc/soc.hpp"

namespace rtgs::soc {

Tracer::Tracer(Soc& soc, const std::string& path, const std::string& pattern) {
  size_t b = 0;
  while (b <= pattern.size() && !pattern.empty()) {
    size_t e = pattern.find(',', b);
    if (e == std::string::npos) e = pattern.size();
    if (e > b) globs_.push_back(pattern.substr(b, e - b));
    b = e + 1;
  }
  std::string base = path;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".vcd") == 0) base.resize(base.size() - 4);
  // SystemC opens the file only when the simulation starts, and a trace file that failed to
  // open crashes (SIGFPE) when it is closed; so check that it can be written first.
  {
    std::ofstream probe(base + ".vcd", std::ios::trunc);
    if (!probe)
      throw std::runtime_error(fmt::format("cannot create VCD file '{}': {}", base + ".vcd", std::strerror(errno)));
  }
  soc_ = &soc;
  base_ = base;
  tf_ = sc_core::sc_create_vcd_trace_file(base.c_str());
  if (!tf_) throw std::runtime_error(fmt::format("cannot create VCD file '{}'", path));
  tf_->set_time_unit(1, sc_core::SC_PS);  // loosely-timed models annotate sub-ns delays

  auto& c = soc.rtgs;
  add(c.sig_doorbell, "rtgs.doorbell");
  add(c.sig_status, "rtgs.status");
  add(c.sig_frame, "rtgs.frame");
  add(c.sig_iter, "rtgs.iteration");
  add(c.sig_error, "rtgs.error_code");
  add(c.irq, "rtgs.irq");  // the interrupt line (1 bit)
  // Software: the driver call in progress and the SM kernel computing, at their own times.
  if (selected("host.driver_call")) soc.host.traced_call.enable();
  add(soc.host.traced_call.value, "host.driver_call");
  if (selected("sm.kernel")) soc.sm.traced_kernel.enable();
  add(soc.sm.traced_kernel.value, "sm.kernel");
  // The registers the protocol runs on, as the device holds them.
  for (const platform::Register* r : {&c.IRQ_ENABLE, &c.IRQ_STATUS, &c.FRAME_ID, &c.FRAME_SEQ, &c.FRAME_FLAGS,
                                      &c.GAUSS_ADDR_LO, &c.IMAGE_ADDR_LO, &c.GRAD_ADDR_LO, &c.POSE_ADDR_LO,
                                      &c.ITERATIONS}) {
    std::string n = r->name();
    for (auto& ch : n) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    add(r->traced_value(), "rtgs.regs." + n);
  }
  // Flags: the words in DRAM (the L2 holds tags only, so the store is always current).
  struct F { const char* name; uint32_t off; };
  for (F f : {F{"input_done", RTGS_FLAG_INPUT_DONE}, F{"gradient_ready", RTGS_FLAG_GRADIENT_READY},
              F{"pruning_done", RTGS_FLAG_PRUNING_DONE}}) {
    const auto* w = reinterpret_cast<const uint32_t*>(soc.dram.data() + RTGS_FLAGS_BASE + f.off);
    add(w[RTGS_FLAG_WORD_SEQ], fmt::format("flags.{}.seq", f.name));
    add(w[RTGS_FLAG_WORD_FRAME], fmt::format("flags.{}.frame_id", f.name));
    add(w[RTGS_FLAG_WORD_ITER], fmt::format("flags.{}.iteration", f.name));
    add(w[RTGS_FLAG_WORD_VALUE], fmt::format("flags.{}.value", f.name));
  }
  const auto& rs = soc.router.stats();
  const char* who[] = {"host", "sm", "rtgs"};
  for (int i = 0; i < 3; ++i) {
    add(rs.bytes[i], fmt::format("mem.{}.bytes", who[i]));
    add(rs.transactions[i], fmt::format("mem.{}.transactions", who[i]));
  }
  // The units: each one's state variables as its thread changes them.
  auto& a = soc.accel;
  for (auto& w : a.wsu) {
    const std::string n = fmt::format("units.wsu{}", w->index());
    add(w->traced_subtile, n + ".subtile");
    add(w->traced_dispatched, n + ".dispatched");
    add_fifo(w->jobs, n + ".job_queue");
    add_fifo(w->done, n + ".done_queue");
  }
  for (auto& r : a.re) {
    const std::string n = fmt::format("units.re{}", r->index());
    add(r->traced_busy, n + ".busy");
    add(r->traced_subtile, n + ".subtile");
    add(r->traced_phase, n + ".phase");
    add_fifo(*r->grads, n + ".grad_queue");
  }
  for (auto& g : a.gmu) {
    const std::string n = fmt::format("units.gmu{}", g->index());
    add(g->traced_busy, n + ".busy");
    add(g->traced_merges, n + ".merges");
    add_fifo(g->stage_queue, n + ".stage_queue");
  }
  add(a.stage->traced_busy, "units.stage.busy");
  add(a.stage->traced_occupancy, "units.stage.occupancy");
  add(a.stage->traced_spills, "units.stage.spills");
  add(a.stage->traced_refills, "units.stage.refills");
  for (auto& p : a.pe) {
    const std::string n = fmt::format("units.pe{}", p->index());
    add(p->traced_busy, n + ".busy");
    add(p->traced_batches, n + ".batches");
    add_fifo(*p->in, n + ".queue");
  }
  add(a.tree->traced_busy, "units.tree.busy");
  add(a.tree->traced_partials, "units.tree.partials");
  add_fifo(a.tree->in, "units.tree.queue");
  add(a.pose->traced_busy, "units.pose.busy");
  add(a.pose->traced_updates, "units.pose.updates");
  add(a.pose->traced_converged, "units.pose.converged");
  add_fifo(a.pose->totals, "units.pose.totals_queue");
  add_fifo(a.pose->commands, "units.pose.command_queue");
  add(a.gsc.hit_counter(), "units.gsc.hits");
  add(a.gsc.miss_counter(), "units.gsc.misses");
  add(a.gsc.traced_queue(), "units.gsc.queue");  // requests waiting for a port
  add(soc.l2.hit_counter(), "l2.hits");
  add(soc.l2.miss_counter(), "l2.misses");
  add(soc.dram.bytes_total(), "dram.bytes");
}

Tracer::~Tracer() {
  if (tf_) sc_core::sc_close_vcd_trace_file(tf_);
  write_filters();
}

// <base>.driver-calls.txt and <base>.sm-kernels.txt: "value name" lines, GTKWave's translate
// filter format (Data Format > Translate Filter File), naming host.driver_call's and
// sm.kernel's values.
void Tracer::write_filters() {
  if (!soc_) return;
  std::ofstream calls(base_ + ".driver-calls.txt");
  for (uint32_t c = platform::HostCpu::kDriverCallNone; c <= platform::HostCpu::kDriverCallOther; ++c)
    calls << c << " " << platform::HostCpu::driver_call_name(c) << "\n";
  std::ofstream kernels(base_ + ".sm-kernels.txt");
  kernels << "0 -\n";
  std::vector<std::pair<uint32_t, std::string>> ks;
  for (const auto& [name, st] : soc_->sm.kernel_stats()) ks.emplace_back(st.id, name);
  std::sort(ks.begin(), ks.end());
  for (const auto& [id, name] : ks) kernels << id << " " << name << "\n";
}

bool Tracer::selected(const std::string& name) const {
  if (globs_.empty()) return true;
  for (const auto& g : globs_)
    if (fnmatch(g.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

}  // namespace rtgs::soc
