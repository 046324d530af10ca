// Steps 1-3 computed ahead on a host thread of their own, for inputs predicted before they exist
// (a simulation-speed device, docs/platform.md "Lookahead"): handed out only to a caller whose
// own inputs are bit-for-bit equal, so a result never differs from computing it there.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

/// Bitwise equality of what Steps 1-3 read (a float compares by its bits: -0 differs from +0).
bool same_bits(const GaussianMap<float>& a, const GaussianMap<float>& b);
bool same_bits(const Camera<float>& a, const Camera<float>& b);
bool same_bits(const Projected<float>& a, const Projected<float>& b);
bool same_bits(const TileBins& a, const TileBins& b);
bool same_bits(const SubtileBins& a, const SubtileBins& b);
/// Every field but `threads` (which never changes a result).
bool same_results(const RasterSettings& a, const RasterSettings& b);

class Lookahead {
 public:
  Lookahead();
  ~Lookahead();
  Lookahead(const Lookahead&) = delete;
  Lookahead& operator=(const Lookahead&) = delete;

  /// Starts Steps 1-3 for `map`, forward with `fwd`, all on one host thread, for the view the
  /// next take_projection call most likely asks for: the views seen so far repeat with a
  /// period (a mapping iteration's views come round in the same order, some of them with a
  /// refined pose), found from the last camera that recurs (one view per iteration: the same
  /// camera); only a camera seen at least twice is predicted. With the last call's projection
  /// settings. Drops what an earlier start left. False (nothing started) without a prediction.
  bool start(const GaussianMap<float>& map, const RasterSettings& fwd);
  /// Steps 1-2 for a caller's inputs: true (and the results copied out) if they are those of
  /// the last start (waiting for it if it still runs); false otherwise (without waiting), and
  /// that start is dropped. The camera and settings are kept for the next start's prediction.
  bool take_projection(const GaussianMap<float>& map, const Camera<float>& cam, const RasterSettings& proj,
                       bool subtiles, Projected<float>& p, TileBins& bins, SubtileBins& sub);
  /// Step 3 after a take_projection hit: true (and `out` swapped with the result) if the
  /// caller's projection, tile and subtile lists, camera and settings are those it was computed
  /// from.
  bool take_forward(const Projected<float>& p, const TileBins& bins, const SubtileBins& sub,
                    const Camera<float>& cam, const RasterSettings& fwd, ForwardResult<float>& out);

  struct Stats {
    uint64_t started = 0, projection_hits = 0, forward_hits = 0, misses = 0;
    double wait_s = 0;  ///< callers' time waiting for a start still running
  };
  Stats stats() const;

 private:
  enum class State { kIdle, kRunning, kReady, kProjectionTaken };
  void loop();
  bool predict(Camera<float>& next) const;
  void wait_done(std::unique_lock<std::mutex>& lk);

  mutable std::mutex mu_;
  std::condition_variable cv_;
  State state_ = State::kIdle;
  bool stop_ = false, go_ = false;
  bool dropped_ = false;  // the running start missed: it ends idle
  // inputs
  GaussianMap<float> map_;
  Camera<float> cam_;
  RasterSettings proj_rs_, fwd_rs_;
  bool subtiles_ = false;
  // The prediction's inputs: the cameras of the last take_projection calls (oldest first), the
  // last call's settings.
  std::vector<Camera<float>> history_;
  RasterSettings seen_rs_;
  bool seen_subtiles_ = false;
  // results
  Projected<float> p_;
  TileBins bins_;
  SubtileBins sub_;
  ForwardResult<float> fwd_;
  Stats stats_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace rtgs::golden
