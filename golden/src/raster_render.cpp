// Per-pixel alpha blending (Step 3 rendering, math doc §5) and its backward producing the
// per-Gaussian 2D gradients (Step 4 rendering BP, math doc §6), per tile / per 4x4 subtile.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rtgs/golden/parallel.hpp"
#include "rtgs/golden/rasterizer.hpp"

namespace rtgs::golden {

// ------------------------------------------------------------------------------ containers

template <class S> void ForwardResult<S>::allocate(int w, int h, size_t n_gaussians) {
  width = w;
  height = h;
  color = Image<S>(w, h, 3);
  depth = Image<S>(w, h, 1);
  opacity = Image<S>(w, h, 1);
  const size_t np = size_t(w) * size_t(h);
  final_T.assign(np, S(1));
  n_contrib.assign(np, 0);
  visited.assign(np, 0);
  blended.assign(np, 0);
  n_touched.assign(n_gaussians, 0);
}
template <class S> uint64_t ForwardResult<S>::total_visited() const {
  uint64_t n = 0;
  for (uint32_t v : visited) n += v;
  return n;
}
template <class S> uint64_t ForwardResult<S>::total_blended() const {
  uint64_t n = 0;
  for (uint32_t v : blended) n += v;
  return n;
}

template <class S> void Grad2D<S>::resize(size_t n) {
  mean2d.assign(2 * n, S(0));
  conic.assign(3 * n, S(0));
  opacity.assign(n, S(0));
  rgb.assign(3 * n, S(0));
  depth.assign(n, S(0));
}

template <class S> WorkloadStats workload_stats(const ForwardResult<S>& f, const RasterSettings& s) {
  s.validate();
  WorkloadStats st;
  const int W = f.width, H = f.height;
  st.subtile = s.subtile;
  st.sub_x = (W + s.subtile - 1) / s.subtile;
  st.sub_y = (H + s.subtile - 1) / s.subtile;
  const size_t ns = size_t(st.sub_x) * size_t(st.sub_y);
  st.visited_sum.assign(ns, 0);
  st.visited_max.assign(ns, 0);
  st.blended_sum.assign(ns, 0);
  st.blended_max.assign(ns, 0);
  st.tile = s.tile;
  st.grid_x = (W + s.tile - 1) / s.tile;
  st.grid_y = (H + s.tile - 1) / s.tile;
  st.tile_visited_sum.assign(size_t(st.grid_x) * size_t(st.grid_y), 0);
  st.tile_blended_sum.assign(size_t(st.grid_x) * size_t(st.grid_y), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t pix = size_t(y) * size_t(W) + size_t(x);
      const size_t si = size_t(y / s.subtile) * size_t(st.sub_x) + size_t(x / s.subtile);
      const size_t ti = size_t(y / s.tile) * size_t(st.grid_x) + size_t(x / s.tile);
      const uint32_t v = f.visited[pix], b = f.blended[pix];
      st.visited_sum[si] += v;
      st.blended_sum[si] += b;
      st.visited_max[si] = std::max(st.visited_max[si], v);
      st.blended_max[si] = std::max(st.blended_max[si], b);
      st.tile_visited_sum[ti] += v;
      st.tile_blended_sum[ti] += b;
      st.total_visited += v;
      st.total_blended += b;
    }
  return st;
}

// ------------------------------------------------------------------------------ tile loading

template <class S>
void load_tile(const Projected<S>& p, const TileBins& bins, int tile_id, const RasterSettings& s, TileWork<S>& w) {
  if (tile_id < 0 || tile_id >= bins.num_tiles()) throw std::out_of_range("load_tile: tile id");
  const int tx = tile_id % bins.grid_x, ty = tile_id / bins.grid_x;
  w.tile_id = tile_id;
  w.x0 = tx * bins.tile;
  w.y0 = ty * bins.tile;
  w.x1 = std::min(w.x0 + bins.tile, p.width);
  w.y1 = std::min(w.y0 + bins.tile, p.height);
  w.begin = bins.begin(tile_id);
  w.count = bins.count(tile_id);
  if (w.splats.size() < w.count) {
    w.splats.resize(w.count);
    w.sel.resize(w.count);
  }
  const S amin = S(s.alpha_min);
  const S inf = std::numeric_limits<S>::infinity();
  const S eps = std::numeric_limits<S>::epsilon();
  for (uint32_t k = 0; k < w.count; ++k) {
    const uint32_t g = bins.gaussian[w.begin + k];
    PackedSplat<S>& e = w.splats[k];
    e.gid = g;
    e.u = p.mean2d[2 * size_t(g)];
    e.v = p.mean2d[2 * size_t(g) + 1];
    e.A = p.conic[3 * size_t(g)];
    e.B = p.conic[3 * size_t(g) + 1];
    e.C = p.conic[3 * size_t(g) + 2];
    e.o = p.opacity[g];
    for (int ch = 0; ch < 3; ++ch) e.rgb[ch] = p.rgb[3 * size_t(g) + ch];
    e.depth = p.depth[g];
    // alpha >= alpha_min needs o*exp(power) >= alpha_min, i.e. power >= ln(alpha_min/o); the
    // 1e-3 margin dwarfs the rounding of exp and the product, so the pre-test never changes a
    // decision of the exact test.
    e.lnthr = e.o > S(0) ? std::log(amin / e.o) - S(1e-3) : inf;
    const S qmax = -S(2) * e.lnthr;  // power >= lnthr  <=>  q = A dx^2 + 2B dx dy + C dy^2 <= qmax
    if (!(qmax > S(0))) {
      e.ex = e.ey = -inf;  // can never reach alpha_min
    } else {
      const S det = e.A * e.C - e.B * e.B;
      const S mid = S(0.5) * (e.A + e.C);
      const S rad = std::sqrt(S(0.25) * (e.A - e.C) * (e.A - e.C) + e.B * e.B);
      const S mu_min = mid - rad, mu_max = mid + rad;
      if (det > S(0) && mu_min > S(0) && std::isfinite(det) && std::isfinite(qmax)) {
        // |dx| > sqrt(qmax * C/det) implies q > qmax; inflate for the rounding of power, which
        // grows with the conic's condition number.
        const S grow = S(1) + S(1e-3) + S(64) * eps * (mu_max / mu_min);
        e.ex = std::sqrt(qmax * e.C / det) * grow + S(1e-3);
        e.ey = std::sqrt(qmax * e.A / det) * grow + S(1e-3);
      } else {
        e.ex = e.ey = inf;  // no culling
      }
    }
  }
}

// ------------------------------------------------------------------------------ kernels

namespace {

template <class S> struct Thresholds {
  S cap, amin, Tmin, Ttouch;
  explicit Thresholds(const RasterSettings& s)
      : cap(S(s.alpha_cap)), amin(S(s.alpha_min)), Tmin(S(s.T_min)), Ttouch(S(s.touched_T)) {}
};

struct Rect {
  int x0, y0, x1, y1;
};

template <class S> Rect subtile_rect(const TileWork<S>& w, int subtile, const RasterSettings& s) {
  const int per = s.subtiles_per_row();
  if (subtile < 0 || subtile >= per * per) throw std::out_of_range("subtile index");
  Rect r;
  r.x0 = w.x0 + (subtile % per) * s.subtile;
  r.y0 = w.y0 + (subtile / per) * s.subtile;
  r.x1 = std::min(r.x0 + s.subtile, w.x1);
  r.y1 = std::min(r.y0 + s.subtile, w.y1);
  return r;
}

/// Entries in [lo, hi) whose conservative box overlaps the pixel box [x0, x1-1] x [y0, y1-1];
/// writes their indices (ascending) to sel, returns how many.
template <class S> uint32_t select_entries(const TileWork<S>& w, uint32_t lo, uint32_t hi, const Rect& r, uint32_t* sel) {
  const S bx0 = S(r.x0), bx1 = S(r.x1 - 1), by0 = S(r.y0), by1 = S(r.y1 - 1);
  const PackedSplat<S>* sp = w.splats.data();
  uint32_t m = 0;
  for (uint32_t k = lo; k < hi; ++k) {
    const PackedSplat<S>& e = sp[k];
    const bool keep = (e.u + e.ex >= bx0) & (e.u - e.ex <= bx1) & (e.v + e.ey >= by0) & (e.v - e.ey <= by1);
    sel[m] = k;
    m += keep ? 1u : 0u;
  }
  return m;
}

/// Lanes processed in lockstep: the pixels of one 4x4 subtile (larger subtiles run as several
/// groups of 16 consecutive row-major pixels). Per entry, the Gaussian is evaluated on all
/// lanes (vectorisable), state updates are lane-masked selects — each lane performs exactly
/// the scalar arithmetic of math doc §5/§6, so results equal the per-pixel formulation.
constexpr int kLanes = 16;
constexpr uint32_t kChunk = 128;  // forward: entries culled per step (pixels stop early)

/// power = -0.5 (A dx^2 + C dy^2) - B dx dy on all lanes; ok = live && power in [lnthr, 0].
/// Returns whether any lane is ok.
template <class S>
inline bool lane_power(const PackedSplat<S>& e, const S* px, const S* py, const int32_t* live, S* dx, S* dy,
                       S* pw, int32_t* ok) {
  int32_t any = 0;
  for (int l = 0; l < kLanes; ++l) {
    const S ddx = e.u - px[l], ddy = e.v - py[l];
    const S p = S(-0.5) * (e.A * ddx * ddx + e.C * ddy * ddy) - e.B * ddx * ddy;
    dx[l] = ddx;
    dy[l] = ddy;
    pw[l] = p;
    // !(p > 0): GD's guard; !(p < lnthr): o*exp(p) < alpha_min anyway (see load_tile).
    const int32_t o = (live[l] != 0) & !(p > S(0)) & !(p < e.lnthr);
    ok[l] = -o;
    any |= o;
  }
  return any != 0;
}

}  // namespace

template <class S>
void forward_subtile(TileWork<S>& w, int subtile, const RasterSettings& s, ForwardResult<S>& out,
                     uint32_t* entry_touched) {
  const Rect r = subtile_rect(w, subtile, s);
  if (r.x0 >= r.x1 || r.y0 >= r.y1) return;
  const Thresholds<S> th(s);
  const int W = out.width;
  const int sw = r.x1 - r.x0;
  const int npx = sw * (r.y1 - r.y0);
  const PackedSplat<S>* sp = w.splats.data();
  uint32_t* sel = w.sel.data();
  const S bg0 = S(s.bg[0]), bg1 = S(s.bg[1]), bg2 = S(s.bg[2]);

  for (int g0 = 0; g0 < npx; g0 += kLanes) {
    alignas(64) S px[kLanes], py[kLanes], T[kLanes], C0[kLanes], C1[kLanes], C2[kLanes], D[kLanes];
    alignas(64) S dx[kLanes], dy[kLanes], pw[kLanes];
    alignas(64) int32_t live[kLanes], ok[kLanes];
    alignas(64) uint32_t last[kLanes], nbl[kLanes], vis[kLanes];
    int nlive = 0;
    for (int l = 0; l < kLanes; ++l) {
      const int i = g0 + l;
      const bool valid = i < npx;
      px[l] = S(r.x0 + (valid ? i % sw : 0));
      py[l] = S(r.y0 + (valid ? i / sw : 0));
      T[l] = S(1);
      C0[l] = C1[l] = C2[l] = D[l] = S(0);
      live[l] = valid ? 1 : 0;
      last[l] = nbl[l] = 0;
      vis[l] = w.count;
      nlive += valid ? 1 : 0;
    }
    for (uint32_t c0 = 0; c0 < w.count && nlive > 0; c0 += kChunk) {
      const uint32_t m = select_entries(w, c0, std::min(w.count, c0 + kChunk), r, sel);
      for (uint32_t j = 0; j < m && nlive > 0; ++j) {
        const uint32_t k = sel[j];
        const PackedSplat<S>& e = sp[k];
        if (!lane_power(e, px, py, live, dx, dy, pw, ok)) continue;
        int32_t nterm = 0;
        uint32_t touched = 0;
        for (int l = 0; l < kLanes; ++l) {
          const S G = splat_exp(pw[l]);
          const S og = e.o * G;
          const S alpha = og < th.cap ? og : th.cap;  // min(cap, o*G)
          const S t = T[l];
          const S tn = t * (S(1) - alpha);
          const bool pass = (ok[l] != 0) & !(alpha < th.amin);
          const bool term = pass & (tn < th.Tmin);  // stop; this Gaussian is not blended
          const bool bl = pass & !term;
          C0[l] = bl ? C0[l] + e.rgb[0] * alpha * t : C0[l];
          C1[l] = bl ? C1[l] + e.rgb[1] * alpha * t : C1[l];
          C2[l] = bl ? C2[l] + e.rgb[2] * alpha * t : C2[l];
          D[l] = bl ? D[l] + e.depth * alpha * t : D[l];
          T[l] = bl ? tn : t;
          last[l] = bl ? k + 1 : last[l];
          nbl[l] += bl ? 1u : 0u;
          touched += (bl & (tn > th.Ttouch)) ? 1u : 0u;
          vis[l] = term ? k + 1 : vis[l];
          live[l] = term ? 0 : live[l];
          nterm += term ? 1 : 0;
        }
        if (entry_touched) entry_touched[k] += touched;
        nlive -= nterm;
      }
    }
    for (int l = 0; l < kLanes && g0 + l < npx; ++l) {
      const int i = g0 + l;
      const size_t pix = size_t(r.y0 + i / sw) * size_t(W) + size_t(r.x0 + i % sw);
      out.color.plane(0)[pix] = C0[l] + T[l] * bg0;
      out.color.plane(1)[pix] = C1[l] + T[l] * bg1;
      out.color.plane(2)[pix] = C2[l] + T[l] * bg2;
      out.depth.plane(0)[pix] = D[l];
      out.opacity.plane(0)[pix] = S(1) - T[l];
      out.final_T[pix] = T[l];
      out.n_contrib[pix] = last[l];
      out.visited[pix] = vis[l];
      out.blended[pix] = nbl[l];
    }
  }
}

template <class S>
void forward_tile(TileWork<S>& w, const RasterSettings& s, ForwardResult<S>& out, uint32_t* entry_touched) {
  const int ns = s.subtiles_per_tile();
  for (int st = 0; st < ns; ++st) forward_subtile(w, st, s, out, entry_touched);
}

template <class S>
void backward_subtile(TileWork<S>& w, int subtile, const ForwardResult<S>& fwd, const PixelGradView<S>& dL,
                      const RasterSettings& s, EntryGrad<S>* acc) {
  const Rect r = subtile_rect(w, subtile, s);
  if (r.x0 >= r.x1 || r.y0 >= r.y1) return;
  const Thresholds<S> th(s);
  const int W = fwd.width;
  const int sw = r.x1 - r.x0;
  const int npx = sw * (r.y1 - r.y0);
  const PackedSplat<S>* sp = w.splats.data();
  uint32_t* sel = w.sel.data();
  const S bg[3] = {S(s.bg[0]), S(s.bg[1]), S(s.bg[2])};
  const bool exact_cap = !s.parity_alpha_cap_grad;
  const bool has_opa = dL.opacity != nullptr;

  for (int g0 = 0; g0 < npx; g0 += kLanes) {
    alignas(64) S px[kLanes], py[kLanes], T[kLanes], Tf[kLanes], gC0[kLanes], gC1[kLanes], gC2[kLanes], gD[kLanes],
        gO[kLanes], bgdot[kLanes];
    alignas(64) S ac0[kLanes], ac1[kLanes], ac2[kLanes], lc0[kLanes], lc1[kLanes], lc2[kLanes], ad[kLanes],
        ld[kLanes], la[kLanes];
    alignas(64) S dx[kLanes], dy[kLanes], pw[kLanes];
    alignas(64) S cr[kLanes], cg[kLanes], cb[kLanes], cd[kLanes], cu[kLanes], cv[kLanes], cA[kLanes], cB[kLanes],
        cC[kLanes], co[kLanes];
    alignas(64) int32_t live[kLanes], act[kLanes], ok[kLanes], geo[kLanes];
    alignas(64) uint32_t nc[kLanes];
    uint32_t nc_max = 0;
    for (int l = 0; l < kLanes; ++l) {
      const int i = g0 + l;
      const bool valid = i < npx;
      const int x = r.x0 + (valid ? i % sw : 0), y = r.y0 + (valid ? i / sw : 0);
      const size_t pix = size_t(y) * size_t(W) + size_t(x);
      px[l] = S(x);
      py[l] = S(y);
      nc[l] = valid ? fwd.n_contrib[pix] : 0;
      nc_max = std::max(nc_max, nc[l]);
      live[l] = nc[l] > 0 ? 1 : 0;
      Tf[l] = T[l] = valid ? fwd.final_T[pix] : S(1);
      gC0[l] = (valid && dL.color[0]) ? dL.color[0][pix] : S(0);
      gC1[l] = (valid && dL.color[1]) ? dL.color[1][pix] : S(0);
      gC2[l] = (valid && dL.color[2]) ? dL.color[2][pix] : S(0);
      gD[l] = (valid && dL.depth) ? dL.depth[pix] : S(0);
      gO[l] = (valid && has_opa) ? dL.opacity[pix] : S(0);
      S bd = S(0);
      bd += bg[0] * gC0[l];
      bd += bg[1] * gC1[l];
      bd += bg[2] * gC2[l];
      bgdot[l] = bd;
      ac0[l] = ac1[l] = ac2[l] = lc0[l] = lc1[l] = lc2[l] = ad[l] = ld[l] = la[l] = S(0);
    }
    if (nc_max == 0) continue;
    if (nc_max > w.count) throw std::invalid_argument("backward_subtile: forward result does not match the tile list");
    const uint32_t m = select_entries(w, 0, nc_max, r, sel);
    for (uint32_t j = m; j-- > 0;) {
      const uint32_t k = sel[j];
      const PackedSplat<S>& e = sp[k];
      for (int l = 0; l < kLanes; ++l) act[l] = (live[l] != 0) & (k < nc[l]) ? 1 : 0;
      if (!lane_power(e, px, py, act, dx, dy, pw, ok)) continue;
      int32_t any = 0;
      for (int l = 0; l < kLanes; ++l) {
        const S G = splat_exp(pw[l]);
        const S og = e.o * G;
        const S alpha = og < th.cap ? og : th.cap;
        const bool pass = (ok[l] != 0) & !(alpha < th.amin);
        ok[l] = pass ? -1 : 0;
        any |= pass ? 1 : 0;
        geo[l] = (pass & !(exact_cap & (og > th.cap))) ? -1 : 0;  // d alpha/d(o, G) = 0 under the cap
        const S one_m = S(1) - alpha;
        const S t = pass ? T[l] / one_m : T[l];  // transmittance in front of this Gaussian
        T[l] = t;
        const S dch = alpha * t;
        const S la_ = la[l];
        const S a0 = la_ * lc0[l] + (S(1) - la_) * ac0[l];
        const S a1 = la_ * lc1[l] + (S(1) - la_) * ac1[l];
        const S a2 = la_ * lc2[l] + (S(1) - la_) * ac2[l];
        const S a3 = la_ * ld[l] + (S(1) - la_) * ad[l];
        S dal = S(0);
        dal += (e.rgb[0] - a0) * gC0[l];
        dal += (e.rgb[1] - a1) * gC1[l];
        dal += (e.rgb[2] - a2) * gC2[l];
        dal += (e.depth - a3) * gD[l];
        dal *= t;
        dal += (-Tf[l] / one_m) * bgdot[l];
        if (has_opa) dal += (Tf[l] / one_m) * gO[l];
        ac0[l] = pass ? a0 : ac0[l];
        ac1[l] = pass ? a1 : ac1[l];
        ac2[l] = pass ? a2 : ac2[l];
        ad[l] = pass ? a3 : ad[l];
        lc0[l] = pass ? e.rgb[0] : lc0[l];
        lc1[l] = pass ? e.rgb[1] : lc1[l];
        lc2[l] = pass ? e.rgb[2] : lc2[l];
        ld[l] = pass ? e.depth : ld[l];
        la[l] = pass ? alpha : la_;
        cr[l] = dch * gC0[l];
        cg[l] = dch * gC1[l];
        cb[l] = dch * gC2[l];
        cd[l] = dch * gD[l];
        const S dG = e.o * dal;
        const S gdx = G * dx[l], gdy = G * dy[l];
        cu[l] = dG * (-gdx * e.A - gdy * e.B);
        cv[l] = dG * (-gdy * e.C - gdx * e.B);
        cA[l] = S(-0.5) * gdx * dx[l] * dG;
        cB[l] = S(-0.5) * gdx * dy[l] * dG;
        cC[l] = S(-0.5) * gdy * dy[l] * dG;
        co[l] = G * dal;
      }
      if (!any) continue;
      // Add the blending pixels' contributions to this entry in pixel (lane) order.
      EntryGrad<S>& a = acc[k];
      for (int l = 0; l < kLanes; ++l) {
        if (!ok[l]) continue;
        a.rgb[0] += cr[l];
        a.rgb[1] += cg[l];
        a.rgb[2] += cb[l];
        a.depth += cd[l];
        if (!geo[l]) continue;
        a.u += cu[l];
        a.v += cv[l];
        a.A += cA[l];
        a.B += cB[l];
        a.C += cC[l];
        a.o += co[l];
      }
    }
  }
}

template <class S>
void backward_tile(TileWork<S>& w, const ForwardResult<S>& fwd, const PixelGradView<S>& dL, const RasterSettings& s,
                   EntryGrad<S>* acc) {
  const int ns = s.subtiles_per_tile();
  for (int st = 0; st < ns; ++st) backward_subtile(w, st, fwd, dL, s, acc);
}

namespace {
template <class S> inline void add_entry(const EntryGrad<S>& a, size_t g, Grad2D<S>& out) {
  out.mean2d[2 * g] += a.u;
  out.mean2d[2 * g + 1] += a.v;
  out.conic[3 * g] += a.A;
  out.conic[3 * g + 1] += a.B;
  out.conic[3 * g + 2] += a.C;
  out.opacity[g] += a.o;
  out.rgb[3 * g] += a.rgb[0];
  out.rgb[3 * g + 1] += a.rgb[1];
  out.rgb[3 * g + 2] += a.rgb[2];
  out.depth[g] += a.depth;
}
}  // namespace

template <class S> void commit_tile_grads(const TileWork<S>& w, const EntryGrad<S>* acc, Grad2D<S>& out) {
  for (uint32_t k = 0; k < w.count; ++k) add_entry(acc[k], w.splats[k].gid, out);
}

// ------------------------------------------------------------------------------ whole image

template <class S>
ForwardResult<S> forward(const Projected<S>& p, const TileBins& bins, const Camera<S>& cam, const RasterSettings& s) {
  s.validate();
  if (p.width != cam.width || p.height != cam.height || bins.tile != s.tile || bins.grid_x != p.grid_x ||
      bins.grid_y != p.grid_y)
    throw std::invalid_argument("forward: projected / bins / camera / settings do not match");
  ForwardResult<S> out;
  out.allocate(cam.width, cam.height, p.size());
  const int nt = bins.num_tiles();
  const int workers = std::max(1, std::min(s.threads, nt));
  std::vector<TileWork<S>> work(static_cast<size_t>(workers));
  std::vector<uint32_t> touched(bins.num_intersections(), 0);
  parallel_for(workers, size_t(nt), [&](size_t t, int wid) {
    TileWork<S>& w = work[size_t(wid)];
    load_tile(p, bins, int(t), s, w);
    forward_tile(w, s, out, touched.data() + w.begin);
  });
  for (size_t e = 0; e < touched.size(); ++e) out.n_touched[bins.gaussian[e]] += touched[e];
  return out;
}

template <class S>
Grad2D<S> backward(const Projected<S>& p, const TileBins& bins, const ForwardResult<S>& fwd, const Camera<S>& cam,
                   const Image<S>& dL_dcolor, const Image<S>& dL_ddepth, const RasterSettings& s,
                   const Image<S>* dL_dopacity) {
  s.validate();
  if (p.width != cam.width || p.height != cam.height || fwd.width != cam.width || fwd.height != cam.height ||
      bins.tile != s.tile || bins.grid_x != p.grid_x || bins.grid_y != p.grid_y)
    throw std::invalid_argument("backward: projected / bins / forward / camera / settings do not match");
  if (dL_dcolor.w != cam.width || dL_dcolor.h != cam.height || dL_dcolor.c != 3)
    throw std::invalid_argument("backward: dL_dcolor must be 3 x H x W");
  if (!dL_ddepth.empty() && (dL_ddepth.w != cam.width || dL_ddepth.h != cam.height || dL_ddepth.c != 1))
    throw std::invalid_argument("backward: dL_ddepth must be empty or 1 x H x W");
  if (dL_dopacity && (dL_dopacity->w != cam.width || dL_dopacity->h != cam.height || dL_dopacity->c != 1))
    throw std::invalid_argument("backward: dL_dopacity must be 1 x H x W");
  PixelGradView<S> view;
  for (int ch = 0; ch < 3; ++ch) view.color[ch] = dL_dcolor.plane(ch);
  view.depth = dL_ddepth.empty() ? nullptr : dL_ddepth.plane(0);
  view.opacity = dL_dopacity ? dL_dopacity->plane(0) : nullptr;

  const size_t n = p.size();
  Grad2D<S> g;
  g.resize(n);
  const int nt = bins.num_tiles();
  const int workers = std::max(1, std::min(s.threads, nt));
  std::vector<TileWork<S>> work(static_cast<size_t>(workers));
  std::vector<EntryGrad<S>> acc;
  // Tiles are processed in batches of contiguous tile ids so the per-entry buffer stays bounded.
  const size_t budget = std::max<size_t>(size_t(1) << 20, bins.max_tile_count());
  const EntryGrad<S> zero{};
  int t0 = 0;
  while (t0 < nt) {
    size_t ents = 0;
    int t1 = t0;
    while (t1 < nt && (t1 == t0 || ents + bins.count(t1) <= budget)) ents += bins.count(t1++);
    if (ents == 0) { t0 = t1; continue; }
    uint32_t base = 0;
    for (int t = t0; t < t1; ++t)
      if (bins.count(t)) { base = bins.begin(t); break; }
    acc.assign(ents, zero);
    parallel_for(workers, size_t(t1 - t0), [&](size_t task, int wid) {
      const int t = t0 + int(task);
      if (bins.count(t) == 0) return;
      TileWork<S>& w = work[size_t(wid)];
      load_tile(p, bins, t, s, w);
      backward_tile(w, fwd, view, s, acc.data() + (w.begin - base));
    });
    // Tile-level entry sums into the per-Gaussian sums in ascending tile order; parallel over
    // disjoint Gaussian-id ranges, each scanning the batch in entry (= tile) order.
    const size_t parts = size_t(workers);
    parallel_for(workers, parts, [&](size_t part, int) {
      const size_t lo = n * part / parts, hi = n * (part + 1) / parts;
      for (size_t e = 0; e < ents; ++e) {
        const size_t gid = bins.gaussian[base + e];
        if (gid >= lo && gid < hi) add_entry(acc[e], gid, g);
      }
    });
    t0 = t1;
  }
  return g;
}

template <class S>
RenderResult<S> render(const GaussianMap<S>& map, const Camera<S>& cam, const RasterSettings& s,
                       const uint8_t* active_mask) {
  RenderResult<S> r;
  r.proj = preprocess(map, cam, s, active_mask);
  r.bins = bin(r.proj, cam, s);
  r.fwd = forward(r.proj, r.bins, cam, s);
  return r;
}

#define RTGS_RENDER_INSTANTIATE(S)                                                                                 \
  template struct ForwardResult<S>;                                                                                \
  template struct Grad2D<S>;                                                                                       \
  template WorkloadStats workload_stats<S>(const ForwardResult<S>&, const RasterSettings&);                        \
  template void load_tile<S>(const Projected<S>&, const TileBins&, int, const RasterSettings&, TileWork<S>&);      \
  template void forward_subtile<S>(TileWork<S>&, int, const RasterSettings&, ForwardResult<S>&, uint32_t*);        \
  template void forward_tile<S>(TileWork<S>&, const RasterSettings&, ForwardResult<S>&, uint32_t*);                \
  template void backward_subtile<S>(TileWork<S>&, int, const ForwardResult<S>&, const PixelGradView<S>&,           \
                                    const RasterSettings&, EntryGrad<S>*);                                         \
  template void backward_tile<S>(TileWork<S>&, const ForwardResult<S>&, const PixelGradView<S>&,                   \
                                 const RasterSettings&, EntryGrad<S>*);                                            \
  template void commit_tile_grads<S>(const TileWork<S>&, const EntryGrad<S>*, Grad2D<S>&);                         \
  template ForwardResult<S> forward<S>(const Projected<S>&, const TileBins&, const Camera<S>&,                     \
                                       const RasterSettings&);                                                     \
  template Grad2D<S> backward<S>(const Projected<S>&, const TileBins&, const ForwardResult<S>&, const Camera<S>&,  \
                                 const Image<S>&, const Image<S>&, const RasterSettings&, const Image<S>*);        \
  template RenderResult<S> render<S>(const GaussianMap<S>&, const Camera<S>&, const RasterSettings&,               \
                                     const uint8_t*);
RTGS_RENDER_INSTANTIATE(float)
RTGS_RENDER_INSTANTIATE(double)
#undef RTGS_RENDER_INSTANTIATE

}  // namespace rtgs::golden
