// The host/SM/RTGS frame protocol over registers and shared-memory flags, driven by the
// real host driver and the SM-side firmware: happy paths, timeouts, busy, bad descriptors,
// stale flags, frame-id mismatch, and the register-map contract between driver and device.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "rtgs/driver/rtgs_driver.h"
#include "rtgs/firmware/protocol.hpp"
#include "rtgs/platform/flags.hpp"
#include "rtgs/rtgs_regs.h"
#include "rtgs/soc/soc.hpp"

using namespace rtgs;
using namespace sc_core;

namespace {

// A stand-in for the units: reads the observation, spends time, writes a gradient pattern,
// and (non-keyframes) writes a pose; finishes after `converge_after` iterations.
struct TestEngine : modules::FrameEngine {
  unsigned converge_after = 3;
  unsigned computed = 0, updated = 0;
  void compute_gradients(const modules::FrameDescriptor& d, unsigned it, platform::BusMaster& bus) override {
    std::vector<uint8_t> img(d.image_size);
    if (!img.empty()) bus.read(d.image_addr, img.data(), img.size());
    bus.advance(sc_time(2, SC_US));
    std::vector<uint32_t> g(d.grad_size / 4, 0xA0000000u + it);
    if (!g.empty()) bus.write(d.grad_addr, g.data(), g.size() * 4);
    ++computed;
  }
  bool update(const modules::FrameDescriptor& d, unsigned it, platform::BusMaster& bus) override {
    if (!d.keyframe) {
      float pose[16] = {};
      pose[0] = float(it);
      bus.write(d.pose_addr, pose, sizeof pose);
    }
    ++updated;
    return it + 1 >= converge_after;
  }
};

struct Rig {
  Config cfg;
  std::unique_ptr<soc::Soc> soc;
  TestEngine engine;
  static constexpr uint64_t kGauss = 0x100000, kImage = 0x200000, kGrad = 0x300000, kPose = 0x400000;
  explicit Rig(double flag_timeout_us = 200.0) {
    cfg.dram.size_mb = 64;
    cfg.sim.flag_timeout_us = flag_timeout_us;
    soc = std::make_unique<soc::Soc>("soc", cfg);
    soc->rtgs.set_engine(&engine);
  }
  void configure_driver(platform::HostCpu& h, uint32_t iters = 10) {
    REQUIRE(rtgs_init(h.port(), uint64_t(cfg.sim.flag_timeout_us * 2000), 500) == 0);
    rtgs_frame_config fc{4096, 8192, 4096, iters, RTGS_REG_TECH_RESET, 0, 0, 0};
    rtgs_set_frame_config(&fc);
  }
  firmware::SmFrameParams sm_params(uint32_t frame, bool kf) const {
    firmware::SmFrameParams p;
    p.regs_base = RTGS_REGS_BASE;
    p.flags_base = RTGS_FLAGS_BASE;
    p.seq = rtgs_next_seq();
    p.frame = frame;
    p.keyframe = kf;
    p.timeout = sc_time(cfg.sim.flag_timeout_us, SC_US);
    p.poll = sc_time(200, SC_NS);
    return p;
  }
  // The host waits for the SM jobs to finish too before it ends the simulation.
  void join_sm(platform::HostCpu& h) {
    h.bus.sync();
    while (!soc->sm.idle()) sc_core::wait(soc->sm.idle_event());
  }
  static void* A(uint64_t a) { return reinterpret_cast<void*>(uintptr_t(a)); }
};

}  // namespace

TEST_CASE("non-keyframe: Input_done -> gradient_ready -> pruning_done per iteration, pose written", "[protocol]") {
  Rig rig;
  rig.engine.converge_after = 3;
  firmware::SmFrameResult smr;
  int exec_rc = -99, status_rc = -99, poll_rc = -99;
  unsigned prunes = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 500); };
    k.prune = [&](platform::SmCluster& sm, unsigned) { sm.compute("prune", 200); ++prunes; };
    auto p = rig.sm_params(7, false);
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { smr = firmware::sm_run_frame(sm, p, k); });
    exec_rc = RTGS_execute(7, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose));
    poll_rc = RTGS_check_status(7, false);
    status_rc = RTGS_check_status(7, true);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(exec_rc == 0);
  CHECK((poll_rc == RTGS_EXECUTING || poll_rc == RTGS_WAIT_PRUNING));
  CHECK(status_rc == RTGS_IDLE);
  CHECK(smr.ok);
  CHECK(smr.error.empty());
  CHECK(smr.iterations == 3);
  CHECK(prunes == 3);
  CHECK(rig.engine.computed == 3);
  CHECK(rig.engine.updated == 3);
  CHECK(rig.soc->rtgs.frames_done() == 1);
  CHECK(rig.soc->rtgs.CUR_ITER.get() == 3);
  float pose[16];
  rig.soc->mem_read(Rig::kPose, pose, sizeof pose);
  CHECK(pose[0] == 2.0f);  // written by the last iteration's update
  uint32_t g0;
  rig.soc->mem_read(Rig::kGrad, &g0, 4);
  CHECK(g0 == 0xA0000002u);
  // Every flag carries the frame's sequence number and the last iteration.
  for (uint32_t off : {RTGS_FLAG_INPUT_DONE, RTGS_FLAG_GRADIENT_READY, RTGS_FLAG_PRUNING_DONE}) {
    uint32_t w[4];
    rig.soc->mem_read(RTGS_FLAGS_BASE + off, w, 16);
    CHECK(w[0] == rtgs_current_seq());
    CHECK(w[1] == 7u);
    CHECK(w[2] == 2u);
  }
  CHECK(rig.soc->sm.kernel_stats().at("preprocess").launches == 3);
}

TEST_CASE("keyframe: no pruning handshake, runs the programmed iterations", "[protocol]") {
  Rig rig;
  rig.engine.converge_after = 100;  // mapping runs ITERATIONS iterations
  firmware::SmFrameResult smr;
  int status_rc = -99;
  unsigned prunes = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 4);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 300); };
    k.prune = [&](platform::SmCluster&, unsigned) { ++prunes; };
    auto p = rig.sm_params(0, true);
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { smr = firmware::sm_run_frame(sm, p, k); });
    REQUIRE(RTGS_execute(0, true, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(0, true);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(status_rc == RTGS_IDLE);
  CHECK(smr.ok);
  CHECK(smr.iterations == 4);
  CHECK(prunes == 0);
  CHECK(rig.engine.computed == 4);
  uint32_t w[4];
  rig.soc->mem_read(RTGS_FLAGS_BASE + RTGS_FLAG_PRUNING_DONE, w, 16);
  CHECK(w[0] == 0u);  // never written for a keyframe
}

TEST_CASE("a flag that never comes: blocking check_status times out after the configured simulated timeout", "[protocol]") {
  Rig rig(/*flag_timeout_us=*/50.0);
  int status_rc = 0;
  sc_time returned_at;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    // No SM job: Input_done never arrives.
    REQUIRE(RTGS_execute(3, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(3, true);
    returned_at = sc_time_stamp();
  };
  sc_start();
  CHECK(status_rc == RTGS_ERR_TIMEOUT);
  uint64_t addr = 0;
  CHECK(rtgs_last_error(&addr) == RTGS_ERRCODE_FLAG_TIMEOUT);
  CHECK(addr == RTGS_FLAGS_BASE + RTGS_FLAG_INPUT_DONE);
  CHECK(rig.soc->rtgs.state() == modules::DeviceState::Error);
  CHECK(returned_at >= sc_time(50, SC_US));
  CHECK(returned_at < sc_time(60, SC_US));
}

TEST_CASE("RTGS_execute while busy returns the busy error and does not disturb the frame", "[protocol]") {
  Rig rig;
  rig.engine.converge_after = 2;
  int second = 0, status_rc = 0;
  firmware::SmFrameResult smr;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    auto p = rig.sm_params(1, false);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 1000); };
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { smr = firmware::sm_run_frame(sm, p, k); });
    REQUIRE(RTGS_execute(1, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    second = RTGS_execute(2, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose));
    status_rc = RTGS_check_status(1, true);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(second == RTGS_ERR_BUSY);
  CHECK(status_rc == RTGS_IDLE);
  CHECK(smr.ok);
  CHECK(rig.soc->rtgs.frames_done() == 1);
}

TEST_CASE("a descriptor pointing outside DRAM puts the device in ERROR with the address", "[protocol]") {
  Rig rig;
  int status_rc = 0;
  const uint64_t bad = 0x7FFF0000ull;  // beyond the 64 MiB modelled DRAM and the DRAM window
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    REQUIRE(RTGS_execute(4, false, Rig::A(Rig::kGauss), Rig::A(bad), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(4, true);
  };
  sc_start();
  CHECK(status_rc == RTGS_ERR_DEVICE);
  uint64_t addr = 0;
  CHECK(rtgs_last_error(&addr) == RTGS_ERRCODE_BAD_DESCRIPTOR);
  CHECK(addr == bad);
  CHECK(rig.engine.computed == 0);
}

TEST_CASE("a flag with a stale sequence number is ignored and counted", "[protocol]") {
  Rig rig;
  rig.engine.converge_after = 1;
  int status_rc = 0;
  uint32_t seq = 0;
  // A flag left in shared memory by an earlier session: the driver must continue above it.
  const uint32_t leftover[4] = {5, 4, 0, 1};
  rig.soc->mem_write(RTGS_FLAGS_BASE + RTGS_FLAG_INPUT_DONE, leftover, 16);
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    seq = rtgs_next_seq();
    rig.soc->sm.launch([&, seq](platform::SmCluster& sm) {
      // While the device polls: a stale Input_done (older sequence number), then the right one.
      sm.compute("stall", 2000);
      platform::write_flag(sm.bus, RTGS_FLAGS_BASE, RTGS_FLAG_INPUT_DONE, {seq - 1, 5, 0, 1});
      sm.compute("stall", 10000);
      platform::write_flag(sm.bus, RTGS_FLAGS_BASE, RTGS_FLAG_INPUT_DONE, {seq, 5, 0, 1});
      platform::poll_flag(sm.bus, RTGS_FLAGS_BASE, RTGS_FLAG_GRADIENT_READY, seq, 5, 0, sc_time(1, SC_MS), sc_time(200, SC_NS));
      platform::write_flag(sm.bus, RTGS_FLAGS_BASE, RTGS_FLAG_PRUNING_DONE, {seq, 5, 0, 1});
    });
    REQUIRE(RTGS_execute(5, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(5, true);
  };
  sc_start();
  CHECK(seq == 6u);
  CHECK(status_rc == RTGS_IDLE);
  CHECK(rig.soc->rtgs.STALE_FLAGS.get() == 1);
  CHECK(rig.engine.computed == 1);
}

TEST_CASE("a flag with the right sequence number but another frame id is a device error", "[protocol]") {
  Rig rig;
  int status_rc = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    const uint32_t seq = rtgs_next_seq();
    rig.soc->sm.launch([seq](platform::SmCluster& sm) {
      platform::write_flag(sm.bus, RTGS_FLAGS_BASE, RTGS_FLAG_INPUT_DONE, {seq, 99, 0, 1});
    });
    REQUIRE(RTGS_execute(6, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(6, true);
  };
  sc_start();
  CHECK(status_rc == RTGS_ERR_DEVICE);
  CHECK(rtgs_last_error(nullptr) == RTGS_ERRCODE_BAD_FRAME);
}

TEST_CASE("check_status for a frame that is not the current one is a bad-frame error", "[protocol]") {
  Rig rig;
  int rc = 0, rc_uninit = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    rc = RTGS_check_status(42, false);
    (void)h;
    rc_uninit = RTGS_execute(-1, false, nullptr, nullptr, nullptr, nullptr);
  };
  sc_start();
  CHECK(rc == RTGS_ERR_BAD_FRAME);
  CHECK(rc_uninit == RTGS_ERR_INVALID);
}

TEST_CASE("driver header and device agree on every register offset, reset value and policy", "[regmap]") {
  Rig rig;
  struct Seen { std::string name; uint32_t off, reset, mask; bool ro, wo; };
  const std::vector<Seen> table = {
#define RTGS_X(name, off, acc, reset, mask, desc) {#name, off, reset, mask, std::string(#acc) == "RO", std::string(#acc) == "WO"},
      RTGS_REGISTER_TABLE(RTGS_X)
#undef RTGS_X
  };
  // The driver's own defines (what driver code compiles against).
  CHECK(RTGS_REG_ID == 0x000u);
  CHECK(RTGS_REG_STATUS == table[3].off);
  size_t checked = 0;
  std::vector<std::string> problems;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    for (const auto& r : table) {
      platform::Register* dev = rig.soc->rtgs.regs.find(r.name);
      if (!dev || dev->offset() != r.off) { problems.push_back(r.name + ": offset differs"); continue; }
      uint32_t v = 0xDEADBEEF;
      if (h.bus.try_read(RTGS_REGS_BASE + r.off, &v, 4) != tlm::TLM_OK_RESPONSE) problems.push_back(r.name + ": read failed");
      const uint32_t expect = r.wo ? 0u : r.reset;
      if (r.name != "PERF_CYCLES_LO" && v != expect) problems.push_back(r.name + ": reset value differs");
      uint32_t w = 0;
      auto st = h.bus.try_write(RTGS_REGS_BASE + r.off, &w, 4);
      if (r.ro && st != tlm::TLM_COMMAND_ERROR_RESPONSE) problems.push_back(r.name + ": RO write accepted");
      if (!r.ro && st != tlm::TLM_OK_RESPONSE) problems.push_back(r.name + ": write refused");
      ++checked;
    }
    // Illegal accesses get error responses.
    uint32_t v;
    CHECK(h.bus.try_read(RTGS_REGS_BASE + 0x2, &v, 4) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    uint16_t half;
    CHECK(h.bus.try_read(RTGS_REGS_BASE + RTGS_REG_ID, &half, 2) == tlm::TLM_BURST_ERROR_RESPONSE);
    CHECK(h.bus.try_read(RTGS_REGS_BASE + 0xFFC, &v, 4) == tlm::TLM_ADDRESS_ERROR_RESPONSE);
    CHECK(h.bus.try_read(0xE0000000ull, &v, 4) == tlm::TLM_ADDRESS_ERROR_RESPONSE);  // unmapped
    // Masks: bits outside the mask are dropped.
    uint32_t all = 0xFFFFFFFFu;
    h.bus.try_write(RTGS_REGS_BASE + RTGS_REG_FRAME_FLAGS, &all, 4);
    h.bus.try_read(RTGS_REGS_BASE + RTGS_REG_FRAME_FLAGS, &v, 4);
    CHECK(v == RTGS_REG_FRAME_FLAGS_MASK);
  };
  sc_start();
  CHECK(checked == table.size());
  INFO("problems: " << problems.size());
  for (const auto& p : problems) FAIL_CHECK(p);
  CHECK(table.size() >= 30);
}

TEST_CASE("IRQ_STATUS is write-one-to-clear", "[regmap]") {
  Rig rig;
  uint32_t after = 1;
  rig.soc->rtgs.IRQ_STATUS.set(3);
  rig.soc->host.app = [&](platform::HostCpu& h) {
    uint32_t one = 1;
    h.bus.try_write(RTGS_REGS_BASE + RTGS_REG_IRQ_STATUS, &one, 4);
    h.bus.try_read(RTGS_REGS_BASE + RTGS_REG_IRQ_STATUS, &after, 4);
  };
  sc_start();
  CHECK(after == 2u);
}

TEST_CASE("a DRAM error response behind the L2 during a frame: ERROR/BUS_ERROR with the address, no hang", "[protocol]") {
  Rig rig;
  // The observation's second 4 KiB answer with an error; the device's read of the image goes
  // through the router and the L2, whose fill from the DRAM fails.
  const uint64_t lo = Rig::kImage + 0x1000, hi = Rig::kImage + 0x1fff;
  rig.soc->dram.inject_error(lo, hi, tlm::TLM_GENERIC_ERROR_RESPONSE);
  firmware::SmFrameResult smr;
  int status_rc = -99;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 4);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 300); };
    auto p = rig.sm_params(0, true);
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { smr = firmware::sm_run_frame(sm, p, k); });
    REQUIRE(RTGS_execute(0, true, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status_rc = RTGS_check_status(0, true);
    rig.join_sm(h);  // the SM side gives up on gradient_ready within its own timeout
  };
  sc_start();
  CHECK(status_rc == RTGS_ERR_DEVICE);
  uint64_t addr = 0;
  CHECK(rtgs_last_error(&addr) == RTGS_ERRCODE_BUS_ERROR);
  CHECK(addr >= Rig::kImage);
  CHECK(addr <= hi);
  CHECK(rig.engine.computed == 0);
  CHECK_FALSE(smr.ok);
  CHECK(sc_time_stamp() < sc_time(2 * rig.cfg.sim.flag_timeout_us + 100, SC_US));
}

namespace {
// One non-keyframe through the driver with interrupts on: status and the host's register reads.
struct IrqRun {
  int status = -99;
  uint64_t irqs = 0, watchdog = 0, host_reads = 0;
  sc_time done_at, returned_at;
};
IrqRun run_with_interrupts(Rig& rig, bool interrupts, uint64_t watchdog_ns) {
  IrqRun r;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    if (interrupts) REQUIRE(rtgs_set_interrupts(true, watchdog_ns) == 0);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 500); };
    k.prune = [](platform::SmCluster& sm, unsigned) { sm.compute("prune", 200); };
    auto p = rig.sm_params(3, false);
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { firmware::sm_run_frame(sm, p, k); });
    const uint64_t reads0 = h.bus.stats().reads;
    REQUIRE(RTGS_execute(3, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    r.status = RTGS_check_status(3, true);
    r.returned_at = sc_time_stamp();
    r.host_reads = h.bus.stats().reads - reads0;
    rtgs_irq_stats(&r.irqs, &r.watchdog);
    rig.join_sm(h);
  };
  sc_start();
  return r;
}
}  // namespace

TEST_CASE("interrupts: the host sleeps on the line and wakes when the frame is done", "[protocol][irq]") {
  Rig rig;
  rig.engine.converge_after = 3;
  const IrqRun r = run_with_interrupts(rig, true, 0);
  CHECK(r.status == RTGS_IDLE);
  CHECK(r.irqs >= 1);
  CHECK(r.watchdog == 0);
  CHECK(rig.soc->rtgs.frames_done() == 1);
  // Asleep while the frame ran: a handful of register reads instead of a poll every 500 ns.
  CHECK(r.host_reads < 20);
  CHECK(rig.soc->rtgs.IRQ_ENABLE.get() == (RTGS_IRQ_DONE | RTGS_IRQ_ERROR));
  CHECK((rig.soc->rtgs.IRQ_STATUS.get() & RTGS_IRQ_DONE) == 0);  // acknowledged (W1C)
  CHECK(!rig.soc->rtgs.irq.read());
}

TEST_CASE("interrupts off: the same frame by polling", "[protocol][irq]") {
  Rig rig;
  rig.engine.converge_after = 3;
  const IrqRun r = run_with_interrupts(rig, false, 0);
  CHECK(r.status == RTGS_IDLE);
  CHECK(r.irqs == 0);
  CHECK(r.host_reads > 20);  // the driver polled STATUS / CUR_FRAME / CUR_ITER
  CHECK(rig.soc->rtgs.IRQ_ENABLE.get() == 0);
  CHECK((rig.soc->rtgs.IRQ_STATUS.get() & RTGS_IRQ_DONE) != 0);  // raised, but not enabled: no line
  CHECK(!rig.soc->rtgs.irq.read());
}

TEST_CASE("interrupts: a lost interrupt is caught by the watchdog, a late answer, not a lost frame", "[protocol][irq]") {
  Rig rig;
  rig.engine.converge_after = 2;
  rig.soc->rtgs.drop_interrupts(true);
  const IrqRun r = run_with_interrupts(rig, true, /*watchdog_ns=*/50000);
  CHECK(r.status == RTGS_IDLE);
  CHECK(r.irqs == 0);
  CHECK(r.watchdog >= 1);
  // The driver noticed at a watchdog wake-up: after (wakeups - 1) intervals, within the last one.
  const double t_us = r.returned_at.to_seconds() * 1e6;
  CHECK(t_us > 50.0 * double(r.watchdog - 1));
  CHECK(t_us <= 50.0 * double(r.watchdog) + 5.0);
  CHECK(rig.soc->rtgs.frames_done() == 1);
}

TEST_CASE("interrupts: a device that never finishes still times out", "[protocol][irq]") {
  Rig rig(/*flag_timeout_us=*/20.0);
  int status = -99;
  uint64_t irqs = 0, watchdog = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    REQUIRE(rtgs_set_interrupts(true, 5000) == 0);
    // No SM job: Input_done never comes; the device times out into ERROR and interrupts.
    REQUIRE(RTGS_execute(4, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    status = RTGS_check_status(4, true);
    rtgs_irq_stats(&irqs, &watchdog);
  };
  sc_start();
  CHECK(status == RTGS_ERR_TIMEOUT);  // the device's flag timeout, reported through its ERROR interrupt
  CHECK(irqs >= 1);
  uint64_t addr = 0;
  CHECK(rtgs_last_error(&addr) == RTGS_ERRCODE_FLAG_TIMEOUT);
}

TEST_CASE("interrupts: IRQ_STATUS is write-1-to-clear and the line follows IRQ_STATUS & IRQ_ENABLE", "[protocol][irq]") {
  Rig rig;
  rig.engine.converge_after = 1;
  std::vector<int> line;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    auto p = rig.sm_params(5, false);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 100); };
    k.prune = [](platform::SmCluster& sm, unsigned) { sm.compute("prune", 100); };
    rig.soc->sm.launch([&, p, k](platform::SmCluster& sm) { firmware::sm_run_frame(sm, p, k); });
    REQUIRE(RTGS_execute(5, false, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    REQUIRE(RTGS_check_status(5, true) == RTGS_IDLE);
    rig.join_sm(h);
    const rtgs_port* port = h.port();
    uint32_t st = 0;
    port->reg_read(port->ctx, RTGS_REG_IRQ_STATUS, &st);
    CHECK((st & (RTGS_IRQ_DONE | RTGS_IRQ_WAIT_PRUNING)) == (RTGS_IRQ_DONE | RTGS_IRQ_WAIT_PRUNING));
    line.push_back(h.irq.read());  // nothing enabled: low
    port->reg_write(port->ctx, RTGS_REG_IRQ_ENABLE, RTGS_IRQ_WAIT_PRUNING);
    wait(SC_ZERO_TIME);
    line.push_back(h.irq.read());  // WAIT_PRUNING pending and enabled: high
    port->reg_write(port->ctx, RTGS_REG_IRQ_STATUS, RTGS_IRQ_WAIT_PRUNING);
    wait(SC_ZERO_TIME);
    line.push_back(h.irq.read());  // cleared: low
    port->reg_read(port->ctx, RTGS_REG_IRQ_STATUS, &st);
    CHECK(st == RTGS_IRQ_DONE);
  };
  sc_start();
  CHECK(line == std::vector<int>{0, 1, 0});
}

// ---- the protocol checker (docs/protocol.md): each driver bug injected, each finding expected
namespace {
// One keyframe through the shipped driver, the SMs answering; `wait`: RTGS_check_status blocks.
void driver_frame(Rig& rig, uint32_t frame, bool wait = true) {
  firmware::FrameKernels k;
  k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 300); };
  auto p = rig.sm_params(frame, true);
  rig.soc->sm.launch([p, k](platform::SmCluster& sm) { firmware::sm_run_frame(sm, p, k); });
  REQUIRE(RTGS_execute(int(frame), true, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad),
                       Rig::A(Rig::kPose)) == 0);
  if (wait) REQUIRE(RTGS_check_status(int(frame), true) == RTGS_IDLE);
}
uint64_t findings_of(Rig& rig, const char* kind) {
  const auto& c = rig.soc->rtgs.finding_counts();
  const auto it = c.find(kind);
  return it == c.end() ? 0 : it->second;
}
void wait_state(platform::HostCpu& h, uint32_t state) {
  while (h.bus.read32(RTGS_REGS_BASE + RTGS_REG_STATUS) != state) h.bus.advance(sc_time(1, SC_US));
}
void raw_doorbell(platform::HostCpu& h) { h.bus.write32(RTGS_REGS_BASE + RTGS_REG_DOORBELL, 1); }
// Interrupts on, frame 0 run to IDLE by a driver that polls STATUS and never acknowledges its
// DONE: the line stays high.
void frame_left_unacknowledged(Rig& rig, platform::HostCpu& h) {
  rig.configure_driver(h, 2);
  REQUIRE(rtgs_set_interrupts(true, 0) == 0);
  driver_frame(rig, 0, /*wait=*/false);
  rig.join_sm(h);
  wait_state(h, RTGS_STATE_IDLE);
}
}  // namespace

TEST_CASE("protocol checker: the shipped driver, polling and with interrupts, gives no finding", "[protocol][checker]") {
  Rig rig;
  rig.engine.converge_after = 2;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 2);
    driver_frame(rig, 0);
    driver_frame(rig, 1);
    REQUIRE(rtgs_set_interrupts(true, 0) == 0);
    driver_frame(rig, 2);
    driver_frame(rig, 3);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(rig.soc->rtgs.frames_done() == 4);
  CHECK(rig.soc->rtgs.findings().empty());
}

TEST_CASE("protocol checker: FRAME_SEQ never written is refused, not run on an all-zero flag buffer", "[protocol][checker]") {
  Rig rig(20.0);
  uint32_t code = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);  // (probe and reset; no frame yet)
    for (uint32_t r : {RTGS_REG_GAUSS_ADDR_LO, RTGS_REG_IMAGE_ADDR_LO, RTGS_REG_GRAD_ADDR_LO, RTGS_REG_POSE_ADDR_LO})
      h.bus.write32(RTGS_REGS_BASE + r, 0x100000);
    raw_doorbell(h);  // a driver that forgot FRAME_SEQ
    wait_state(h, RTGS_STATE_ERROR);
    code = h.bus.read32(RTGS_REGS_BASE + RTGS_REG_ERROR_CODE);
  };
  sc_start();
  CHECK(findings_of(rig, "seq_zero") == 1);
  CHECK(code == RTGS_ERRCODE_BAD_DESCRIPTOR);
  CHECK(rig.engine.computed == 0);  // nothing ran on the zero flags
}

TEST_CASE("protocol checker: a FRAME_SEQ that does not increase", "[protocol][checker]") {
  Rig rig(20.0);
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 2);
    driver_frame(rig, 0);
    rig.join_sm(h);
    h.bus.write32(RTGS_REGS_BASE + RTGS_REG_FRAME_SEQ, rtgs_current_seq());  // the same sequence again
    raw_doorbell(h);
    wait_state(h, RTGS_STATE_ERROR);  // (no SM answers: the flag times out)
  };
  sc_start();
  CHECK(findings_of(rig, "seq_not_increasing") == 1);
  CHECK(findings_of(rig, "seq_zero") == 0);
}

TEST_CASE("protocol checker: a doorbell on descriptors never programmed names them", "[protocol][checker]") {
  Rig rig(20.0);
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h);
    h.bus.write32(RTGS_REGS_BASE + RTGS_REG_FRAME_SEQ, 1);
    h.bus.write32(RTGS_REGS_BASE + RTGS_REG_IMAGE_ADDR_LO, 0x200000);
    raw_doorbell(h);
    wait_state(h, RTGS_STATE_ERROR);
  };
  sc_start();
  REQUIRE(findings_of(rig, "unprogrammed_descriptor") == 1);
  const std::string& m = rig.soc->rtgs.findings().front().message;
  CHECK(m.find("GAUSS_ADDR, GRAD_ADDR, POSE_ADDR never written") != std::string::npos);
}

TEST_CASE("protocol checker: a doorbell while a frame executes", "[protocol][checker]") {
  Rig rig;
  rig.engine.converge_after = 3;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 3);
    driver_frame(rig, 0, /*wait=*/false);
    raw_doorbell(h);  // rung again while frame 0 runs
    REQUIRE(RTGS_check_status(0, true) == RTGS_IDLE);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(findings_of(rig, "doorbell_while_executing") == 1);
  CHECK(rig.soc->rtgs.frames_done() == 1);
}

TEST_CASE("protocol checker: an interrupt not acknowledged before the next doorbell", "[protocol][checker]") {
  Rig rig;
  rig.engine.converge_after = 2;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    frame_left_unacknowledged(rig, h);
    // (the shipped RTGS_execute clears IRQ_STATUS first: this driver rings the doorbell itself)
    h.bus.write32(RTGS_REGS_BASE + RTGS_REG_FRAME_SEQ, rtgs_current_seq() + 1);
    raw_doorbell(h);
  };
  sc_start();
  CHECK(findings_of(rig, "irq_pending_at_doorbell") == 1);
  CHECK(findings_of(rig, "seq_not_increasing") == 0);
}

TEST_CASE("protocol checker: DONE read while the next frame executes (never acknowledged)", "[protocol][checker]") {
  Rig rig;
  rig.engine.converge_after = 3;
  uint32_t seen = 0;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 3);
    driver_frame(rig, 0, /*wait=*/false);
    rig.join_sm(h);
    wait_state(h, RTGS_STATE_IDLE);  // DONE stays set in IRQ_STATUS
    driver_frame(rig, 1, /*wait=*/false);
    seen = h.bus.read32(RTGS_REGS_BASE + RTGS_REG_IRQ_STATUS);  // a driver that trusts DONE
    REQUIRE(RTGS_check_status(1, true) == RTGS_IDLE);
    rig.join_sm(h);
  };
  sc_start();
  CHECK((seen & RTGS_IRQ_DONE) != 0);
  CHECK(findings_of(rig, "stale_done") == 1);
}

TEST_CASE("protocol checker: an interrupt storm (the line left high, the host polling on)", "[protocol][checker]") {
  Rig rig;
  rig.engine.converge_after = 2;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    frame_left_unacknowledged(rig, h);
    for (uint64_t i = 0; i <= modules::Controller::kStormReads; ++i)  // woken again and again, never acks
      (void)h.bus.read32(RTGS_REGS_BASE + RTGS_REG_IRQ_STATUS);
  };
  sc_start();
  CHECK(findings_of(rig, "interrupt_storm") == 1);
}

TEST_CASE("protocol checker: a flag whose sequence word is written before its payload", "[protocol][checker]") {
  Rig rig(20.0);
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 1);
    const uint32_t seq = rtgs_next_seq();
    // SM firmware that writes Input_done sequence-first, the payload 2 us later.
    rig.soc->sm.launch([seq](platform::SmCluster& sm) {
      const uint32_t s = seq, payload[3] = {0, 0, 1};  // frame 0, iteration 0, value 1
      sm.bus.write(RTGS_FLAGS_BASE + RTGS_FLAG_INPUT_DONE, &s, 4);
      sm.bus.advance(sc_time(2, SC_US));
      sm.bus.write(RTGS_FLAGS_BASE + RTGS_FLAG_INPUT_DONE + 4, payload, 12);
    });
    REQUIRE(RTGS_execute(0, true, Rig::A(Rig::kGauss), Rig::A(Rig::kImage), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    (void)RTGS_check_status(0, true);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(findings_of(rig, "flag_seq_before_payload") == 1);
}

TEST_CASE("protocol checker: the SMs still polling after the device reported ERROR", "[protocol][checker]") {
  Rig rig(20.0);
  std::string sm_error;
  rig.soc->host.app = [&](platform::HostCpu& h) {
    rig.configure_driver(h, 1);
    firmware::FrameKernels k;
    k.preprocess = [](platform::SmCluster& sm, unsigned) { sm.compute("preprocess", 300); };
    auto p = rig.sm_params(0, true);
    rig.soc->sm.launch([&sm_error, p, k](platform::SmCluster& sm) { sm_error = firmware::sm_run_frame(sm, p, k).error; });
    // An image descriptor outside DRAM: the device goes to ERROR at once; the SMs wait for
    // gradient_ready until their own timeout.
    REQUIRE(RTGS_execute(0, true, Rig::A(Rig::kGauss), Rig::A(0x7FFF0000ull), Rig::A(Rig::kGrad), Rig::A(Rig::kPose)) == 0);
    CHECK(RTGS_check_status(0, true) == RTGS_ERR_DEVICE);
    rig.join_sm(h);
  };
  sc_start();
  CHECK(!sm_error.empty());
  CHECK(findings_of(rig, "sm_waiting_after_error") == 1);
}
