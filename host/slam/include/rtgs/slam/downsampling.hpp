// RTGS dynamic downsampling (paper Sec. "Dynamic Downsampling") and the image resampling the
// SLAM loop uses for reduced-resolution tracking.
//
// Schedule (pixel counts): keyframes at R0; the j-th consecutive non-keyframe after a keyframe
// (j = 0 for the first) at R0 / max(start / m^j, max_divisor), i.e. the paper's
// R_n = min(R0/16 · m^(n-k-1), R0/4) with start = 16, max_divisor = 4, k = latest keyframe.
// A pixel-count divisor d becomes per-axis sizes round(W / sqrt(d)) x round(H / sqrt(d)) (at
// least 2 x 2, at most W x H).
#pragma once

#include <cstdint>

#include "rtgs/golden/tracking.hpp"
#include "rtgs/golden/types.hpp"

namespace rtgs::slam {

struct DownsampleSchedule {
  bool enabled = true;
  double m = 2.0;      ///< per-frame growth factor of the resolution (pixel count)
  int start = 16;      ///< first non-keyframe at R0 / start
  int max_divisor = 4; ///< non-keyframes reach at most R0 / max_divisor

  /// Pixel-count divisor of the j-th consecutive non-keyframe after a keyframe (j >= 0);
  /// 1 when disabled. Keyframes are always at divisor 1.
  double divisor(int j) const;
  /// Image size for a divisor d at full size (w0, h0).
  static void size_for(double d, int w0, int h0, int& w, int& h);
};

/// Area resampling (box filter with fractional pixel overlaps, as cv::INTER_AREA for
/// down-scaling) of every plane of `src` to w x h. Separable, accumulated in double.
golden::Image<float> resize_area(const golden::Image<float>& src, int w, int h);
/// Nearest-neighbour resampling: output pixel (x, y) takes source pixel
/// (floor((x + 0.5) W / w), floor((y + 0.5) H / h)) (clamped), so invalid zeros stay zeros and no
/// depth is mixed across edges.
golden::Image<float> resize_nearest(const golden::Image<float>& src, int w, int h);

/// Intrinsics of a full-resolution camera for rendering at w x h so that the render is the
/// (area-)downsampled full-resolution render. The golden rasterizer projects to
/// u = fx·x/z + cx − 0.5 on integer pixel indices (GD/MonoGS convention), i.e. its effective
/// principal point is cx − 0.5; Camera::scaled_to applied to that effective point gives
/// fx' = fx·s, cx' = cx·s (s = w/W; the same for y). Camera::scaled_to on cx itself
/// ((cx + 0.5)·s − 0.5) is right for OpenCV-convention pixels but would shift the reduced render
/// by 0.5·(1/s − 1) full-resolution pixels against a map fitted at full resolution (1.5 px at
/// R0/16), which biases reduced-resolution tracking.
golden::Camera<float> render_camera_scaled(const golden::Camera<float>& full, int w, int h);

/// Tracking observation at w x h from full-resolution colour and depth: colour by area, depth by
/// nearest, edge mask = golden::edge_mask(colour, TUM global-median rule x edge_threshold) on the
/// resized colour. w x h equal to the input size copies without resampling.
golden::Observation<float> make_observation(const golden::Image<float>& rgb, const golden::Image<float>& depth,
                                            int w, int h, double edge_threshold, bool with_edge = true);

}  // namespace rtgs::slam
