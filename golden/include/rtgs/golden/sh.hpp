// View-dependent colour from real spherical harmonics (degree 0..3) and its backward: the colour
// part of Step 1 (preprocessing, math doc §1.1) and of Step 5 (preprocessing BP, §7.6).
#pragma once

#include <cstdint>

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

inline constexpr double kSH_C1 = 0.4886025119029199;
inline constexpr double kSH_C2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005,
                                     -1.0925484305920792, 0.5462742152960396};
inline constexpr double kSH_C3[7] = {-0.5900435899266435, 2.890611442640554, -0.4570457994644658,
                                     0.3731763325901154,  -0.4570457994644658, 1.445305721320277,
                                     -0.5900435899266435};

/// Basis values Y_k(d), k < (degree+1)^2, for a unit direction d (k order of math doc §1.1).
template <class S> void sh_basis(int degree, const Vec3<S>& d, S* Y);

/// Colour of one Gaussian. dir = mu - camera_centre (need not be normalised; unused at degree 0).
/// f_dc: 3 values; f_rest: coefficient-major [k*3 + ch] for k = 0 .. (degree+1)^2 - 2 (band >= 1;
/// may be null at degree 0). rgb_ch = sum_k f_k,ch Y_k + 0.5, then max(., 0); clamped[ch] = 1 when
/// the value before the clamp was < 0 (backward zeroes that channel's gradient).
template <class S>
void sh_to_rgb(int degree, const S* f_dc, const S* f_rest, const Vec3<S>& dir, S rgb[3], uint8_t clamped[3]);

/// Backward of sh_to_rgb. dL_drgb: gradient w.r.t. the (clamped) colour. Writes (assigns)
/// dL_dfdc[3] and dL_dfrest[0 .. 3*((degree+1)^2-1)) when non-null, and returns dL/dmu of the
/// view-direction path (zero at degree 0): (I - d d^T)/|dir| * dL/dd, d = dir/|dir|.
/// clamped: the forward's clamp flags, or null to recompute them here exactly as sh_to_rgb does
/// (from the same basis the backward evaluates anyway).
template <class S>
Vec3<S> sh_to_rgb_backward(int degree, const S* f_dc, const S* f_rest, const Vec3<S>& dir, const S dL_drgb[3],
                           const uint8_t clamped[3], S* dL_dfdc, S* dL_dfrest);

}  // namespace rtgs::golden
