// Rendering-quality metrics PSNR and SSIM exactly as MonoGS's evaluation (§10.2, eval_rendering).
#pragma once

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

/// MonoGS PSNR: mask = elements (every channel of every pixel) with gt > 0;
/// MSE over the masked elements; PSNR = 20·log10(1/sqrt(MSE)) (peak 1).
/// Identical images on the mask (MSE = 0) give +infinity, as torch does (callers that average
/// PSNRs over frames must handle it). An empty mask (GT all <= 0) gives NaN, as torch's mean of
/// an empty tensor. Accumulates in double. Throws std::invalid_argument on a size mismatch.
template <class S>
double psnr(const Image<S>& img, const Image<S>& gt);

/// MonoGS SSIM: 11×11 Gaussian window σ = 1.5 (1-D weights normalised to sum 1, window = outer
/// product), per channel, zero padding 5 (same-size output), C1 = 0.01², C2 = 0.03²,
/// SSIM map = ((2μ1μ2 + C1)(2σ12 + C2)) / ((μ1² + μ2² + C1)(σ1² + σ2² + C2)) with
/// σ² = E[x²] − μ², returns the mean of the map over all channels and pixels.
/// Symmetric in its arguments; computed in double with a separable window.
template <class S>
double ssim(const Image<S>& a, const Image<S>& b);

/// The per-element SSIM map (same layout as the inputs) whose mean ssim() returns.
template <class S>
Image<double> ssim_map(const Image<S>& a, const Image<S>& b);

/// The normalised 1-D Gaussian of the SSIM window (size 11, σ 1.5).
const double* ssim_window_1d();

}  // namespace rtgs::golden
