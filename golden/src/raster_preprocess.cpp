// Per-Gaussian projection (Step 1 preprocessing, math doc §1-§3) and its backward with the
// camera-pose gradient (Step 5 preprocessing BP, math doc §7-§8).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rtgs/golden/parallel.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/sh.hpp"

namespace rtgs::golden {

void RasterSettings::validate() const {
  if (tile <= 0 || subtile <= 0 || tile % subtile != 0)
    throw std::invalid_argument("RasterSettings: tile must be a positive multiple of subtile");
  if (subtile > 16) throw std::invalid_argument("RasterSettings: subtile must be <= 16");
  if (threads < 1) throw std::invalid_argument("RasterSettings: threads must be >= 1");
  if (!(alpha_cap > 0.0 && alpha_cap < 1.0) || !(alpha_min > 0.0 && alpha_min < alpha_cap)) throw std::invalid_argument("RasterSettings: need 0 < alpha_min < alpha_cap < 1");
  if (sh_degree > 3) throw std::invalid_argument("RasterSettings: sh_degree must be <= 3");
}

template <class S> size_t Projected<S>::num_visible() const {
  return size_t(std::count_if(radius.begin(), radius.end(), [](int32_t r) { return r > 0; }));
}
template <class S> uint64_t Projected<S>::num_intersections() const {
  uint64_t n = 0;
  for (uint32_t t : tiles_touched) n += t;
  return n;
}

template <class S> Mat3<S> quat_to_rotmat(const Vec4<S>& q) {
  const S r = q[0], x = q[1], y = q[2], z = q[3];
  Mat3<S> R;
  R << S(1) - S(2) * (y * y + z * z), S(2) * (x * y - r * z), S(2) * (x * z + r * y),
       S(2) * (x * y + r * z), S(1) - S(2) * (x * x + z * z), S(2) * (y * z - r * x),
       S(2) * (x * z - r * y), S(2) * (y * z + r * x), S(1) - S(2) * (x * x + y * y);
  return R;
}

namespace {

constexpr size_t kChunk = 1024;  // Gaussians per parallel task

template <class S> int active_degree(const GaussianMap<S>& m, const RasterSettings& s) {
  return s.sh_degree < 0 ? m.sh_degree : std::min(s.sh_degree, m.sh_degree);
}

/// int((value) / tile) with C truncation, clamped to [0, hi] (robust to huge / non-finite values).
template <class S> int trunc_clamp(S value, int hi) {
  if (!(value > S(0))) return 0;  // also NaN
  if (value >= S(hi)) return hi;
  return std::min(hi, std::max(0, int(value)));
}

template <class S> void check_inputs(const GaussianMap<S>& map, const Camera<S>& cam, const RasterSettings& s) {
  s.validate();
  map.check();
  if (map.sh_degree < 0 || map.sh_degree > 3) throw std::invalid_argument("GaussianMap: sh_degree must be 0..3");
  if (cam.width <= 0 || cam.height <= 0) throw std::invalid_argument("Camera: empty image size");
}

/// Shared EWA set-up of Step 1 and Step 5 for one Gaussian (camera-space point p).
template <class S> struct Ewa {
  S x, y, z;        // p_C
  S xc, yc;         // clamped x', y'
  bool mx, my;      // direction inside the clamp
  Eigen::Matrix<S, 2, 3> J, M;
  S a, b, c;        // dilated 2D covariance
};

template <class S>
void ewa(const Vec3<S>& p, const Mat3<S>& Rcw, const Mat3<S>& Sigma, S fx, S fy, S limx, S limy, S dilation,
         Ewa<S>& e) {
  e.x = p.x(); e.y = p.y(); e.z = p.z();
  const S txtz = e.x / e.z, tytz = e.y / e.z;
  e.mx = !(txtz < -limx || txtz > limx);
  e.my = !(tytz < -limy || tytz > limy);
  e.xc = std::min(limx, std::max(-limx, txtz)) * e.z;
  e.yc = std::min(limy, std::max(-limy, tytz)) * e.z;
  const S z2 = e.z * e.z;
  e.J << fx / e.z, S(0), -(fx * e.xc) / z2,
         S(0), fy / e.z, -(fy * e.yc) / z2;
  e.M = e.J * Rcw;
  const Eigen::Matrix<S, 2, 2> cov = e.M * Sigma * e.M.transpose();
  e.a = cov(0, 0) + dilation;
  e.b = cov(0, 1);
  e.c = cov(1, 1) + dilation;
}

template <class S> Mat3<S> sym_from6(const S* c) {
  Mat3<S> m;
  m << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  return m;
}

}  // namespace

// ----------------------------------------------------------------------------------- Step 1

namespace {
/// A Projected's size, grid and SH degree for (map, cam, s), no per-Gaussian data yet.
template <class S>
Projected<S> projected_header(const GaussianMap<S>& map, const Camera<S>& cam, const RasterSettings& s) {
  Projected<S> P;
  P.width = cam.width;
  P.height = cam.height;
  P.tile = s.tile;
  P.grid_x = (cam.width + s.tile - 1) / s.tile;
  P.grid_y = (cam.height + s.tile - 1) / s.tile;
  P.sh_degree = active_degree(map, s);
  return P;
}
}  // namespace

template <class S>
Projected<S> preprocess(const GaussianMap<S>& map, const Camera<S>& cam, const RasterSettings& s,
                        const uint8_t* active_mask) {
  check_inputs(map, cam, s);
  const size_t n = map.size();
  Projected<S> P = projected_header(map, cam, s);
  P.radius.assign(n, 0);
  P.mean2d.assign(2 * n, S(0));
  P.conic.assign(3 * n, S(0));
  P.opacity.assign(n, S(0));
  P.depth.assign(n, S(0));
  P.rgb.assign(3 * n, S(0));
  P.clamped.assign(3 * n, 0);
  P.cov3d.assign(6 * n, S(0));
  P.rect.assign(4 * n, 0);
  P.tiles_touched.assign(n, 0);

  const S W = S(cam.width), H = S(cam.height);
  const S fx = cam.fx, fy = cam.fy;
  const S limx = S(s.fov_clamp) * (W / (S(2) * fx)), limy = S(s.fov_clamp) * (H / (S(2) * fy));
  const S near = S(s.near_plane), dil = S(s.dilation), T = S(s.tile);
  const Mat3<S> Rcw = cam.R;
  const Vec3<S> tcw = cam.t;
  const Vec3<S> campos = cam.center();
  const int deg = P.sh_degree;
  const size_t rest = size_t(map.stride(ParamGroup::f_rest));
  const int gx = P.grid_x, gy = P.grid_y;

  auto one = [&](size_t i) {
    if (active_mask && !active_mask[i]) return;
    const Vec3<S> mu = map.mean(i);
    const Vec3<S> pc = Rcw * mu + tcw;
    if (!(pc.z() > near)) return;
    const S u = fx * pc.x() / pc.z() + cam.cx - S(0.5);
    const S v = fy * pc.y() / pc.z() + cam.cy - S(0.5);
    // 3D covariance Sigma = R S S^T R^T.
    const Mat3<S> Rq = quat_to_rotmat<S>(map.quat(i));
    const Vec3<S> sc = map.scale(i);
    const Mat3<S> L = Rq * sc.asDiagonal();
    const Mat3<S> Sigma = L * L.transpose();
    Ewa<S> e;
    ewa<S>(pc, Rcw, Sigma, fx, fy, limx, limy, dil, e);
    const S det = e.a * e.c - e.b * e.b;
    if (det == S(0)) return;
    const S det_inv = S(1) / det;
    const S mid = S(0.5) * (e.a + e.c);
    const S disc = std::sqrt(std::max(S(0.1), mid * mid - det));
    const S l1 = mid + disc, l2 = mid - disc;
    const S rf = std::ceil(S(3) * std::sqrt(std::max(l1, l2)));
    if (!(rf >= S(1)) || !std::isfinite(u) || !std::isfinite(v)) return;
    const int r = rf > S(1 << 30) ? (1 << 30) : int(rf);
    const S rs = S(r);
    const int rx0 = trunc_clamp<S>((u - rs) / T, gx), ry0 = trunc_clamp<S>((v - rs) / T, gy);
    const int rx1 = trunc_clamp<S>((u + rs + T - S(1)) / T, gx), ry1 = trunc_clamp<S>((v + rs + T - S(1)) / T, gy);
    const long area = long(rx1 - rx0) * long(ry1 - ry0);
    if (area <= 0) return;

    P.radius[i] = r;
    P.mean2d[2 * i] = u;
    P.mean2d[2 * i + 1] = v;
    P.conic[3 * i] = e.c * det_inv;
    P.conic[3 * i + 1] = -e.b * det_inv;
    P.conic[3 * i + 2] = e.a * det_inv;
    P.opacity[i] = map.opacity_act(i);
    P.depth[i] = pc.z();
    const S cv[6] = {Sigma(0, 0), Sigma(0, 1), Sigma(0, 2), Sigma(1, 1), Sigma(1, 2), Sigma(2, 2)};
    std::copy(cv, cv + 6, P.cov3d.begin() + long(6 * i));
    P.rect[4 * i] = rx0;
    P.rect[4 * i + 1] = ry0;
    P.rect[4 * i + 2] = rx1;
    P.rect[4 * i + 3] = ry1;
    P.tiles_touched[i] = uint32_t(area);
    sh_to_rgb<S>(deg, &map.f_dc[3 * i], rest ? &map.f_rest[rest * i] : nullptr, mu - campos, &P.rgb[3 * i],
                 &P.clamped[3 * i]);
  };
  parallel_for(s.threads, (n + kChunk - 1) / kChunk, [&](size_t task, int) {
    const size_t e = std::min(n, (task + 1) * kChunk);
    for (size_t i = task * kChunk; i < e; ++i) one(i);
  });
  return P;
}

template <class S>
Projected<S> preprocess_intermediates(const GaussianMap<S>& map, const Camera<S>& cam, const RasterSettings& s,
                                      const std::vector<int32_t>& radius) {
  check_inputs(map, cam, s);
  const size_t n = map.size();
  if (radius.size() != n) throw std::invalid_argument("preprocess_intermediates: radii and map sizes differ");
  Projected<S> P = projected_header(map, cam, s);
  P.radius = radius;
  P.opacity.assign(n, S(0));
  P.clamped.assign(3 * n, 0);
  P.cov3d.assign(6 * n, S(0));
  const Vec3<S> campos = cam.center();
  const int deg = P.sh_degree;
  const size_t rest = size_t(map.stride(ParamGroup::f_rest));
  parallel_for(s.threads, (n + kChunk - 1) / kChunk, [&](size_t task, int) {
    const size_t e = std::min(n, (task + 1) * kChunk);
    S rgb[3];
    for (size_t i = task * kChunk; i < e; ++i) {
      if (radius[i] <= 0) continue;
      // As preprocess(): Sigma = R S S^T R^T, the activated opacity, the SH colour's clamp.
      const Mat3<S> Rq = quat_to_rotmat<S>(map.quat(i));
      const Vec3<S> sc = map.scale(i);
      const Mat3<S> L = Rq * sc.asDiagonal();
      const Mat3<S> Sigma = L * L.transpose();
      P.opacity[i] = map.opacity_act(i);
      const S cv[6] = {Sigma(0, 0), Sigma(0, 1), Sigma(0, 2), Sigma(1, 1), Sigma(1, 2), Sigma(2, 2)};
      std::copy(cv, cv + 6, P.cov3d.begin() + long(6 * i));
      sh_to_rgb<S>(deg, &map.f_dc[3 * i], rest ? &map.f_rest[rest * i] : nullptr, map.mean(i) - campos, rgb,
                   &P.clamped[3 * i]);
    }
  });
  return P;
}

// ----------------------------------------------------------------------------------- Step 5

namespace {
/// Step 5 for the Gaussians with radius[i] > 0. P: Step 1's intermediates (cov3d, opacity,
/// clamped), or null to recompute them per Gaussian from the map inside the pass (as
/// preprocess_intermediates() does, so the result is the same bit for bit).
template <class S>
PreprocessGrads<S> preprocess_backward_impl(const GaussianMap<S>& map, const Camera<S>& cam, const Projected<S>* P,
                                            const std::vector<int32_t>& radius, int deg, const Grad2D<S>& g2,
                                            const RasterSettings& s, bool want_param_grads, bool want_pose,
                                            bool want_per_gaussian) {
  const size_t n = map.size();
  PreprocessGrads<S> out;
  if (want_param_grads) out.grads = map.zeros_like();
  std::vector<Vec6<S>> pose_i;
  if (want_pose) pose_i.assign(n, Vec6<S>::Zero());
  if (want_per_gaussian) {
    out.dL_dmean3d.assign(3 * n, S(0));
    out.dL_dcov3d.assign(6 * n, S(0));
    out.mean3d_grad_norm.assign(n, S(0));
    out.cov3d_grad_norm.assign(n, S(0));
  }
  if (!want_param_grads && !want_pose && !want_per_gaussian) return out;

  const S W = S(cam.width), H = S(cam.height);
  const S fx = cam.fx, fy = cam.fy;
  const S limx = S(s.fov_clamp) * (W / (S(2) * fx)), limy = S(s.fov_clamp) * (H / (S(2) * fy));
  const S dil = S(s.dilation);
  const Mat3<S> Rcw = cam.R;
  const Vec3<S> tcw = cam.t;
  const Vec3<S> campos = cam.center();
  const size_t rest = size_t(map.stride(ParamGroup::f_rest));
  const bool iso = map.isotropic;
  // WP path-1 approximation: (W/2)*P02 = cx - W/2, (H/2)*P12 = cy - H/2.
  const S wp_ox = cam.cx - S(0.5) * W, wp_oy = cam.cy - S(0.5) * H;

  auto one = [&](size_t i) {
    if (radius[i] <= 0) return;
    const Vec3<S> mu = map.mean(i);
    const Vec3<S> pc = Rcw * mu + tcw;
    // R, S and L = R S, once: for the recomputed covariance and the raw-parameter gradients.
    Mat3<S> Rq = Mat3<S>::Zero(), Lm = Mat3<S>::Zero();
    Vec3<S> sc = Vec3<S>::Zero();
    if (!P || want_param_grads) {
      Rq = quat_to_rotmat<S>(map.quat(i));
      sc = map.scale(i);
      Lm = Rq * sc.asDiagonal();
    }
    Mat3<S> Sigma;
    if (P) {
      Sigma = sym_from6(&P->cov3d[6 * i]);
    } else {  // as preprocess(): Sigma = R S S^T R^T, kept as its 6 stored values
      const Mat3<S> full = Lm * Lm.transpose();
      const S cv[6] = {full(0, 0), full(0, 1), full(0, 2), full(1, 1), full(1, 2), full(2, 2)};
      Sigma = sym_from6(cv);
    }
    Ewa<S> e;
    ewa<S>(pc, Rcw, Sigma, fx, fy, limx, limy, dil, e);

    // §7.1 conic -> dilated 2D covariance (conic B gradient in the stored half convention).
    const S gA = g2.conic[3 * i], gB = g2.conic[3 * i + 1], gC = g2.conic[3 * i + 2];
    const S a = e.a, b = e.b, c = e.c;
    const S den = a * c - b * b;
    const S den2inv = s.parity_gd_conic_eps ? S(1) / (den * den + S(1e-7)) : S(1) / (den * den);
    S da = 0, db = 0, dc = 0;
    if (den2inv != S(0) && std::isfinite(den2inv)) {
      da = den2inv * (-c * c * gA + S(2) * b * c * gB - b * b * gC);
      dc = den2inv * (-a * a * gC + S(2) * a * b * gB - b * b * gA);
      db = den2inv * S(2) * (b * c * gA - (a * c + b * b) * gB + a * b * gC);
    }
    Eigen::Matrix<S, 2, 2> Gs;
    Gs << da, S(0.5) * db, S(0.5) * db, dc;
    // §7.2 -> 3D covariance and -> M.
    const Mat3<S> dSigma = e.M.transpose() * Gs * e.M;
    const Eigen::Matrix<S, 2, 3> dM = S(2) * Gs * e.M * Sigma;
    // §7.3 M -> J -> camera-space point.
    const Eigen::Matrix<S, 2, 3> dJ = dM * Rcw.transpose();
    const S z = e.z, z2 = z * z, z3 = z2 * z;
    const S kx = (s.parity_gd_fov_clamp_grad || e.mx) ? S(2) : S(1);
    const S ky = (s.parity_gd_fov_clamp_grad || e.my) ? S(2) : S(1);
    Vec3<S> gJ;
    gJ.x() = (e.mx ? S(1) : S(0)) * (-fx / z2) * dJ(0, 2);
    gJ.y() = (e.my ? S(1) : S(0)) * (-fy / z2) * dJ(1, 2);
    gJ.z() = -fx / z2 * dJ(0, 0) - fy / z2 * dJ(1, 1) + kx * fx * e.xc / z3 * dJ(0, 2) +
             ky * fy * e.yc / z3 * dJ(1, 2);
    // §7.4 projected mean (unclamped point), §7.5 depth.
    const S du = g2.mean2d[2 * i], dv = g2.mean2d[2 * i + 1];
    const Vec3<S> gP(du * fx / z, dv * fy / z, -du * fx * e.x / z2 - dv * fy * e.y / z2);
    const Vec3<S> gZ(S(0), S(0), g2.depth[i]);
    // §7.6 SH colour -> coefficients and view direction.
    const S drgb[3] = {g2.rgb[3 * i], g2.rgb[3 * i + 1], g2.rgb[3 * i + 2]};
    S* gdc = want_param_grads ? &out.grads.f_dc[3 * i] : nullptr;
    S* grest = (want_param_grads && rest) ? &out.grads.f_rest[rest * i] : nullptr;
    const Vec3<S> gSH = sh_to_rgb_backward<S>(deg, &map.f_dc[3 * i], rest ? &map.f_rest[rest * i] : nullptr,
                                              mu - campos, drgb, P ? &P->clamped[3 * i] : nullptr, gdc, grest);
    const Vec3<S> dmu = Rcw.transpose() * (gP + gJ + gZ) + gSH;

    if (want_param_grads) {
      GaussianMap<S>& G = out.grads;
      for (int k = 0; k < 3; ++k) G.xyz[3 * i + k] = dmu[k];
      // §7.7 covariance -> activated scale and normalised quaternion.
      const Vec4<S> q = map.quat(i);
      const Mat3<S> dL = S(2) * dSigma * Lm;
      Vec3<S> ds;
      for (int k = 0; k < 3; ++k) ds[k] = Rq.col(k).dot(dL.col(k));
      const Mat3<S> dR = dL * sc.asDiagonal();
      const S qw = q[0], qx = q[1], qy = q[2], qz = q[3];
      Vec4<S> dq;
      dq[0] = S(2) * (qz * (dR(1, 0) - dR(0, 1)) + qy * (dR(0, 2) - dR(2, 0)) + qx * (dR(2, 1) - dR(1, 2)));
      dq[1] = S(2) * (qy * (dR(1, 0) + dR(0, 1)) + qz * (dR(2, 0) + dR(0, 2)) + qw * (dR(2, 1) - dR(1, 2))) -
              S(4) * qx * (dR(1, 1) + dR(2, 2));
      dq[2] = S(2) * (qx * (dR(1, 0) + dR(0, 1)) + qw * (dR(0, 2) - dR(2, 0)) + qz * (dR(2, 1) + dR(1, 2))) -
              S(4) * qy * (dR(0, 0) + dR(2, 2));
      dq[3] = S(2) * (qw * (dR(1, 0) - dR(0, 1)) + qx * (dR(2, 0) + dR(0, 2)) + qy * (dR(2, 1) + dR(1, 2))) -
              S(4) * qz * (dR(0, 0) + dR(1, 1));
      // §7.8 activation Jacobians.
      if (iso) {
        G.scaling[i] = sc[0] * ds[0] + sc[1] * ds[1] + sc[2] * ds[2];
      } else {
        for (int k = 0; k < 3; ++k) G.scaling[3 * i + k] = sc[k] * ds[k];
      }
      const S o = P ? P->opacity[i] : map.opacity_act(i);
      G.opacity[i] = o * (S(1) - o) * g2.opacity[i];
      const Vec4<S> qr(map.rotation[4 * i], map.rotation[4 * i + 1], map.rotation[4 * i + 2], map.rotation[4 * i + 3]);
      const S qn = std::max(qr.norm(), S(1e-12));
      const Vec4<S> dqr = (dq - q * q.dot(dq)) / qn;
      for (int k = 0; k < 4; ++k) G.rotation[4 * i + k] = dqr[k];
    }

    if (want_pose) {
      // §8: left perturbation; for a camera-space gradient g: rho += g, theta += p x g.
      Vec3<S> gPp = gP;
      if (s.parity_wp_pose) gPp.z() += -(du * wp_ox + dv * wp_oy) / z;
      const Vec3<S> pJ = s.parity_wp_pose ? Vec3<S>(e.xc, e.yc, e.z) : pc;
      const Mat3<S> dRcov = e.J.transpose() * dM;  // dL/dR_cw through the covariance
      Vec3<S> rho = gPp + gJ + gZ;
      Vec3<S> theta = pc.cross(gPp) + pJ.cross(gJ) + pc.cross(gZ);
      for (int k = 0; k < 3; ++k) theta += Vec3<S>(Rcw.col(k)).cross(Vec3<S>(dRcov.col(k)));
      // SH view direction: the camera centre moves by -R^T rho, so rho += R dL/d(mu - c).
      if (s.parity_wp_pose) rho -= gSH;
      else rho += Rcw * gSH;
      Vec6<S>& tau = pose_i[i];
      for (int k = 0; k < 3; ++k) { tau[k] = rho[k]; tau[k + 3] = theta[k]; }
    }

    if (want_per_gaussian) {
      for (int k = 0; k < 3; ++k) out.dL_dmean3d[3 * i + k] = dmu[k];
      const S cv[6] = {dSigma(0, 0), dSigma(0, 1), dSigma(0, 2), dSigma(1, 1), dSigma(1, 2), dSigma(2, 2)};
      std::copy(cv, cv + 6, out.dL_dcov3d.begin() + long(6 * i));
      out.mean3d_grad_norm[i] = dmu.norm();
      out.cov3d_grad_norm[i] = dSigma.norm();  // Frobenius
    }
  };
  parallel_for(s.threads, (n + kChunk - 1) / kChunk, [&](size_t task, int) {
    const size_t e = std::min(n, (task + 1) * kChunk);
    for (size_t i = task * kChunk; i < e; ++i) one(i);
  });

  if (want_pose) {
    Vec6<S> sum = Vec6<S>::Zero();
    for (size_t i = 0; i < n; ++i) sum += pose_i[i];
    out.pose = sum;
    if (want_per_gaussian) out.pose_per_gaussian = std::move(pose_i);
  }
  return out;
}
}  // namespace

template <class S>
PreprocessGrads<S> preprocess_backward(const GaussianMap<S>& map, const Camera<S>& cam, const Projected<S>& P,
                                       const Grad2D<S>& g2, const RasterSettings& s, bool want_param_grads,
                                       bool want_pose, bool want_per_gaussian) {
  check_inputs(map, cam, s);
  if (P.size() != map.size() || g2.size() != map.size())
    throw std::invalid_argument("preprocess_backward: map / projected / grad2d sizes differ");
  return preprocess_backward_impl(map, cam, &P, P.radius, P.sh_degree, g2, s, want_param_grads, want_pose,
                                  want_per_gaussian);
}

template <class S>
PreprocessGrads<S> preprocess_backward_recompute(const GaussianMap<S>& map, const Camera<S>& cam,
                                                 const std::vector<int32_t>& radius, const Grad2D<S>& g2,
                                                 const RasterSettings& s, bool want_param_grads, bool want_pose,
                                                 bool want_per_gaussian) {
  check_inputs(map, cam, s);
  if (radius.size() != map.size() || g2.size() != map.size())
    throw std::invalid_argument("preprocess_backward_recompute: map / radii / grad2d sizes differ");
  return preprocess_backward_impl<S>(map, cam, nullptr, radius, active_degree(map, s), g2, s, want_param_grads,
                                     want_pose, want_per_gaussian);
}

#define RTGS_PRE_INSTANTIATE(S)                                                                               \
  template struct Projected<S>;                                                                               \
  template Mat3<S> quat_to_rotmat<S>(const Vec4<S>&);                                                         \
  template Projected<S> preprocess<S>(const GaussianMap<S>&, const Camera<S>&, const RasterSettings&,         \
                                      const uint8_t*);                                                        \
  template Projected<S> preprocess_intermediates<S>(const GaussianMap<S>&, const Camera<S>&,                  \
                                                    const RasterSettings&, const std::vector<int32_t>&);      \
  template PreprocessGrads<S> preprocess_backward<S>(const GaussianMap<S>&, const Camera<S>&, const Projected<S>&, \
                                                     const Grad2D<S>&, const RasterSettings&, bool, bool, bool); \
  template PreprocessGrads<S> preprocess_backward_recompute<S>(const GaussianMap<S>&, const Camera<S>&,           \
                                                               const std::vector<int32_t>&, const Grad2D<S>&,      \
                                                               const RasterSettings&, bool, bool, bool);
RTGS_PRE_INSTANTIATE(float)
RTGS_PRE_INSTANTIATE(double)
#undef RTGS_PRE_INSTANTIATE

}  // namespace rtgs::golden
