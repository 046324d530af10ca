// Tests of the SE(3) maps used by Step 5 (pose update) and the TUM pose conversion.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "rtgs/golden/se3.hpp"

using namespace rtgs::golden;

namespace {
/// 4x4 matrix exponential of the twist [[hat(theta), rho], [0, 0]] by Taylor series.
Mat4<double> expm_twist(const Vec6<double>& tau) {
  Mat4<double> X = Mat4<double>::Zero();
  X.block<3, 3>(0, 0) = hat<double>(tau.tail<3>());
  X.block<3, 1>(0, 3) = tau.head<3>();
  Mat4<double> term = Mat4<double>::Identity(), sum = Mat4<double>::Identity();
  for (int k = 1; k < 60; ++k) {
    term = term * X / double(k);
    sum += term;
  }
  return sum;
}
}  // namespace

TEST_CASE("se3: hat, Exp against the matrix exponential, Log round trip", "[golden][se3]") {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> N(0.0, 1.0);
  const Vec3<double> a(1, 2, 3), b(-0.5, 0.25, 4);
  CHECK((hat<double>(a) * b - a.cross(b)).norm() < 1e-15);
  for (double mag : {0.0, 1e-9, 1e-7, 3e-6, 9.9e-6, 1.01e-5, 1e-4, 0.01, 0.5, 1.5, 3.0}) {
    for (int rep = 0; rep < 5; ++rep) {
      Vec6<double> tau;
      for (int k = 0; k < 6; ++k) tau[k] = N(rng);
      Vec3<double> th = tau.tail<3>();
      th = th / th.norm() * mag;
      tau.tail<3>() = th;
      const Mat4<double> T = se3_exp(tau);
      const double err = (T - expm_twist(tau)).norm();
      CAPTURE(mag, err, tau.norm());
      // Just above the 1e-5 switch the closed form (1 - cos phi)/phi^2 loses ~eps/phi^2
      // relative accuracy (cancellation, inherent to the reference formula): ~1e-11 at 1e-5.
      const double cancel = mag > 0 ? 4e-16 / mag * tau.head<3>().norm() : 0.0;
      CHECK(err < 1e-12 * std::max(1.0, tau.squaredNorm()) + cancel);
      const Mat3<double> R = T.block<3, 3>(0, 0);
      CHECK((R.transpose() * R - Mat3<double>::Identity()).norm() < 1e-12);
      const Vec3<double> ax = mag > 0 ? Vec3<double>(th / mag) : Vec3<double>(Vec3<double>::UnitX());
      CHECK((so3_exp<double>(th) - Eigen::AngleAxisd(mag, ax).toRotationMatrix()).norm() < 1e-12);
      const Vec6<double> back = se3_log(T);
      CHECK((back - tau).norm() < 1e-10 * std::max(1.0, tau.norm()));
    }
  }
  // float instantiation
  Vec6<float> tf;
  tf << 0.1f, -0.2f, 0.3f, 0.2f, 0.1f, -0.3f;
  CHECK((se3_log(se3_exp(tf)) - tf).norm() < 1e-5f);
}

TEST_CASE("se3: small-angle branches are continuous at phi = 1e-5", "[golden][se3]") {
  const Vec3<double> axis = Vec3<double>(0.3, -0.5, 0.8).normalized();
  const Vec3<double> rho(0.7, -1.1, 0.4);
  const double below = 1e-5 * (1 - 1e-9), above = 1e-5 * (1 + 1e-9);
  const Mat3<double> Rb = so3_exp<double>(axis * below), Ra = so3_exp<double>(axis * above);
  const Mat3<double> Vb = so3_left_jacobian<double>(axis * below), Va = so3_left_jacobian<double>(axis * above);
  // Across the branch switch the maps move only as much as the angle itself (|dR/dtheta| <=
  // sqrt(2)); the truncation error of the series branch (O(phi^3) for Exp) is below 1e-15.
  const double dth = (axis * above - axis * below).norm();
  CHECK((Rb - Ra).norm() < 2 * dth + 1e-15);
  CHECK((Vb - Va).norm() < 2 * dth + 1e-10);  // closed-form cancellation, see above
  // Series branch vs the closed form evaluated in long double just below the switch.
  {
    const long double phi = below;
    const Mat3<double> W = hat<double>(axis * below);
    const double s1 = double(std::sin(phi) / phi), c1 = double((1.0L - std::cos(phi)) / (phi * phi));
    const double v2 = double((phi - std::sin(phi)) / (phi * phi * phi));
    const Mat3<double> Rc = Mat3<double>::Identity() + s1 * W + c1 * W * W;
    const Mat3<double> Vc = Mat3<double>::Identity() + c1 * W + v2 * W * W;
    CHECK((Rc - Rb).norm() < 1e-15);
    CHECK((Vc - Vb).norm() < 1e-12);
  }
  Vec6<double> tb, ta;
  tb << rho, axis * below;
  ta << rho, axis * above;
  CHECK((se3_exp(tb) - se3_exp(ta)).norm() < 1e-10);
  // Exact at zero.
  CHECK(so3_exp<double>(Vec3<double>::Zero()) == Mat3<double>::Identity());
}

TEST_CASE("se3: TUM conversion and the MonoGS pose update", "[golden][se3]") {
  // Identity rotation, translation (1, 2, 3) camera-to-world -> T_cw translation (-1, -2, -3).
  const Mat4<double> T = T_cw_from_tum<double>(1, 2, 3, 0, 0, 0, 1);
  CHECK((T.block<3, 1>(0, 3) - Vec3<double>(-1, -2, -3)).norm() < 1e-15);
  // Round trip with a general pose (quaternion given unnormalised and with qw < 0).
  const Mat4<double> T2 = T_cw_from_tum<double>(0.5, -1.25, 2.0, 0.2, -0.4, 0.1, -0.8);
  const auto tum = tum_from_T_cw(T2);
  CHECK(tum[6] > 0);
  const Mat4<double> T3 = T_cw_from_tum(tum[0], tum[1], tum[2], tum[3], tum[4], tum[5], tum[6]);
  CHECK((T2 - T3).norm() < 1e-12);
  // c2w of T2 maps the camera origin to the TUM translation.
  const Mat4<double> c2w = se3_inverse(T2);
  CHECK((c2w.block<3, 1>(0, 3) - Vec3<double>(0.5, -1.25, 2.0)).norm() < 1e-12);
  CHECK((se3_inverse(T2) * T2 - Mat4<double>::Identity()).norm() < 1e-12);
  // update_pose: left multiplication, convergence on |tau| < 1e-4.
  Mat4<double> P = T2;
  Vec6<double> tau;
  tau << 1e-3, 0, 0, 0, 2e-3, 0;
  CHECK_FALSE(apply_left_update(P, tau));
  CHECK((P - se3_exp(tau) * T2).norm() < 1e-15);
  tau << 1e-5, 0, 0, 0, 2e-5, 0;
  CHECK(apply_left_update(P, tau));
}
