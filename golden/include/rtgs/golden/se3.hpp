// SE(3)/SO(3) maps for the camera pose (left perturbation T_cw <- Exp(tau) T_cw, tau = (rho,
// theta)) and TUM pose conversion; used by Step 5 (preprocessing BP: pose gradient / update).
#pragma once

#include <array>

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

/// Skew-symmetric matrix: hat(v) * w = v x w.
template <class S> Mat3<S> hat(const Vec3<S>& v);

/// SO(3) exponential (math doc §8): W = hat(theta), phi = |theta|,
/// I + (sin phi/phi) W + ((1 - cos phi)/phi^2) W^2; phi < 1e-5: I + W + W^2/2.
template <class S> Mat3<S> so3_exp(const Vec3<S>& theta);

/// SO(3) left Jacobian V (math doc §8): I + ((1 - cos phi)/phi^2) W + ((phi - sin phi)/phi^3) W^2;
/// phi < 1e-5: I + W/2 + W^2/6.
template <class S> Mat3<S> so3_left_jacobian(const Vec3<S>& theta);

/// SO(3) logarithm (rotation vector), via Eigen's angle-axis; angle in [0, pi].
template <class S> Vec3<S> so3_log(const Mat3<S>& R);

/// SE(3) exponential, tau = (rho, theta): [Exp_SO3(theta) | V(theta) rho] (MonoGS/WP convention).
template <class S> Mat4<S> se3_exp(const Vec6<S>& tau);

/// Inverse of se3_exp: theta = so3_log(R), rho = V(theta)^-1 t (solved with Eigen's LU).
template <class S> Vec6<S> se3_log(const Mat4<S>& T);

/// Rigid inverse [R^T | -R^T t].
template <class S> Mat4<S> se3_inverse(const Mat4<S>& T);

/// MonoGS `update_pose`: T_cw <- Exp(tau) T_cw. Returns |tau|_2 < threshold (converged).
template <class S> bool apply_left_update(Mat4<S>& T_cw, const Vec6<S>& tau, S threshold = S(1e-4));

/// TUM ground-truth line (tx, ty, tz, qx, qy, qz, qw) is camera-to-world; returns world->camera
/// T_cw = c2w^-1. The quaternion is normalised first.
template <class S> Mat4<S> T_cw_from_tum(S tx, S ty, S tz, S qx, S qy, S qz, S qw);

/// Inverse of T_cw_from_tum: {tx, ty, tz, qx, qy, qz, qw} of c2w = T_cw^-1, with qw >= 0.
template <class S> std::array<S, 7> tum_from_T_cw(const Mat4<S>& T_cw);

}  // namespace rtgs::golden
