// The SLAM backend on the virtual platform (`--engine platform`): every tracking frame and
// every mapping iteration runs on the modelled RTGS units through the host driver
// (RTGS_execute / RTGS_check_status) and the SM firmware (preprocessing, sorting, pruning).
// Host software: it reaches the device only through the driver, the registers and the
// modelled memory — its buffer writes and reads are timed transactions of the host CPU, its
// per-frame figures come from the statistics block the units write, the Gaussians' optimiser
// state lives in the optimiser block the PEs read and write. Must be used from the host CPU's
// thread (the SLAM loop runs inside the simulation).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rtgs/common/config.hpp"
#include "rtgs/firmware/device_blocks.hpp"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/firmware/plugin.hpp"
#include "rtgs/firmware/plugin.hpp"
#include "rtgs/firmware/protocol.hpp"
#include "rtgs/platform/host_cpu.hpp"
#include "rtgs/platform/sm_cluster.hpp"
#include "rtgs/slam/backend.hpp"
#include "rtgs/slam/pruning.hpp"

namespace rtgs::golden {
class Lookahead;
}

namespace rtgs::slam {

class PlatformBackend : public Backend {
 public:
  /// Simulator-side instrumentation for the per-frame counters that no device register holds
  /// (interconnect and DRAM bytes by initiator); may be empty.
  using Probe = std::function<std::map<std::string, uint64_t>()>;
  /// DRAM at bus address 0 of cfg.dram.size_mb MiB (memory_map.yaml).
  PlatformBackend(const Config& cfg, platform::HostCpu& host, platform::SmCluster& sm, Probe probe = {});
  /// Steps 1-3 computed ahead (the accelerator's, sim.lookahead): the SMs' preprocessing
  /// kernel takes them when its inputs are equal. Null: always computed in place.
  void set_lookahead(golden::Lookahead* ahead) { ahead_ = ahead; }
  /// `run --firmware lib.so`: the plug-in runs Steps 1-2 of every RTGS frame, the tracking
  /// frames' pruning (its render mask at Layout::mask) and the keyframe insertion
  /// (docs/firmware.md).
  void set_firmware(std::shared_ptr<const firmware::FirmwarePlugin> fw) { firmware_ = std::move(fw); }
  std::string name() const override { return "platform"; }
  TrackResult track(const TrackRequest& r) override;
  MapResult map_iteration(MapRequest& r) override;
  /// Gaussian insertion as SM firmware: reads the keyframe observation from shared memory,
  /// runs the insertion kernel, appends the new Gaussians to the store, charges the cost model.
  golden::GaussianMap<float> insert_gaussians(const std::function<golden::GaussianMap<float>()>& kernel,
                                             size_t pixels, const InsertionInfo& info) override;
  /// Densify / prune on the SMs: reads and rewrites the store, charges sm.prune_ns_per_gaussian.
  void sm_kernel(const std::string& name, const std::function<void()>& kernel, size_t items) override;
  uint64_t sm_busy_ns() const override;
  /// Busy time of each SM kernel times its power (sm.*_power_w).
  double sm_energy_j() const override;

  /// DRAM layout of the SLAM buffers (bus addresses and capacities).
  struct Layout {
    uint64_t store, opt, block, obs, grad, stats, pose, mask;
    uint64_t store_bytes, opt_bytes, block_bytes, obs_bytes, grad_bytes, stats_bytes, mask_bytes;
  };
  const Layout& layout() const { return lay_; }
  /// Bytes the host wrote into and read from shared memory so far (timed transactions).
  uint64_t host_bytes_written() const { return host_written_; }
  uint64_t host_bytes_read() const { return host_read_; }

 private:
  /// A host buffer in shared memory and what the host last wrote or read there: a put writes
  /// only the 4 KiB pages that changed since (the host updates its buffers in place).
  struct Region {
    uint64_t addr = 0, capacity = 0;
    std::vector<uint8_t> shadow;
    bool valid = false;
  };
  void put(Region& r, uint64_t bytes, const std::function<void(uint8_t*)>& produce, const char* what);
  void get(Region& r, uint64_t bytes, const std::function<void(const uint8_t*)>& consume);
  void put_map(const golden::GaussianMap<float>& map);
  void put_obs(const golden::Observation<float>& obs);
  void put_pose(const golden::Mat4<float>& T, float exp_a, float exp_b);
  firmware::PoseBlock get_pose();
  /// The statistics block of the frame just run (checks it is that frame's).
  const firmware::FrameStats& read_stats(uint32_t frame, uint32_t seq);
  /// Per-unit cycles and traffic of the frame just read (counters of Track/MapResult).
  void add_counters(std::map<std::string, uint64_t>& c) const;
  /// Run `job` on the SM stand-in and wait for it; an exception in the job is rethrown here.
  void run_sm_job(const std::string& what, const std::function<void(platform::SmCluster&)>& job);
  std::map<std::string, uint64_t> probe_delta(const std::map<std::string, uint64_t>& before) const;
  /// The SM kernels of a frame: preprocessing/sorting (and pruning when `policy` is set).
  firmware::FrameKernels preprocess_kernels(const golden::Camera<float>& cam, std::shared_ptr<PruningPolicy> policy,
                                            double dilation_scale, bool keyframe);
  /// Steps 1-2 (and, prune_n > 0, pruning over that many Gaussians with the render mask at
  /// Layout::mask) by the firmware plug-in.
  firmware::FrameKernels plugin_kernels(const golden::Camera<float>& cam, const golden::RasterSettings& rs,
                                        bool keyframe, size_t prune_n);
  /// Edge-GPU reference (tech.offload = false): the SM stand-in runs Steps 1-5 itself (golden
  /// maths), charged with the calibrated GPU throughput model; the RTGS units stay idle.
  TrackResult gpu_track(const TrackRequest& r);
  MapResult gpu_map_iteration(MapRequest& r);
  /// GPU cost of one rendered view (preprocess, sort, render, render BP, preprocess BP).
  static void charge_gpu_view(platform::SmCluster& sm, const Config& cfg, size_t gaussians, uint64_t keys,
                              uint64_t fragments, uint64_t bp_entries);
  golden::RasterSettings raster_settings() const;
  /// Runs one frame of the protocol; throws std::runtime_error naming the driver/SM error.
  /// Returns the frame's (id, sequence number).
  std::pair<uint32_t, uint32_t> run_frame(bool keyframe, uint32_t iterations, uint32_t map_flags,
                                          const firmware::FrameKernels& k, bool optimizer);

  const Config& cfg_;
  platform::HostCpu& host_;
  platform::SmCluster& sm_;
  Probe probe_;
  Layout lay_{};
  Region store_, opt_, obs_;
  std::vector<uint8_t> staging_;
  firmware::FrameStats stats_;
  uint64_t host_written_ = 0, host_read_ = 0;
  uint32_t frame_counter_ = 0;
  std::shared_ptr<firmware::ProjectedBlock> prev_;
  golden::Lookahead* ahead_ = nullptr;
  std::shared_ptr<const firmware::FirmwarePlugin> firmware_;
};

}  // namespace rtgs::slam
