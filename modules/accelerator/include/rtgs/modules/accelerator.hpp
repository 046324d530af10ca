// The RTGS plug-in (paper Fig. "Overall design", Sec. Architecture): Rendering Engines with
// their WSUs, Gradient Merging Units, Stage Buffer, Preprocessing Engines, Merging Tree and
// Pose Computing Unit behind the Gaussian Sharing Cache. It is the controller's FrameEngine:
// per iteration it reads the SMs' sorted 2D Gaussians, the observation and the pose from
// shared memory, runs Steps 3-5 with the golden library (bit-identical results), writes the
// pruning scores to the gradient buffer (tracking frames, unless FRAME_FLAGS bit 5 says the
// frame does not prune), and spends the cycles its units' timing models give.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>
#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/golden/parallel.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/tracking.hpp"
#include "rtgs/modules/controller.hpp"
#include "rtgs/modules/units.hpp"
#include "rtgs/platform/cache.hpp"
#include "rtgs/timing/energy.hpp"
#include "rtgs/timing/gmu.hpp"

namespace rtgs::timing {
struct IterationInput;
struct IterationTiming;
struct TimingParams;
class Wsu;
}  // namespace rtgs::timing

namespace rtgs::modules {

/// What one iteration computed and spent (for reports, tests and the VCD).
struct IterationRecord {
  uint32_t frame = 0, iteration = 0;
  bool keyframe = false;
  double loss = 0;
  golden::Vec6<float> pose_grad = golden::Vec6<float>::Zero();
  float d_a = 0, d_b = 0;
  uint64_t fragments_visited = 0, fragments_blended = 0, intersections = 0;
  UnitCycles cycles;  ///< per-unit and total cycles of the iteration
};

class Accelerator : public sc_core::sc_module, public FrameEngine {
 public:
  Accelerator(sc_core::sc_module_name name, const Config& cfg);
  ~Accelerator() override;

  platform::Cache gsc;  ///< Gaussian Sharing Cache (bind gsc.mem to the SoC router)
  std::vector<std::unique_ptr<RenderingEngine>> re;
  std::vector<std::unique_ptr<WorkloadSchedulingUnit>> wsu;
  std::vector<std::unique_ptr<GradientMergingUnit>> gmu;
  std::unique_ptr<StageBuffer> stage;
  std::vector<std::unique_ptr<PreprocessingEngine>> pe;
  std::unique_ptr<PoseUnit> pose;

  void compute_gradients(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) override;
  bool update(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) override;
  uint64_t fragments() const override { return fragments_total_; }

  const std::vector<IterationRecord>& history() const { return history_; }
  /// Running sums over history() (what a counter snapshot needs, without walking it).
  struct Totals {
    uint64_t re = 0, gmu = 0, pe = 0, pose = 0, memory = 0, fragments = 0;
  };
  const Totals& totals() const { return totals_; }
  /// The last iteration's functional results (images, 2D gradients), for equality checks.
  const golden::ForwardResult<float>& last_forward() const { return fwd_; }
  const golden::Grad2D<float>& last_grad2d() const { return g2_; }
  const golden::LossResult<float>& last_loss() const { return loss_; }
  /// Tracking state of the frame in flight (pose, exposure, Adam).
  const golden::TrackingState<float>& tracking_state() const { return track_; }
  /// Timing-model detail of the last iteration (schedule, merges, stage buffer, PEs).
  const timing::IterationTiming* last_timing() const { return last_timing_.get(); }
  /// Timing-model input of the last iteration (per-subtile workload from the functional pass;
  /// the per-pixel gradient lists are not expanded: use last_gradient_stats()).
  const timing::IterationInput* last_input() const { return last_input_.get(); }
  /// Per-subtile gradient statistics of the last iteration (pairs with last_input()).
  const std::vector<timing::GradientStats>& last_gradient_stats() const { return last_stats_; }
  const timing::EnergyReport& last_energy() const { return last_energy_; }
  /// Replay every subtile's start/end on the RE signals (set by the VCD tracer; costs a
  /// SystemC wait per event, so plain runs leave it off).
  void set_trace_schedule(bool on) { trace_schedule_ = on; }
  /// Per-unit statistics of everything run so far (busy/idle cycles, utilisation, imbalance,
  /// merges vs atomics, stage-buffer spills, traffic, hit rates, energy, power); docs/units.md.
  nlohmann::json report() const;
  /// Host control of the PEs' Gaussian optimiser (stands for driver commands): the SLAM
  /// application slices its moments when it prunes or appends Gaussians, and sets the global
  /// mapping iteration for the position learning-rate schedule: after the Adam step the
  /// position lr becomes position_lr(it) (MonoGS mapping order; -1: left as it is, as during
  /// the initialisation iterations).
  golden::GaussianAdam<float>* gaussian_adam() { return gaussian_adam_.get(); }
  void set_gaussian_adam(std::unique_ptr<golden::GaussianAdam<float>> a, size_t n) {
    gaussian_adam_ = std::move(a);
    adam_gaussians_ = n;
  }
  void set_mapping_iteration(long it) { mapping_iteration_ = it; }
  /// Use the host's optimiser (nullptr: the accelerator's own).
  void set_external_adam(golden::GaussianAdam<float>* a) { external_adam_ = a; }
  /// Radii of the last projected block (visibility for the host's densification statistics).
  const std::vector<int32_t>& last_radius() const { return block_.proj.radius; }
  double last_mapping_loss() const { return last_map_loss_; }
  /// Modelled energy of everything run so far (J).
  double energy_joules() const { return energy_j_; }

 private:
  void begin_frame(const FrameDescriptor& d, platform::BusMaster& bus);
  /// Render-only frame: Step 3 alone, colour (3 planes) + depth written to the gradient buffer.
  void render_frame(const FrameDescriptor& d, platform::BusMaster& bus);
  /// Cycles of the iteration just computed, from the units' timing models:
  /// iteration_workload() (the models' input, parallel over tiles), model_iteration() (the cycle
  /// models proper and the analytic cross-check; SystemC-free, may run as the host pool's
  /// background job while the RE backward pass and the PEs' functional work proceed), then
  /// apply_iteration_timing() (unit statistics, signals; the SystemC thread).
  UnitCycles iteration_timing(const FrameDescriptor& d);
  void iteration_workload(const FrameDescriptor& d, int threads);
  void model_iteration(const FrameDescriptor& d);
  /// The analytic-estimate cross-check of the iteration (input: the workload) into
  /// pending_analytic_ (called by model_iteration()).
  void analytic_check(const FrameDescriptor& d);
  UnitCycles apply_iteration_timing(const FrameDescriptor& d);
  /// Waveform detail: replay the subtile schedule with waits (returns the time spent).
  sc_core::sc_time replay_schedule(platform::BusMaster& bus, double cyc_ns);
  /// Workload counters, timing, time advance and history of the iteration just computed.
  void finish_iteration(const FrameDescriptor& d, platform::BusMaster& bus, IterationRecord& rec);
  /// Advance the controller's time by the iteration (max of compute and memory time).
  void advance_iteration(platform::BusMaster& bus, IterationRecord& rec);
  /// The per-subtile workload of the iteration just computed (timing-model input) and its
  /// gradient statistics, built in parallel over subtiles (`threads`).
  void workload(const FrameDescriptor& d, timing::IterationInput& in, std::vector<timing::GradientStats>& stats,
                int threads);

  const Config& cfg_;
  golden::RasterSettings rs_;
  uint32_t frame_seq_ = 0;
  bool frame_open_ = false;
  // Frame working set (what the units' buffers hold, functionally).
  firmware::ProjectedBlock block_;
  golden::Observation<float> obs_;
  golden::GaussianMap<float> map_;
  firmware::PoseBlock pose_block_;
  golden::TrackingState<float> track_;
  golden::ForwardResult<float> fwd_;
  golden::LossResult<float> loss_;
  golden::Grad2D<float> g2_;
  golden::PreprocessGrads<float> grads_;
  std::unique_ptr<golden::GaussianAdam<float>> gaussian_adam_;
  size_t adam_gaussians_ = 0;
  golden::GaussianMap<float> map_grad_acc_;  ///< PE output buffer: gradients over a mapping iteration's views
  double map_loss_acc_ = 0, last_map_loss_ = 0;
  long mapping_iteration_ = -1;
  golden::GaussianAdam<float>* external_adam_ = nullptr;
  std::unique_ptr<timing::Wsu> wsu_state_;  ///< WSU configuration tables (per subtile id)
  std::unique_ptr<timing::IterationTiming> last_timing_;
  /// The cycle models' parameters for the TECH register value params_tech_ (rebuilt only when
  /// the driver changes the switches, not per iteration).
  std::unique_ptr<timing::TimingParams> params_;
  uint32_t params_tech_ = 0;
  std::unique_ptr<timing::IterationInput> last_input_;
  std::vector<timing::GradientStats> last_stats_;
  // workload(): subtile layout of the last image size (reused while the size stays).
  std::vector<size_t> layout_tile_first_;
  int layout_w_ = -1, layout_h_ = -1, layout_grid_x_ = -1, layout_tiles_ = -1;
  std::vector<const std::vector<uint32_t>*> analytic_counts_;
  timing::EnergyReport last_energy_;
  double energy_j_ = 0, dram_j_ = 0;
  /// Cross-checks accumulated over the run: the authors' analytic rendering estimate on the
  /// same per-pixel fragment counts vs the modelled RE cycles; GMU vs atomics on the same
  /// merge traces (docs/units.md).
  struct CrossChecks {
    double analytic_cycles = 0;
    uint64_t modelled_re_cycles = 0, iterations = 0;
    uint64_t gmu_service = 0, atomic_service = 0, gmu_exposed = 0, atomic_exposed = 0;
  } checks_, pending_checks_;  ///< pending_checks_: model_iteration()'s share, added on apply
  double pending_analytic_ = 0;  ///< analytic_check()'s estimate, added on apply
  uint64_t ext_bytes_seen_ = 0;
  bool trace_schedule_ = false;
  uint64_t fragments_total_ = 0;
  std::vector<IterationRecord> history_;
  Totals totals_;
  /// Runs model_iteration() on a host pool worker beside the RE backward pass and the PEs'
  /// work. Last member: destroyed first, so a job still running finishes while the state it
  /// uses exists.
  golden::BackgroundJob timing_job_;
};

}  // namespace rtgs::modules
