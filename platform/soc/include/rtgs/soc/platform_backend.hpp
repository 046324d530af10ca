// The SLAM backend on the virtual platform (`--engine platform`): every tracking frame and
// every mapping iteration runs on the modelled RTGS units through the host driver
// (RTGS_execute / RTGS_check_status) and the SM firmware (preprocessing, sorting, pruning),
// with the map, observations and poses in the modelled shared memory. Must be used from the
// host CPU's thread (the SLAM loop runs inside the simulation).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "rtgs/firmware/protocol.hpp"
#include "rtgs/slam/backend.hpp"
#include "rtgs/slam/pruning.hpp"
#include "rtgs/soc/soc.hpp"

namespace rtgs::soc {

class PlatformBackend : public slam::Backend {
 public:
  PlatformBackend(Soc& soc, platform::HostCpu& host);
  std::string name() const override { return "platform"; }
  slam::TrackResult track(const slam::TrackRequest& r) override;
  slam::MapResult map_iteration(slam::MapRequest& r) override;
  /// Gaussian insertion as SM firmware: reads the keyframe observation from shared memory,
  /// runs the insertion kernel, appends the new Gaussians to the store, charges the cost model.
  golden::GaussianMap<float> insert_gaussians(const std::function<golden::GaussianMap<float>()>& kernel,
                                             size_t pixels) override;
  /// Densify / prune on the SMs: reads and rewrites the store, charges sm.prune_ns_per_gaussian.
  void sm_kernel(const std::string& name, const std::function<void()>& kernel, size_t items) override;
  uint64_t sm_busy_ns() const override;
  /// Busy time of each SM kernel times its power (sm.*_power_w).
  double sm_energy_j() const override;

  /// DRAM layout used for the SLAM buffers.
  struct Layout {
    uint64_t store, block, obs, grad, pose;
    uint64_t block_bytes, obs_bytes, grad_bytes;
  };
  const Layout& layout() const { return lay_; }

 private:
  /// Run `job` on the SM stand-in and wait for it; an exception in the job is rethrown here.
  void run_sm_job(const std::string& what, const std::function<void(platform::SmCluster&)>& job);
  std::map<std::string, uint64_t> snapshot() const;
  std::map<std::string, uint64_t> delta(const std::map<std::string, uint64_t>& before) const;
  void put_map(const golden::GaussianMap<float>& map);
  void put_obs(const golden::Observation<float>& obs);
  /// The SM kernels of a frame: preprocessing/sorting (and pruning when `policy` is set).
  firmware::FrameKernels preprocess_kernels(const golden::Camera<float>& cam, std::shared_ptr<slam::PruningPolicy> policy,
                                            double dilation_scale);
  /// Edge-GPU reference (tech.offload = false): the SM stand-in runs Steps 1-5 itself (golden
  /// maths), charged with the calibrated GPU throughput model; the RTGS units stay idle.
  slam::TrackResult gpu_track(const slam::TrackRequest& r);
  slam::MapResult gpu_map_iteration(slam::MapRequest& r);
  /// GPU cost of one rendered view (preprocess, sort, render, render BP, preprocess BP).
  static void charge_gpu_view(platform::SmCluster& sm, const Config& cfg, size_t gaussians, uint64_t keys,
                              uint64_t fragments, uint64_t bp_entries);
  golden::RasterSettings raster_settings() const;
  /// Runs one frame of the protocol; throws std::runtime_error naming the driver/SM error.
  void run_frame(bool keyframe, uint32_t iterations, uint32_t map_flags, const firmware::FrameKernels& k);

  Soc& soc_;
  platform::HostCpu& host_;
  Layout lay_{};
  uint32_t frame_counter_ = 0;
  std::shared_ptr<firmware::ProjectedBlock> prev_;
};

}  // namespace rtgs::soc
