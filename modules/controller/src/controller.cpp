#include "rtgs/modules/controller.hpp"

#include <fmt/format.h>

#include "rtgs/common/log.hpp"
#include "rtgs/platform/flags.hpp"
#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using platform::Access;


Controller::Controller(sc_core::sc_module_name name, const Config& cfg, uint64_t dram_base, uint64_t dram_size)
    : sc_module(name),
      regs("regs", RTGS_REGS_SIZE, sc_core::sc_time(1e3 / cfg.clock.freq_mhz, sc_core::SC_NS)),
      bus(std::string(this->name()), platform::kInitRtgs),
#define RTGS_X(name, off, acc, reset, mask, desc) name(#name, off, Access::acc, reset, mask, desc),
      RTGS_REGISTER_TABLE(RTGS_X)
#undef RTGS_X
      sig_status("status"),
      sig_doorbell("doorbell"),
      sig_frame("frame"),
      sig_iter("iteration"),
      sig_error("error_code"),
      irq("irq"),
      cfg_(cfg),
      dram_base_(dram_base),
      dram_size_(dram_size),
      cycle_ns_(1e3 / cfg.clock.freq_mhz) {
#define RTGS_X(name, off, acc, reset, mask, desc) regs.add(name);
  RTGS_REGISTER_TABLE(RTGS_X)
#undef RTGS_X
  DOORBELL.on_write = [this](uint32_t v, uint32_t) {
    if (!(v & 1u)) return;
    ++doorbells_;
    sig_doorbell.write(uint32_t(doorbells_));
    const auto s = state();
    if (s == DeviceState::Executing || s == DeviceState::WaitPruning) {
      // The frame in flight keeps running; the stray doorbell is recorded, not obeyed.
      ERROR_CODE.set(RTGS_ERRCODE_BUSY);
      finding("doorbell_while_executing",
              fmt::format("doorbell while frame {} is executing: ignored (ERROR_CODE = BUSY)", CUR_FRAME.get()));
      return;
    }
    check_doorbell();
    doorbell_ev_.notify(sc_core::SC_ZERO_TIME);
  };
  // The protocol checker's view of the descriptor and interrupt registers.
  int bit = 0;
  for (platform::Register* r : {&GAUSS_ADDR_LO, &GAUSS_ADDR_HI, &IMAGE_ADDR_LO, &IMAGE_ADDR_HI, &GRAD_ADDR_LO,
                                &GRAD_ADDR_HI, &POSE_ADDR_LO, &POSE_ADDR_HI}) {
    const uint32_t b = 1u << (bit++ / 2);  // LO or HI: the address is programmed
    r->on_write = [this, b](uint32_t, uint32_t) { programmed_ |= b; };
  }
  auto count_read = [this](uint32_t v) {
    if (!drop_irq_ && (IRQ_STATUS.get() & IRQ_ENABLE.get()) != 0 && ++reads_irq_high_ > kStormReads && !storm_reported_) {
      storm_reported_ = true;
      finding("interrupt_storm",
              fmt::format("{} STATUS / IRQ_STATUS reads since the doorbell of frame {} while the interrupt line stayed "
                          "high (IRQ_STATUS 0x{:x}): acknowledge IRQ_STATUS (write 1 to clear) after each interrupt",
                          reads_irq_high_, FRAME_ID.get(), IRQ_STATUS.get()));
    }
    return v;
  };
  STATUS.on_read = count_read;
  IRQ_STATUS.on_read = [this, count_read](uint32_t v) {
    if ((v & RTGS_IRQ_DONE) && state() == DeviceState::Executing && !stale_done_reported_) {
      stale_done_reported_ = true;
      finding("stale_done",
              fmt::format("IRQ_STATUS read with DONE set while frame {} is executing: the DONE of an earlier frame was "
                          "never acknowledged, and a driver that trusts it ends the frame too early",
                          CUR_FRAME.get()));
    }
    return count_read(v);
  };
  CONTROL.on_write = [this](uint32_t v, uint32_t) {
    CONTROL.set(0);  // self-clearing
    if (!(v & 1u)) return;
    if (state() == DeviceState::Error || state() == DeviceState::Idle) {
      ERROR_CODE.set(RTGS_ERRCODE_NONE);
      ERROR_ADDR_LO.set(0);
      ERROR_ADDR_HI.set(0);
      set_state(DeviceState::Idle);
    }
  };
  IRQ_STATUS.on_write = [this](uint32_t, uint32_t) { update_irq(); };
  IRQ_ENABLE.on_write = [this](uint32_t, uint32_t) { update_irq(); };
  SC_THREAD(thread);
}

void Controller::finding(const std::string& kind, const std::string& message) {
  const uint64_t n = ++finding_counts_[kind];
  if (findings_.size() < kMaxFindings)
    findings_.push_back({kind, message, FRAME_ID.get(), sc_core::sc_time_stamp().to_seconds() * 1e9});
  auto lg = rtgs::log::get(name());
  if (n <= 3) lg->warn("protocol: {}: {}", kind, message);
  else if (n == 4) lg->warn("protocol: {}: more of these are counted, not logged (report.json protocol)", kind);
}

void Controller::check_doorbell() {
  // At a doorbell the device obeys: what the driver left in the registers.
  const uint32_t seq = FRAME_SEQ.get();
  if (seq == 0)
    finding("seq_zero", fmt::format("doorbell of frame {} with FRAME_SEQ 0 (never written?): an all-zero flag buffer "
                                    "would read as this frame's flags; sequences start at 1 (the frame is refused)",
                                    FRAME_ID.get()));
  else if (last_seq_ != 0 && seq <= last_seq_)
    finding("seq_not_increasing", fmt::format("doorbell of frame {} with FRAME_SEQ {} after {}: a flag of the earlier "
                                              "frame could be taken for this one's",
                                              FRAME_ID.get(), seq, last_seq_));
  if (seq != 0) last_seq_ = seq;
  static const char* const kDesc[] = {"GAUSS_ADDR", "IMAGE_ADDR", "GRAD_ADDR", "POSE_ADDR"};
  std::string missing;
  for (int i = 0; i < 4; ++i)
    if (!(programmed_ & (1u << i))) missing += (missing.empty() ? "" : ", ") + std::string(kDesc[i]);
  if (!missing.empty())
    finding("unprogrammed_descriptor",
            fmt::format("doorbell of frame {} with {} never written (the reset value 0 is used)", FRAME_ID.get(), missing));
  if (const uint32_t pending = IRQ_STATUS.get() & IRQ_ENABLE.get())
    finding("irq_pending_at_doorbell",
            fmt::format("doorbell of frame {} with an interrupt still pending (IRQ_STATUS & IRQ_ENABLE = 0x{:x}): the "
                        "last frame's interrupt was not acknowledged",
                        FRAME_ID.get(), pending));
  reads_irq_high_ = 0;
  storm_reported_ = stale_done_reported_ = false;
}

void Controller::observe_flags(const tlm::tlm_generic_payload& tx, int initiator) {
  const uint64_t base = (uint64_t(FLAGS_ADDR_HI.get()) << 32) | FLAGS_ADDR_LO.get();
  const uint64_t a = tx.get_address(), n = tx.get_data_length();
  static const uint32_t kOff[3] = {RTGS_FLAG_INPUT_DONE, RTGS_FLAG_GRADIENT_READY, RTGS_FLAG_PRUNING_DONE};
  for (int f = 0; f < 3; ++f) {
    const uint64_t lo = base + kOff[f], hi = lo + 16;
    if (a >= hi || a + n <= lo) continue;
    if (tx.is_read()) {
      // The SMs polling a flag after the device reported ERROR: no answer will come.
      if (initiator == platform::kInitSm && state() == DeviceState::Error && !error_poll_reported_) {
        error_poll_reported_ = true;
        finding("sm_waiting_after_error",
                fmt::format("the SMs still poll {} after the device reported ERROR (code {}) in frame {}: they wait "
                            "for their own timeout instead of reading STATUS",
                            platform::flag_name(kOff[f]), ERROR_CODE.get(), CUR_FRAME.get()));
      }
      continue;
    }
    const bool seq = a <= lo && a + n >= lo + 4, payload = a + n > lo + 4 && a < hi;
    if (payload) payload_since_seq_[f] = true;
    if (!seq) continue;
    if (!payload && !payload_since_seq_[f])
      finding("flag_seq_before_payload",
              fmt::format("{}: its sequence word was written with no new payload before it (the payload — frame, "
                          "iteration, value — must be written first, the sequence word last, so that a reader never "
                          "pairs a new sequence number with old contents)",
                          platform::flag_name(kOff[f])));
    payload_since_seq_[f] = false;
  }
}

void Controller::raise(uint32_t irq_bits) {
  IRQ_STATUS.set(IRQ_STATUS.get() | irq_bits);
  update_irq();
}

void Controller::update_irq() { irq.write(!drop_irq_ && (IRQ_STATUS.get() & IRQ_ENABLE.get()) != 0); }

void Controller::set_state(DeviceState s) {
  if (on_state_change && STATUS.get() != uint32_t(s)) {
    static const char* const kState[] = {"IDLE", "EXECUTING", "WAIT_PRUNING", "ERROR"};
    auto name = [](uint32_t v) { return v < 4 ? kState[v] : "?"; };
    on_state_change(fmt::format("STATUS {} -> {} (frame {}, iteration {})", name(STATUS.get()), name(uint32_t(s)),
                                CUR_FRAME.get(), CUR_ITER.get()));
  }
  STATUS.set(uint32_t(s));
  sig_status.write(uint32_t(s));
}

void Controller::fail(uint32_t code, uint64_t addr, const std::string& why) {
  ERROR_CODE.set(code);
  ERROR_ADDR_LO.set(uint32_t(addr & 0xffffffffu));
  ERROR_ADDR_HI.set(uint32_t(addr >> 32));
  sig_error.write(code);
  if (on_state_change) on_state_change(fmt::format("ERROR_CODE {}: {} (address 0x{:x})", code, why, addr));
  set_state(DeviceState::Error);
  error_poll_reported_ = false;
  raise(RTGS_IRQ_ERROR);
  rtgs::log::get(name())->error("frame {}: {} (address 0x{:x})", CUR_FRAME.get(), why, addr);
}

bool Controller::check_range(uint64_t addr, uint64_t size, const char* what) {
  if (addr < dram_base_ || addr - dram_base_ >= dram_size_ || size > dram_size_ - (addr - dram_base_)) {
    fail(RTGS_ERRCODE_BAD_DESCRIPTOR, addr,
         fmt::format("descriptor {} [0x{:x}, +{}) lies outside DRAM [0x{:x}, +0x{:x})", what, addr, size,
                     dram_base_, dram_size_));
    return false;
  }
  return true;
}

FrameDescriptor Controller::latch_descriptor() const {
  auto w64 = [](const platform::Register& lo, const platform::Register& hi) {
    return (uint64_t(hi.get()) << 32) | lo.get();
  };
  FrameDescriptor d;
  d.frame_id = FRAME_ID.get();
  d.seq = FRAME_SEQ.get();
  d.keyframe = FRAME_FLAGS.get() & 1u;
  d.render_only = FRAME_FLAGS.get() & 2u;
  d.accumulate = FRAME_FLAGS.get() & 4u;
  d.init_loss = FRAME_FLAGS.get() & 8u;
  d.pose_grad = FRAME_FLAGS.get() & 16u;
  d.prune_scores = !(FRAME_FLAGS.get() & 32u);
  d.gauss_addr = w64(GAUSS_ADDR_LO, GAUSS_ADDR_HI);
  d.image_addr = w64(IMAGE_ADDR_LO, IMAGE_ADDR_HI);
  d.grad_addr = w64(GRAD_ADDR_LO, GRAD_ADDR_HI);
  d.pose_addr = w64(POSE_ADDR_LO, POSE_ADDR_HI);
  d.flags_addr = w64(FLAGS_ADDR_LO, FLAGS_ADDR_HI);
  d.gauss_size = GAUSS_SIZE.get();
  d.image_size = IMAGE_SIZE.get();
  d.grad_size = GRAD_SIZE.get();
  d.stats_addr = w64(STATS_ADDR_LO, STATS_ADDR_HI);
  d.stats_size = STATS_SIZE.get();
  d.opt_addr = w64(OPT_ADDR_LO, OPT_ADDR_HI);
  d.opt_size = OPT_SIZE.get();
  d.max_iterations = ITERATIONS.get();
  d.tech = TECH.get();
  return d;
}

void Controller::thread() {
  for (;;) {
    platform::sim_wait(doorbell_ev_);
    run_frame();
  }
}

void Controller::run_frame() {
  auto lg = rtgs::log::get(name());
  const FrameDescriptor d = latch_descriptor();
  CUR_FRAME.set(d.frame_id);
  CUR_ITER.set(0);
  sig_frame.write(d.frame_id);
  sig_iter.write(0);
  ERROR_CODE.set(RTGS_ERRCODE_NONE);
  set_state(DeviceState::Executing);
  bus.sync();
  const sc_core::sc_time start = bus.now();
  lg->info("frame {} ({}) seq {} started", d.frame_id, d.keyframe ? "keyframe" : "non-keyframe", d.seq);

  if (d.seq == 0) {
    fail(RTGS_ERRCODE_BAD_DESCRIPTOR, d.flags_addr,
         "FRAME_SEQ is 0: sequences start at 1, so that an all-zero flag buffer cannot pass as this frame's flags");
    return;
  }
  if (!check_range(d.flags_addr, 0x100, "flags") || !check_range(d.gauss_addr, d.gauss_size, "sorted Gaussians") ||
      !check_range(d.image_addr, d.image_size, "image") || !check_range(d.grad_addr, d.grad_size, "gradient buffer") ||
      !check_range(d.pose_addr, kPoseBlockBytes, "pose buffer") ||
      (d.stats_addr != 0 && !check_range(d.stats_addr, d.stats_size, "statistics block")) ||
      (d.opt_addr != 0 && !check_range(d.opt_addr, d.opt_size, "optimiser state block")))
    return;
  if (!engine_) {
    fail(RTGS_ERRCODE_ENGINE, 0, "no frame engine attached");
    return;
  }
  const sc_core::sc_time timeout(cfg_.sim.flag_timeout_us, sc_core::SC_US);
  const sc_core::sc_time poll(cfg_.sim.poll_interval_ns, sc_core::SC_NS);
  const sc_core::sc_time poll_max(cfg_.sim.poll_max_interval_ns, sc_core::SC_NS);
  const uint32_t iters = d.render_only ? 1u : std::max<uint32_t>(1, d.max_iterations);
  platform::Timeline* tl = platform::timeline_recording();
  const uint32_t track = tl ? tl_.id(*tl) : 0;
  auto wait_flag = [&](uint32_t off, const char* fname, uint32_t it) -> bool {
    const sc_core::sc_time w0 = bus.now();
    auto p = platform::poll_flag(bus, d.flags_addr, off, d.seq, d.frame_id, it, timeout, poll, poll_max);
    if (tl) tl->slice(track, off == RTGS_FLAG_INPUT_DONE ? "wait Input_done" : "wait pruning_done", w0, bus.now(), it);
    STALE_FLAGS.set(uint32_t(STALE_FLAGS.get() + p.stale));
    if (p.result == platform::FlagWait::Timeout) {
      fail(RTGS_ERRCODE_FLAG_TIMEOUT, d.flags_addr + off,
           fmt::format("{} (seq {}, iteration {}) did not arrive within {}", fname, d.seq, it, timeout.to_string()));
      return false;
    }
    if (p.result == platform::FlagWait::WrongFrame) {
      fail(RTGS_ERRCODE_BAD_FRAME, d.flags_addr + off,
           fmt::format("{} carries frame {} but the device runs frame {}", fname, p.flag.frame, d.frame_id));
      return false;
    }
    return true;
  };
  uint32_t iterations_done = 0;
  try {
    for (uint32_t it = 0; it < iters; ++it) {
      CUR_ITER.set(it);
      sig_iter.write(it);
      if (!wait_flag(RTGS_FLAG_INPUT_DONE, "Input_done", it)) return;
      const sc_core::sc_time g0 = bus.now();
      engine_->compute_gradients(d, it, bus);
      if (tl) tl->slice(track, d.render_only ? "render (Step 3)" : "gradients (Steps 3-5)", g0, bus.now(), it);
      const bool last_possible = (it + 1 == iters);
      platform::write_flag(bus, d.flags_addr, RTGS_FLAG_GRADIENT_READY,
                           {d.seq, d.frame_id, it, last_possible ? 1u : 0u});
      bool done;
      if (!d.keyframe && !d.render_only) {
        set_state(DeviceState::WaitPruning);
        raise(RTGS_IRQ_WAIT_PRUNING);
        bus.sync();
        if (!wait_flag(RTGS_FLAG_PRUNING_DONE, "pruning_done", it)) return;
        set_state(DeviceState::Executing);
      }
      const sc_core::sc_time u0 = bus.now();
      done = engine_->update(d, it, bus) || last_possible;
      if (tl) tl->slice(track, d.keyframe ? "Adam step" : "pose update", u0, bus.now(), it);
      ++iterations_run_;
      if (done) {
        iterations_done = it + 1;
        break;
      }
      // Tell the SMs the next iteration starts (they poll CUR_ITER / STATUS).
      CUR_ITER.set(it + 1);
      sig_iter.write(it + 1);
      bus.sync();
    }
    engine_->end_frame(d, iterations_done, bus);
  } catch (const platform::BusError& e) {
    fail(RTGS_ERRCODE_BUS_ERROR, e.address, e.what());
    return;
  } catch (const std::exception& e) {
    fail(RTGS_ERRCODE_ENGINE, 0, e.what());
    return;
  }
  bus.sync();
  if (tl) tl->slice(track, d.keyframe ? "keyframe" : d.render_only ? "render frame" : "tracking frame", start, bus.now(), d.frame_id);
  const uint64_t cycles = uint64_t((bus.now() - start).to_seconds() * 1e9 / cycle_ns_ + 0.5);
  const uint64_t total = ((uint64_t(PERF_CYCLES_HI.get()) << 32) | PERF_CYCLES_LO.get()) + cycles;
  PERF_CYCLES_LO.set(uint32_t(total));
  PERF_CYCLES_HI.set(uint32_t(total >> 32));
  const uint64_t frags = engine_->fragments();
  PERF_FRAGMENTS_LO.set(uint32_t(frags));
  PERF_FRAGMENTS_HI.set(uint32_t(frags >> 32));
  // The accelerator's memory traffic at the L2 and at the DRAM (its units' through the
  // Gaussian Sharing Cache and the controller's own flag traffic), as the memory system counts it.
  const uint64_t dram = engine_->dram_bytes(), l2 = engine_->l2_bytes();
  PERF_DRAM_BYTES_LO.set(uint32_t(dram));
  PERF_DRAM_BYTES_HI.set(uint32_t(dram >> 32));
  PERF_L2_BYTES_LO.set(uint32_t(l2));
  PERF_L2_BYTES_HI.set(uint32_t(l2 >> 32));
  const uint64_t nj = uint64_t(engine_->energy_joules() * 1e9 + 0.5);
  PERF_ENERGY_LO.set(uint32_t(nj));
  PERF_ENERGY_HI.set(uint32_t(nj >> 32));
  PERF_ITERATIONS_LO.set(uint32_t(iterations_run_));
  PERF_ITERATIONS_HI.set(uint32_t(iterations_run_ >> 32));
  // Completion is published atomically (same delta, no wait in between): a reader never sees
  // the final CUR_ITER while the state still says EXECUTING.
  CUR_ITER.set(iterations_done);
  sig_iter.write(iterations_done);
  FRAMES_DONE.set(FRAMES_DONE.get() + 1);
  set_state(DeviceState::Idle);
  raise(RTGS_IRQ_DONE);
  lg->info("frame {} done after {} iterations, {} cycles", d.frame_id, CUR_ITER.get(), cycles);
}

}  // namespace rtgs::modules
