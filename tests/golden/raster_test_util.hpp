// Shared helpers for the golden rasterizer tests (Steps 1-5): random scenes, a naive direct
// transcription of the GD/WP per-pixel loops (math doc §5-§6), scalar test losses and
// finite-difference utilities with discontinuity detection.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/se3.hpp"
#include "rtgs/golden/types.hpp"

namespace rtgs::golden::test {

// ------------------------------------------------------------------------------------ scenes

struct SceneOptions {
  int width = 64, height = 48;
  int n = 12;
  int sh_degree = 0;
  bool isotropic = false;
  double fx = 70, fy = 66;
  double cx_off = 1.7, cy_off = -1.3;  // principal point offset from the centre (WP P02 != 0)
  double o_min = 0.3, o_max = 0.9;
  double sigma_px_min = 1.5, sigma_px_max = 6.0;  // projected size range
  double z_min = 1.5, z_max = 4.0;
  double fov_fill = 0.9;   // fraction of the half-FoV used for centres
  int n_clamped_fov = 0;   // extra big Gaussians just outside the 1.3 tan(fov) clamp
  int n_clamped_rgb = 0;   // Gaussians whose red channel clamps at 0
};

template <class S> struct Scene {
  GaussianMap<S> map;
  Camera<S> cam;
};

inline Scene<double> make_scene(uint64_t seed, const SceneOptions& o) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };
  Scene<double> sc;
  Camera<double>& cam = sc.cam;
  cam.width = o.width;
  cam.height = o.height;
  cam.fx = o.fx;
  cam.fy = o.fy;
  cam.cx = 0.5 * o.width + o.cx_off;
  cam.cy = 0.5 * o.height + o.cy_off;
  const Vec3<double> th(uni(-0.3, 0.3), uni(-0.3, 0.3), uni(-0.3, 0.3));
  cam.R = so3_exp<double>(th);
  cam.t = Vec3<double>(uni(-0.5, 0.5), uni(-0.5, 0.5), uni(-0.5, 0.5));

  GaussianMap<double>& m = sc.map;
  m.sh_degree = o.sh_degree;
  m.isotropic = o.isotropic;
  const int total = o.n + o.n_clamped_fov;
  m.resize(size_t(total));
  const int K = sh_rest_count(o.sh_degree);
  const double tfx = o.width / (2 * o.fx), tfy = o.height / (2 * o.fy);
  for (int i = 0; i < total; ++i) {
    const bool fov = i >= o.n;
    const double z = uni(o.z_min, o.z_max);
    double xz, yz, sig_px;
    if (fov) {  // centre beyond the 1.3 tan clamp (x or y), large enough to reach the image
      const double side = U(rng) < 0.5 ? -1.0 : 1.0, beyond = 1.3 * uni(1.04, 1.12);
      if (i % 2) {  // beyond the clamp in y
        xz = uni(-0.5, 0.5) * tfx;
        yz = side * beyond * tfy;
      } else {      // beyond the clamp in x
        xz = side * beyond * tfx;
        yz = uni(-0.5, 0.5) * tfy;
      }
      sig_px = uni(7.0, 9.0);
    } else {
      xz = uni(-o.fov_fill, o.fov_fill) * tfx;
      yz = uni(-o.fov_fill, o.fov_fill) * tfy;
      sig_px = uni(o.sigma_px_min, o.sigma_px_max);
    }
    const Vec3<double> pc(xz * z, yz * z, z);
    const Vec3<double> pw = cam.R.transpose() * (pc - cam.t);
    for (int k = 0; k < 3; ++k) m.xyz[3 * size_t(i) + k] = pw[k];
    const double s_world = sig_px * z / o.fx;
    if (o.isotropic) {
      m.scaling[size_t(i)] = std::log(s_world);
    } else {
      for (int k = 0; k < 3; ++k) m.scaling[3 * size_t(i) + k] = std::log(s_world * uni(0.5, 1.5));
    }
    Vec4<double> q(uni(-1, 1), uni(-1, 1), uni(-1, 1), uni(-1, 1));
    q = q / q.norm() * uni(0.6, 1.8);  // raw, not normalised
    for (int k = 0; k < 4; ++k) m.rotation[4 * size_t(i) + k] = q[k];
    m.opacity[size_t(i)] = inverse_sigmoid(uni(o.o_min, o.o_max));
    for (int ch = 0; ch < 3; ++ch) m.f_dc[3 * size_t(i) + ch] = uni(-1.2, 1.2);
    for (int k = 0; k < 3 * K; ++k) m.f_rest[size_t(3 * K) * size_t(i) + size_t(k)] = uni(-0.35, 0.35);
    if (i < o.n_clamped_rgb) m.f_dc[3 * size_t(i)] = -3.0;  // red < 0 -> clamped
  }
  return sc;
}

inline RasterSettings exact_settings() {
  RasterSettings s;
  s.bg[0] = 0.2; s.bg[1] = 0.5; s.bg[2] = 0.7;
  return s;
}

// ------------------------------------------------------------------------ naive reference

/// Direct transcription of math doc §5 over the full tile list (no culling). Same arithmetic
/// expressions as the optimized kernels, so results must be bit-identical.
template <class S> struct NaiveForward {
  std::vector<S> color, depth, T;
  std::vector<uint32_t> n_contrib, visited, blended, capped, n_touched;
};

template <class S>
NaiveForward<S> naive_forward(const Projected<S>& p, const TileBins& b, const RasterSettings& s) {
  const int W = p.width, H = p.height;
  const size_t np = size_t(W) * size_t(H);
  NaiveForward<S> o;
  o.color.assign(3 * np, S(0));
  o.depth.assign(np, S(0));
  o.T.assign(np, S(1));
  o.n_contrib.assign(np, 0);
  o.visited.assign(np, 0);
  o.blended.assign(np, 0);
  o.capped.assign(np, 0);
  o.n_touched.assign(p.size(), 0);
  const S cap = S(s.alpha_cap), amin = S(s.alpha_min), Tmin = S(s.T_min);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t pix = size_t(y) * size_t(W) + size_t(x);
      const int t = (y / b.tile) * b.grid_x + x / b.tile;
      S T = S(1), C[3] = {S(0), S(0), S(0)}, D = S(0);
      uint32_t counter = 0, last = 0, nb = 0, ncap = 0;
      for (uint32_t j = b.begin(t); j < b.end(t); ++j) {
        ++counter;
        const uint32_t g = b.gaussian[j];
        const S dx = p.mean2d[2 * g] - S(x), dy = p.mean2d[2 * g + 1] - S(y);
        const S A = p.conic[3 * g], B = p.conic[3 * g + 1], Cc = p.conic[3 * g + 2];
        const S power = S(-0.5) * (A * dx * dx + Cc * dy * dy) - B * dx * dy;
        if (power > S(0)) continue;
        const S raw = p.opacity[g] * splat_exp(power);
        const S alpha = std::min(cap, raw);
        if (alpha < amin) continue;
        const S Tn = T * (S(1) - alpha);
        if (Tn < Tmin) break;
        if (raw > cap) ++ncap;
        for (int ch = 0; ch < 3; ++ch) C[ch] += p.rgb[3 * g + ch] * alpha * T;
        D += p.depth[g] * alpha * T;
        if (Tn > S(s.touched_T)) ++o.n_touched[g];
        T = Tn;
        last = counter;
        ++nb;
      }
      for (int ch = 0; ch < 3; ++ch) o.color[size_t(ch) * np + pix] = C[ch] + T * S(s.bg[ch]);
      o.depth[pix] = D;
      o.T[pix] = T;
      o.n_contrib[pix] = last;
      o.visited[pix] = counter;
      o.blended[pix] = nb;
      o.capped[pix] = ncap;
    }
  return o;
}

/// The documented 16-lane summation tree of the backward (rasterizer.hpp).
template <class S> S group_tree_sum(const S* x) {
  S s8[8], s4[4];
  for (int i = 0; i < 8; ++i) s8[i] = x[i] + x[i + 8];
  for (int i = 0; i < 4; ++i) s4[i] = s8[i] + s8[i + 4];
  return (s4[0] + s4[2]) + (s4[1] + s4[3]);
}

/// Direct transcription of math doc §6 in the documented accumulation order: per tile, subtiles
/// row-major; inside a subtile the pixels (row-major) form groups of 16; per tile-list entry a
/// group's contributions (-0.0 for pixels that do not contribute) are summed with
/// group_tree_sum and added to the entry's running sum, groups in order; then the entry sums
/// are added to the Gaussian sums in ascending tile order.
template <class S>
Grad2D<S> naive_backward(const Projected<S>& p, const TileBins& b, const ForwardResult<S>& f, const Image<S>& gcol,
                         const Image<S>* gdep, const Image<S>* gopa, const RasterSettings& s) {
  Grad2D<S> out;
  out.resize(p.size());
  const int W = p.width, H = p.height;
  const S cap = S(s.alpha_cap), amin = S(s.alpha_min);
  const int per = s.tile / s.subtile;
  std::vector<EntryGrad<S>> acc;
  constexpr int kComp = 10;  // u v A B C o r g b depth
  std::vector<S> lanes;      // [entry][component][lane] of the current group
  const auto flush = [&](uint32_t cnt) {
    for (uint32_t j = 0; j < cnt; ++j) {
      EntryGrad<S>& a = acc[j];
      S* dst[kComp] = {&a.u, &a.v, &a.A, &a.B, &a.C, &a.o, &a.rgb[0], &a.rgb[1], &a.rgb[2], &a.depth};
      for (int c = 0; c < kComp; ++c) *dst[c] += group_tree_sum(&lanes[(size_t(j) * kComp + size_t(c)) * 16]);
    }
    std::fill(lanes.begin(), lanes.end(), -S(0));
  };
  for (int t = 0; t < b.num_tiles(); ++t) {
    const uint32_t beg = b.begin(t), cnt = b.count(t);
    acc.assign(cnt, EntryGrad<S>{});
    lanes.assign(size_t(cnt) * kComp * 16, -S(0));
    const int tx0 = (t % b.grid_x) * b.tile, ty0 = (t / b.grid_x) * b.tile;
    for (int st = 0; st < per * per; ++st) {
      int ord = 0;  // pixel ordinal inside the subtile
      for (int ly = 0; ly < s.subtile; ++ly)
        for (int lx = 0; lx < s.subtile; ++lx) {
          const int x = tx0 + (st % per) * s.subtile + lx, y = ty0 + (st / per) * s.subtile + ly;
          if (x >= W || y >= H) continue;
          const int lane = ord % 16;
          if (lane == 0 && ord > 0) flush(cnt);
          ++ord;
          const size_t pix = size_t(y) * size_t(W) + size_t(x);
          const uint32_t nc = f.n_contrib[pix];
          const S gC[3] = {gcol.at(0, y, x), gcol.at(1, y, x), gcol.at(2, y, x)};
          const S gD = gdep ? gdep->at(0, y, x) : S(0);
          const S gO = gopa ? gopa->at(0, y, x) : S(0);
          const S Tf = f.final_T[pix];
          S bg_dot = S(0);
          for (int ch = 0; ch < 3; ++ch) bg_dot += S(s.bg[ch]) * gC[ch];
          S T = Tf, acc_c[3] = {S(0), S(0), S(0)}, last_c[3] = {S(0), S(0), S(0)}, acc_d = S(0), last_d = S(0),
            last_a = S(0);
          for (uint32_t j = cnt; j-- > 0;) {
            if (j >= nc) continue;
            const uint32_t g = b.gaussian[beg + j];
            const S dx = p.mean2d[2 * g] - S(x), dy = p.mean2d[2 * g + 1] - S(y);
            const S A = p.conic[3 * g], B = p.conic[3 * g + 1], Cc = p.conic[3 * g + 2];
            const S power = S(-0.5) * (A * dx * dx + Cc * dy * dy) - B * dx * dy;
            if (power > S(0)) continue;
            const S G = splat_exp(power);
            const S o = p.opacity[g];
            const S alpha = std::min(cap, o * G);
            if (alpha < amin) continue;
            T = T / (S(1) - alpha);
            const S dch = alpha * T;
            S* L = &lanes[size_t(j) * kComp * 16 + size_t(lane)];  // component c at L[16 * c]
            S dal = S(0);
            for (int ch = 0; ch < 3; ++ch) {
              acc_c[ch] = last_a * last_c[ch] + (S(1) - last_a) * acc_c[ch];
              last_c[ch] = p.rgb[3 * g + ch];
              dal += (p.rgb[3 * g + ch] - acc_c[ch]) * gC[ch];
              L[16 * (6 + ch)] = dch * gC[ch];
            }
            acc_d = last_a * last_d + (S(1) - last_a) * acc_d;
            last_d = p.depth[g];
            dal += (p.depth[g] - acc_d) * gD;
            L[16 * 9] = dch * gD;
            dal *= T;
            last_a = alpha;
            dal += (-Tf / (S(1) - alpha)) * bg_dot;
            if (gopa) dal += (Tf / (S(1) - alpha)) * gO;
            if (!s.parity_alpha_cap_grad && o * G > cap) continue;
            const S dG = o * dal, gdx = G * dx, gdy = G * dy;
            L[0] = dG * (-gdx * A - gdy * B);
            L[16 * 1] = dG * (-gdy * Cc - gdx * B);
            L[16 * 2] = S(-0.5) * gdx * dx * dG;
            L[16 * 3] = S(-0.5) * gdx * dy * dG;
            L[16 * 4] = S(-0.5) * gdy * dy * dG;
            L[16 * 5] = G * dal;
          }
        }
      flush(cnt);
    }
    for (uint32_t j = 0; j < cnt; ++j) {
      const size_t g = b.gaussian[beg + j];
      const EntryGrad<S>& a = acc[j];
      out.mean2d[2 * g] += a.u; out.mean2d[2 * g + 1] += a.v;
      out.conic[3 * g] += a.A; out.conic[3 * g + 1] += a.B; out.conic[3 * g + 2] += a.C;
      out.opacity[g] += a.o;
      for (int ch = 0; ch < 3; ++ch) out.rgb[3 * g + ch] += a.rgb[ch];
      out.depth[g] += a.depth;
    }
  }
  return out;
}

// ------------------------------------------------------------------------------ test losses

/// L = sum w_c * color + sum w_d * depth (+ sum w_o * opacity when use_opacity).
struct LossWeights {
  Image<double> wc, wd, wo;
  bool use_opacity = false;
};

inline LossWeights make_weights(uint64_t seed, int W, int H, bool use_opacity = false) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  LossWeights w;
  w.wc = Image<double>(W, H, 3);
  w.wd = Image<double>(W, H, 1);
  w.wo = Image<double>(W, H, 1);
  for (auto& v : w.wc.data) v = U(rng);
  for (auto& v : w.wd.data) v = 0.5 * U(rng);
  for (auto& v : w.wo.data) v = U(rng);
  w.use_opacity = use_opacity;
  return w;
}

inline double loss_of(const ForwardResult<double>& f, const LossWeights& w) {
  long double L = 0;
  for (size_t i = 0; i < f.color.data.size(); ++i) L += (long double)(w.wc.data[i]) * f.color.data[i];
  for (size_t i = 0; i < f.depth.data.size(); ++i) L += (long double)(w.wd.data[i]) * f.depth.data[i];
  if (w.use_opacity)
    for (size_t i = 0; i < f.opacity.data.size(); ++i) L += (long double)(w.wo.data[i]) * f.opacity.data[i];
  return double(L);
}

/// Everything that must stay constant for the loss to be smooth around a sample point.
struct Signature {
  std::vector<int32_t> radius, rect;
  std::vector<uint32_t> list, n_contrib, visited, blended, capped;
  bool operator==(const Signature& o) const {
    return radius == o.radius && rect == o.rect && list == o.list && n_contrib == o.n_contrib &&
           visited == o.visited && blended == o.blended && capped == o.capped;
  }
};

inline Signature signature_of(const Projected<double>& p, const TileBins& b, const RasterSettings& s) {
  const NaiveForward<double> nf = naive_forward(p, b, s);
  Signature g;
  g.radius = p.radius;
  g.rect = p.rect;
  g.list = b.gaussian;
  g.n_contrib = nf.n_contrib;
  g.visited = nf.visited;
  g.blended = nf.blended;
  g.capped = nf.capped;
  return g;
}

/// Loss and signature of rendering map with cam.
inline double eval_loss(const GaussianMap<double>& map, const Camera<double>& cam, const RasterSettings& s,
                        const LossWeights& w, Signature* sig) {
  const RenderResult<double> r = render(map, cam, s);
  if (sig) *sig = signature_of(r.proj, r.bins, s);
  return loss_of(r.fwd, w);
}

struct FullGrads {
  RenderResult<double> r;
  Grad2D<double> g2;
  PreprocessGrads<double> g3;
};

inline FullGrads analytic(const GaussianMap<double>& map, const Camera<double>& cam, const RasterSettings& s,
                          const LossWeights& w, bool per_gaussian = false) {
  FullGrads f;
  f.r = render(map, cam, s);
  f.g2 = backward(f.r.proj, f.r.bins, f.r.fwd, cam, w.wc, w.wd, s, w.use_opacity ? &w.wo : nullptr);
  f.g3 = preprocess_backward(map, cam, f.r.proj, f.g2, s, true, true, per_gaussian);
  return f;
}

// -------------------------------------------------------------------------- finite differences

/// Fourth-order central difference of eval at x0 with step h; false if the signature at any
/// stencil point differs from `base` (the sample straddles a discontinuity).
inline bool central_diff(const std::function<double(double, Signature*)>& eval, double x0, double h,
                         const Signature& base, double& out) {
  const double off[4] = {-2 * h, -h, h, 2 * h};
  double f[4];
  for (int k = 0; k < 4; ++k) {
    Signature sg;
    f[k] = eval(x0 + off[k], &sg);
    if (!(sg == base)) return false;
  }
  out = (8.0 * (f[2] - f[1]) - (f[3] - f[0])) / (12.0 * h);
  return true;
}

struct FdReport {
  int checked = 0, skipped = 0, failed = 0;
  double worst_rel = 0;
  std::string worst;
  std::vector<std::string> failures;
};

/// Relative error with an absolute floor: |fd - an| / max(|an|, |fd|, floor).
inline double rel_err(double fd, double an, double floor = 1e-4) {
  return std::abs(fd - an) / std::max({std::abs(an), std::abs(fd), floor});
}

inline std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9e", v);
  return buf;
}

inline void fd_record(FdReport& rep, const std::string& what, double fd, double an, double tol = 1e-5) {
  ++rep.checked;
  const double e = rel_err(fd, an);
  if (e > rep.worst_rel) {
    rep.worst_rel = e;
    rep.worst = what + " fd=" + sci(fd) + " an=" + sci(an);
  }
  if (!(e <= tol)) {
    ++rep.failed;
    if (rep.failures.size() < 20)
      rep.failures.push_back(what + ": fd=" + sci(fd) + " analytic=" + sci(an) + " rel=" + sci(e));
  }
}

inline double fd_step(double x) { return 1e-5 * std::max(1.0, std::abs(x)); }

}  // namespace rtgs::golden::test
