// The RTGS plug-in (paper Fig. "Overall design", Sec. Architecture): Rendering Engines with
// their WSUs, Gradient Merging Units, Stage Buffer, Preprocessing Engines, Merging Tree and
// Pose Computing Unit behind the Gaussian Sharing Cache, wired by bounded FIFOs. It is the
// controller's FrameEngine: per iteration it reads the SMs' sorted 2D Gaussians, the 3D store
// and (per frame) the observation functionally, computes the iteration's arithmetic with the
// golden library (forward pass first; backward and Step 5 on the host threads while the units
// run), opens the iteration on the WSUs' subtile stream and waits until the Pose Unit ends it.
// The units' threads own the order, hand-offs, timing and memory traffic (docs/units.md).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/lookahead.hpp"
#include "rtgs/golden/parallel.hpp"
#include "rtgs/golden/tracking.hpp"
#include "rtgs/modules/controller.hpp"
#include "rtgs/modules/gsc.hpp"
#include "rtgs/modules/pairing_tables.hpp"
#include "rtgs/modules/units.hpp"
#include "rtgs/timing/energy.hpp"
#include "rtgs/timing/params.hpp"
#include "rtgs/timing/power.hpp"

namespace rtgs::modules {

/// What one iteration computed and spent (for reports, tests and the VCD).
struct IterationRecord {
  uint32_t frame = 0, iteration = 0;
  bool keyframe = false;
  double loss = 0;
  golden::Vec6<float> pose_grad = golden::Vec6<float>::Zero();
  float d_a = 0, d_b = 0;
  uint64_t fragments_visited = 0, fragments_blended = 0, intersections = 0;
  uint64_t early_terminated = 0, pixels = 0;  ///< pixels whose transmittance fell below the threshold
  UnitCycles cycles;  ///< per-unit and total cycles of the iteration
};

class Accelerator : public sc_core::sc_module, public FrameEngine {
 public:
  Accelerator(sc_core::sc_module_name name, const Config& cfg);
  ~Accelerator() override;

  GaussianSharingCache gsc;  ///< bind gsc.mem to the SoC router
  Clock clock;               ///< the accelerator clock (clock.freq_mhz)
  IterationBoard board;      ///< the iteration in flight, as the units read it
  PairingTables tables;      ///< the WSU buffer (shared by the WSUs)
  SubtileStream stream;      ///< the WSUs' subtile stream
  std::vector<std::unique_ptr<WorkloadSchedulingUnit>> wsu;
  std::vector<std::unique_ptr<RenderingEngine>> re;
  std::vector<std::unique_ptr<GradientMergingUnit>> gmu;
  std::unique_ptr<StageBuffer> stage;
  std::vector<std::unique_ptr<PreprocessingEngine>> pe;
  std::unique_ptr<MergingTree> tree;
  std::unique_ptr<PoseUnit> pose;

  void compute_gradients(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) override;
  bool update(const FrameDescriptor& d, unsigned iteration, platform::BusMaster& bus) override;
  void end_frame(const FrameDescriptor& d, unsigned iterations, platform::BusMaster& bus) override;
  uint64_t fragments() const override { return fragments_total_; }
  uint64_t l2_bytes() const override;
  uint64_t dram_bytes() const override;
  /// Where the accelerator's share of the L2's and the DRAM's actions comes from (the SoC's
  /// memory system counts them per initiator; set by the SoC). Without one they count as 0.
  void set_memory_probe(std::function<timing::MemoryActions()> probe) { memory_probe_ = std::move(probe); }
  /// The plug-in's area and leakage (the configured design).
  const timing::PlugInArea& area() const { return area_; }
  /// Energy so far, per unit and per level (what PERF_ENERGY reports: plugin + its L2 and DRAM
  /// share), and of the last iteration.
  const timing::EnergyBreakdown& energy() const { return energy_total_; }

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
  /// Per-subtile workload of the last iteration (from the functional pass) and its gradient
  /// statistics: what the units worked on.
  const std::vector<SubtileWorkload>& last_subtiles() const { return subtiles_; }
  const std::vector<timing::GradientStats>& last_gradient_stats() const { return last_stats_; }
  /// Modelled energy of the last iteration and of everything run so far (J).
  const timing::EnergyBreakdown& last_energy() const { return last_energy_; }
  double energy_joules() const override { return energy_total_.total_j(); }
  /// Cumulative counters for per-frame figures (VP instrumentation): "energy_pj.<level or
  /// unit>" (picojoules) and "act.<unit instance>.<state>" (picoseconds).
  std::map<std::string, uint64_t> counters() const;
  /// Per-unit statistics of everything run so far (busy/idle cycles, utilisation, stalls,
  /// traffic per unit socket, imbalance, merges, stage-buffer spills, hit rates, energy,
  /// cross-checks); docs/units.md.
  nlohmann::json report() const;
  /// Every unit instance's activity so far (picoseconds per state), keyed "re3", "gmu0",
  /// "stage", "pe12", "tree", "pose", "wsu7", "gsc" (the cache: busy = its ports' mean
  /// occupancy, the rest idle): VP instrumentation for per-frame figures.
  std::vector<std::pair<std::string, Activity::Totals>> activity() const;
  /// The same instances' activity without their names, in the same order.
  std::vector<Activity::Totals> activity_totals() const;
  /// Fill `s` from the next tracking iteration: per-pixel fragments visited and the subtile
  /// schedule over the REs (VP instrumentation for the run report); null disarms.
  void snapshot_next_tracking(IterationSnapshot* s) { snapshot_pending_ = s; }
  /// Radii of the last projected block.
  const std::vector<int32_t>& last_radius() const { return block_.proj.radius; }
  double last_mapping_loss() const { return last_map_loss_; }
  /// Fast-forward (VP control, `run --fast-forward`): off, an iteration computes its arithmetic
  /// and answers the protocol as usual but the units do not run it (no cycles, energy or unit
  /// traffic; the caches keep their state).
  void set_unit_simulation(bool on) { simulate_units_ = on; }
  uint64_t iterations_fast_forwarded() const { return fast_forwarded_; }
  /// Steps 1-3 of the next mapping iteration computed ahead (sim.lookahead; null when off):
  /// the SMs' preprocessing kernel takes them through the platform backend.
  golden::Lookahead* lookahead() { return lookahead_.get(); }

 private:
  // counters(): its keys, built once (the units do not change after elaboration), and the
  // order that sorts them (the map is filled in key order, one hinted insertion each).
  mutable std::vector<std::string> counter_keys_;
  mutable std::vector<uint32_t> counter_order_;
  void begin_frame(const FrameDescriptor& d);
  /// Render-only frame: Step 3 alone, colour (3 planes) + depth written to the gradient buffer.
  void render_frame(const FrameDescriptor& d, platform::BusMaster& bus);
  /// The units' work description of the iteration just computed by the forward pass.
  void build_work(const FrameDescriptor& d);
  void workload(const FrameDescriptor& d, const timing::TimingParams& P, int threads);
  /// Opens the iteration on the units and waits (SystemC) until the Pose Unit has ended it.
  UnitCycles run_units(platform::BusMaster& bus);
  /// Cross-checks on a sampled iteration (host threads, beside the units): the authors' analytic
  /// rendering estimate and the standalone GMU vs atomic merge latency (both share only the
  /// per-item cost parameters with the units, not their schedule).
  void cross_check(const FrameDescriptor& d);
  void finish_iteration(const FrameDescriptor& d, IterationRecord& rec);
  /// The PEs' optimiser for the mapping step: the state of the optimiser block (OPT_ADDR) or,
  /// without one, the PEs' own (reset when the Gaussian count changes).
  golden::GaussianAdam<float>& load_optimizer(const FrameDescriptor& d);
  /// A mapping view's arithmetic after Step 5 (the PE output buffer's sum; on the last view the
  /// regulariser and the Adam step on `adam`): on the host thread of the backward pass.
  void mapping_step(const FrameDescriptor& d, golden::GaussianAdam<float>* adam);
  void pose_command(PoseCommand::Kind k, uint64_t addr, void* data, size_t size, bool update = false,
                    bool converged = false);
  /// Opens / closes the iteration window on every unit's Activity.
  void set_window(bool open);
  const timing::TimingParams& params_for(uint32_t tech);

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
  double frame_energy_j_ = 0;  ///< energy of the frame in flight (statistics block header)
  std::vector<float> scores_;
  int tables_w_ = -1, tables_h_ = -1;  ///< the image layout the WSU tables were recorded for
  std::unique_ptr<timing::TimingParams> params_;
  uint32_t params_tech_ = ~0u;
  std::vector<SubtileWorkload> subtiles_;           ///< the last iteration's, dispatch order
  std::vector<std::vector<uint32_t>> tile_gaussians_;
  std::vector<timing::GradientStats> last_stats_;
  std::vector<uint32_t> sub_walk_;         ///< per subtile: entries of its subtile list walked (subtile rules)
  std::vector<uint64_t> footprint_tests_;  ///< per subtile: footprint tests (footprint rule)
  IterationWork work_;
  uint64_t obs_addr_ = 0;
  uint64_t early_terminated_ = 0;  ///< pixels of the last iteration that stopped before their list's end
  // workload(): subtile layout of the last image size (reused while the size stays).
  std::vector<size_t> layout_tile_first_;
  /// Per tile (processing order): the REs' fetch stream (tile-list lines and 2D records) and,
  /// per entry, the pieces up to it (IterationWork::tile_pieces).
  std::vector<std::vector<platform::GatherPiece>> tile_pieces_;
  std::vector<std::vector<uint32_t>> tile_piece_end_;
  std::vector<std::vector<platform::GatherSummary>> tile_piece_sum_;
  // The observation reads per subtile (rebuilt when the layout or the planes change) and their
  // GSC walks per view (the last kObsViews observation addresses, least recently used replaced).
  void build_obs_gathers(IterationWork& w);
  static constexpr size_t kObsViews = 16;
  ObsGathers obs_gathers_;
  uint64_t obs_layout_ = 0, obs_gathers_key_[2] = {~uint64_t{0}, 0};
  struct ObsView {  // one observation address's walks, for the current obs_gathers_
    ObsWalks walks;
    uint64_t used = 0;
  };
  std::vector<ObsView> obs_views_;
  uint64_t obs_uses_ = 0;
  int layout_w_ = -1, layout_h_ = -1, layout_grid_x_ = -1, layout_tiles_ = -1;
  std::vector<const std::vector<uint32_t>*> analytic_counts_;
  /// Charges the energy since the last charge (the units' and the memory system's actions,
  /// leakage over the time) to the run; returns it.
  timing::EnergyBreakdown charge_energy();
  std::array<timing::UnitActions, timing::kUnitKinds> unit_actions() const;
  timing::MemoryActions memory_actions() const;
  timing::PlugInArea area_;
  timing::EnergyParams eparams_;
  std::function<timing::MemoryActions()> memory_probe_;
  std::array<timing::UnitActions, timing::kUnitKinds> actions_seen_{};
  timing::MemoryActions mem_seen_;
  sc_core::sc_time static_charged_;
  timing::EnergyBreakdown last_energy_, energy_total_;
  /// Cross-checks accumulated over the sampled iterations (docs/units.md).
  struct CrossChecks {
    uint64_t iterations = 0, sampled = 0;
    uint64_t unit_re_cycles = 0;    ///< the REs' end on the sampled iterations
    double analytic_cycles = 0;     ///< the authors' analytic rendering estimate
    uint64_t gmu_latency = 0, atomic_latency = 0;  ///< standalone merge latency, summed
    double fwd_unpaired = 0, fwd_paired = 0;         ///< forward phases without / with ideal pairing
  } checks_;
  struct Pending {
    bool sampled = false;
    double analytic = 0;
    uint64_t gmu_latency = 0, atomic_latency = 0;
    double fwd_unpaired = 0, fwd_paired = 0;
  } pending_;
  /// Per-pixel forward work inside the subtiles, over every simulated iteration (report).
  struct Imbalance {
    double subtiles = 0, cv_sum = 0, max_over_mean_sum = 0;
  } imbalance_;
  uint64_t ext_bytes_seen_ = 0;
  uint64_t generation_ = 0;
  IterationSnapshot* snapshot_pending_ = nullptr;
  bool simulate_units_ = true;
  uint64_t fast_forwarded_ = 0;
  uint64_t fragments_total_ = 0;
  std::vector<IterationRecord> history_;
  Totals totals_;
  std::unique_ptr<golden::Lookahead> lookahead_;  ///< before the job, which starts it
  /// Backward pass, Step 5 and the sampled cross-checks on the host threads while the units
  /// run. Last member: destroyed first, so a job still running finishes while its state exists.
  golden::BackgroundJob functional_job_;
};

}  // namespace rtgs::modules
