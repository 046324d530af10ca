// SE(3)/SO(3) exponential and logarithm, TUM pose conversion (Step 5 pose update support).
#include "rtgs/golden/se3.hpp"

#include <Eigen/LU>

namespace rtgs::golden {

template <class S> Mat3<S> hat(const Vec3<S>& v) {
  Mat3<S> W;
  W << S(0), -v.z(), v.y(),
       v.z(), S(0), -v.x(),
       -v.y(), v.x(), S(0);
  return W;
}

template <class S> Mat3<S> so3_exp(const Vec3<S>& theta) {
  const Mat3<S> W = hat(theta);
  const Mat3<S> W2 = W * W;
  const S phi = theta.norm();
  if (phi < S(1e-5)) return Mat3<S>::Identity() + W + S(0.5) * W2;
  return Mat3<S>::Identity() + (std::sin(phi) / phi) * W + ((S(1) - std::cos(phi)) / (phi * phi)) * W2;
}

template <class S> Mat3<S> so3_left_jacobian(const Vec3<S>& theta) {
  const Mat3<S> W = hat(theta);
  const Mat3<S> W2 = W * W;
  const S phi = theta.norm();
  if (phi < S(1e-5)) return Mat3<S>::Identity() + S(0.5) * W + W2 / S(6);
  return Mat3<S>::Identity() + ((S(1) - std::cos(phi)) / (phi * phi)) * W +
         ((phi - std::sin(phi)) / (phi * phi * phi)) * W2;
}

template <class S> Vec3<S> so3_log(const Mat3<S>& R) {
  // Re-orthonormalise through the quaternion (robust for slightly non-orthogonal inputs).
  Eigen::Quaternion<S> q(R);
  q.normalize();
  const Eigen::AngleAxis<S> aa(q);
  return aa.angle() * aa.axis();
}

template <class S> Mat4<S> se3_exp(const Vec6<S>& tau) {
  const Vec3<S> rho = tau.template head<3>();
  const Vec3<S> theta = tau.template tail<3>();
  Mat4<S> T = Mat4<S>::Identity();
  T.template block<3, 3>(0, 0) = so3_exp(theta);
  T.template block<3, 1>(0, 3) = so3_left_jacobian(theta) * rho;
  return T;
}

template <class S> Vec6<S> se3_log(const Mat4<S>& T) {
  const Vec3<S> theta = so3_log<S>(T.template block<3, 3>(0, 0));
  const Vec3<S> t = T.template block<3, 1>(0, 3);
  const Vec3<S> rho = so3_left_jacobian(theta).partialPivLu().solve(t);
  Vec6<S> tau;
  for (int k = 0; k < 3; ++k) { tau[k] = rho[k]; tau[k + 3] = theta[k]; }
  return tau;
}

template <class S> Mat4<S> se3_inverse(const Mat4<S>& T) {
  Mat4<S> I = Mat4<S>::Identity();
  const Mat3<S> Rt = T.template block<3, 3>(0, 0).transpose();
  I.template block<3, 3>(0, 0) = Rt;
  I.template block<3, 1>(0, 3) = -Rt * T.template block<3, 1>(0, 3);
  return I;
}

template <class S> bool apply_left_update(Mat4<S>& T_cw, const Vec6<S>& tau, S threshold) {
  T_cw = se3_exp(tau) * T_cw;
  return tau.norm() < threshold;
}

template <class S> Mat4<S> T_cw_from_tum(S tx, S ty, S tz, S qx, S qy, S qz, S qw) {
  Eigen::Quaternion<S> q(qw, qx, qy, qz);
  q.normalize();
  Mat4<S> c2w = Mat4<S>::Identity();
  c2w.template block<3, 3>(0, 0) = q.toRotationMatrix();
  c2w.template block<3, 1>(0, 3) = Vec3<S>(tx, ty, tz);
  return se3_inverse(c2w);
}

template <class S> std::array<S, 7> tum_from_T_cw(const Mat4<S>& T_cw) {
  const Mat4<S> c2w = se3_inverse(T_cw);
  Eigen::Quaternion<S> q(Mat3<S>(c2w.template block<3, 3>(0, 0)));
  q.normalize();
  if (q.w() < S(0)) q.coeffs() = -q.coeffs();
  return {c2w(0, 3), c2w(1, 3), c2w(2, 3), q.x(), q.y(), q.z(), q.w()};
}

#define RTGS_SE3_INSTANTIATE(S)                                                           \
  template Mat3<S> hat<S>(const Vec3<S>&);                                                \
  template Mat3<S> so3_exp<S>(const Vec3<S>&);                                            \
  template Mat3<S> so3_left_jacobian<S>(const Vec3<S>&);                                  \
  template Vec3<S> so3_log<S>(const Mat3<S>&);                                            \
  template Mat4<S> se3_exp<S>(const Vec6<S>&);                                            \
  template Vec6<S> se3_log<S>(const Mat4<S>&);                                            \
  template Mat4<S> se3_inverse<S>(const Mat4<S>&);                                        \
  template bool apply_left_update<S>(Mat4<S>&, const Vec6<S>&, S);                        \
  template Mat4<S> T_cw_from_tum<S>(S, S, S, S, S, S, S);                                 \
  template std::array<S, 7> tum_from_T_cw<S>(const Mat4<S>&);
RTGS_SE3_INSTANTIATE(float)
RTGS_SE3_INSTANTIATE(double)
#undef RTGS_SE3_INSTANTIATE

}  // namespace rtgs::golden
