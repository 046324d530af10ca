// MonoGS keyframe selection and keyframe-window management (math doc §9.5, §9.6), as pure
// functions of visibilities and poses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/golden/types.hpp"

namespace rtgs::slam {

struct KeyframeParams {
  int kf_interval = 5;
  int window_size = 8;
  double kf_translation = 0.08;      ///< x median depth
  double kf_min_translation = 0.05;  ///< x median depth
  double kf_overlap = 0.9;           ///< IoU threshold
  double kf_cutoff = 0.3;            ///< window drop threshold (overlap coefficient)
};

/// |a ∧ b| / |a ∨ b| of two per-Gaussian visibility vectors (missing entries of the shorter one
/// count as 0). 0 when the union is empty.
double covisibility_iou(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);
/// Szymkiewicz–Simpson overlap |a ∧ b| / min(|a|, |b|); 0 when the minimum is 0.
double overlap_coefficient(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);
/// Number of non-zero entries.
size_t count_visible(const std::vector<uint8_t>& v);

/// Median of the rendered depth over pixels with depth > 0 and opacity > 0.95 (torch lower
/// median); 0 when no pixel qualifies (opacity may be empty: no opacity condition).
double median_depth(const golden::Image<float>& depth, const golden::Image<float>& opacity);

struct KeyframeCheck {
  bool check_time = false;  ///< frame - last_kf >= kf_interval
  double iou = 0;           ///< covisibility with the last keyframe
  double dist = 0;          ///< |t(T_k T_lastkf^-1)|
  double median_depth = 0;
  bool create = false;
};

/// MonoGS single-thread keyframe decision for frame `frame` with last keyframe `last_kf`
/// (window[0]) and a window of window_len keyframes:
///   create = (iou < kf_overlap ∧ dist > kf_min_translation·md) ∨ dist > kf_translation·md;
///   window_len < window_size: create = check_time ∧ iou < kf_overlap;
///   single thread: create = create ∧ check_time.
KeyframeCheck keyframe_decision(const KeyframeParams& p, int frame, int last_kf, size_t window_len,
                                const golden::Mat4<double>& T_cw, const golden::Mat4<double>& T_cw_last_kf,
                                double median_depth, const std::vector<uint8_t>& vis,
                                const std::vector<uint8_t>& vis_last_kf);

struct WindowEntry {
  int frame = 0;
  golden::Mat4<double> T_cw = golden::Mat4<double>::Identity();
  const std::vector<uint8_t>* visibility = nullptr;  ///< occlusion-aware visibility of the keyframe
};

struct WindowUpdate {
  std::vector<int> window;   ///< new window, newest first (new keyframe at [0])
  std::vector<int> removed;  ///< keyframes dropped (0, 1 or 2 of them)
};

/// MonoGS add_to_window: window = [new] + window; among positions >= 2 mark those with overlap
/// coefficient (with the new frame's visibility) <= kf_cutoff and drop the last (oldest) marked
/// one; if still longer than window_size drop, among positions >= 2, the argmax of
/// sqrt(|t(T_i T_new^-1)|) · Σ_{j>=2, j!=i} 1/(|t(T_i T_j^-1)| + 1e-6).
WindowUpdate add_to_window(const KeyframeParams& p, const WindowEntry& new_kf, const std::vector<WindowEntry>& window);

}  // namespace rtgs::slam
