// Gaussian insertion, 3-NN scales, densification and opacity resets (see map_ops.hpp).
#include "rtgs/slam/map_ops.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "rtgs/golden/rasterizer.hpp"

namespace rtgs::slam {

using golden::GaussianMap;
using golden::ParamGroup;
using Vec3f = golden::Vec3<float>;

// ------------------------------------------------------------------------------ k-d tree KNN

namespace {

class KdTree {
 public:
  explicit KdTree(const std::vector<Vec3f>& pts) : pts_(pts), idx_(pts.size()) {
    std::iota(idx_.begin(), idx_.end(), 0u);
    if (!pts.empty()) build(0, uint32_t(pts.size()));
  }

  /// Squared distances of the k nearest points other than `self` (ascending), into best.
  void query(uint32_t self, int k, std::vector<float>& best) const {
    best.clear();
    if (nodes_.empty()) return;
    search(0, pts_[self], self, size_t(k), best);
  }

 private:
  struct Node {
    uint32_t begin, end;  // index range of the subtree
    int axis;             // -1 = leaf
    float split;
    int32_t left, right;
  };
  static constexpr uint32_t kLeaf = 8;

  int32_t build(uint32_t b, uint32_t e) {
    const int32_t id = int32_t(nodes_.size());
    nodes_.push_back({b, e, -1, 0.0f, -1, -1});
    if (e - b <= kLeaf) return id;
    Vec3f lo = pts_[idx_[b]], hi = lo;
    for (uint32_t i = b + 1; i < e; ++i) {
      lo = lo.cwiseMin(pts_[idx_[i]]);
      hi = hi.cwiseMax(pts_[idx_[i]]);
    }
    int axis = 0;
    const Vec3f ext = hi - lo;
    if (ext[1] > ext[axis]) axis = 1;
    if (ext[2] > ext[axis]) axis = 2;
    const uint32_t mid = b + (e - b) / 2;
    std::nth_element(idx_.begin() + b, idx_.begin() + mid, idx_.begin() + e, [&](uint32_t x, uint32_t y) {
      const float a = pts_[x][axis], c = pts_[y][axis];
      return a < c || (a == c && x < y);
    });
    const float split = pts_[idx_[mid]][axis];
    const int32_t l = build(b, mid);
    const int32_t r = build(mid, e);
    Node& n = nodes_[size_t(id)];
    n.axis = axis;
    n.split = split;
    n.left = l;
    n.right = r;
    return id;
  }

  static void offer(std::vector<float>& best, size_t k, float d2) {
    if (best.size() < k) {
      best.insert(std::upper_bound(best.begin(), best.end(), d2), d2);
    } else if (d2 < best.back()) {
      best.pop_back();
      best.insert(std::upper_bound(best.begin(), best.end(), d2), d2);
    }
  }

  void search(int32_t ni, const Vec3f& q, uint32_t self, size_t k, std::vector<float>& best) const {
    const Node& n = nodes_[size_t(ni)];
    if (n.axis < 0) {
      for (uint32_t i = n.begin; i < n.end; ++i) {
        const uint32_t j = idx_[i];
        if (j == self) continue;
        offer(best, k, (pts_[j] - q).squaredNorm());
      }
      return;
    }
    const float diff = q[n.axis] - n.split;
    const int32_t near = diff < 0 ? n.left : n.right, far = diff < 0 ? n.right : n.left;
    search(near, q, self, k, best);
    if (best.size() < k || diff * diff <= best.back()) search(far, q, self, k, best);
  }

  const std::vector<Vec3f>& pts_;
  std::vector<uint32_t> idx_;
  std::vector<Node> nodes_;
};

}  // namespace

std::vector<float> knn_mean_sq_dist(const std::vector<Vec3f>& pts, int k) {
  std::vector<float> out(pts.size(), 0.0f);
  if (pts.size() < 2 || k < 1) return out;
  KdTree tree(pts);
  std::vector<float> best;
  best.reserve(size_t(k) + 1);
  for (size_t i = 0; i < pts.size(); ++i) {
    tree.query(uint32_t(i), k, best);
    double s = 0;
    for (float d : best) s += double(d);
    out[i] = best.empty() ? 0.0f : float(s / double(best.size()));
  }
  return out;
}

// ------------------------------------------------------------------------------ insertion

golden::Image<float> keyframe_depth(const golden::Image<float>& rgb, const golden::Image<float>& depth,
                                    double thr) {
  golden::Image<float> d = depth;
  if (rgb.empty() || rgb.pixels() != depth.pixels()) return d;
  for (size_t p = 0; p < d.pixels(); ++p) {
    float s = 0;
    for (int c = 0; c < rgb.c; ++c) s += rgb.plane(c)[p];
    if (!(s > float(thr))) d.data[p] = 0.0f;
  }
  return d;
}

namespace {
// numpy median (mean of the two middle values for an even count).
double np_median(std::vector<float> v) {
  if (v.empty()) return 0.0;
  const size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(h), v.end());
  const double hi = v[h];
  if (n % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(h));
  return 0.5 * (lo + hi);
}
}  // namespace

GaussianMap<float> gaussians_from_rgbd(const golden::Image<float>& rgb, const golden::Image<float>& depth,
                                       const golden::Camera<float>& cam, float exp_a, float exp_b,
                                       const InsertionParams& p, Rng& rng) {
  if (rgb.c != 3 || depth.c != 1 || rgb.w != depth.w || rgb.h != depth.h)
    throw std::invalid_argument("gaussians_from_rgbd: colour / depth layout");
  const int W = depth.w, H = depth.h;
  double point_size = p.point_size;
  if (p.adaptive_point_size) point_size = std::min(0.05, point_size * np_median(depth.data));

  std::vector<uint32_t> valid;
  valid.reserve(depth.pixels());
  for (size_t px = 0; px < depth.pixels(); ++px) {
    const float d = depth.data[px];
    if (d > 0.0f && double(d) <= p.depth_max) valid.push_back(uint32_t(px));
  }
  // Uniform subsample without replacement: partial Fisher-Yates, then pixel order.
  const size_t keep = p.downsample <= 1 ? valid.size() : valid.size() / size_t(p.downsample);
  for (size_t i = 0; i < keep; ++i) {
    const size_t j = i + size_t(rng.below(valid.size() - i));
    std::swap(valid[i], valid[j]);
  }
  valid.resize(keep);
  std::sort(valid.begin(), valid.end());

  const golden::Mat3<float> Rt = cam.R.transpose();
  std::vector<Vec3f> pts(keep);
  GaussianMap<float> g;
  g.sh_degree = p.sh_degree;
  g.isotropic = p.isotropic;
  g.resize(keep);
  const float ea = std::exp(exp_a);
  for (size_t i = 0; i < keep; ++i) {
    const int u = int(valid[i] % uint32_t(W)), v = int(valid[i] / uint32_t(W));
    const float d = depth.data[valid[i]];
    const Vec3f pc((float(u) - cam.cx) * d / cam.fx, (float(v) - cam.cy) * d / cam.fy, d);
    pts[i] = Rt * (pc - cam.t);
    for (int c = 0; c < 3; ++c) {
      float x = ea * rgb.at(c, v, u) + exp_b;
      x = std::min(1.0f, std::max(0.0f, x));
      const float q = float(int(x * 255.0f)) / 255.0f;  // uint8 truncation, /255
      g.f_dc[3 * i + size_t(c)] = (q - 0.5f) / float(golden::kSH_C0);
    }
    for (int c = 0; c < 3; ++c) g.xyz[3 * i + size_t(c)] = pts[i][c];
    g.rotation[4 * i] = 1.0f;
    g.opacity[i] = 0.0f;  // logit(0.5)
  }
  (void)H;
  const std::vector<float> d2 = knn_mean_sq_dist(pts, 3);
  const int st = g.stride(ParamGroup::scaling);
  for (size_t i = 0; i < keep; ++i) {
    const float s = std::log(std::sqrt(std::max(d2[i], 1e-7f) * float(point_size)));
    for (int a = 0; a < st; ++a) g.scaling[size_t(st) * i + size_t(a)] = s;
  }
  return g;
}

// ------------------------------------------------------------------------------ densification

void DensifyStats::reset(size_t n) {
  grad_accum.assign(n, 0.0f);
  denom.assign(n, 0.0f);
  max_radii.assign(n, 0);
}

void DensifyStats::add(const std::vector<float>& g, const std::vector<uint16_t>& seen, const std::vector<int32_t>& r) {
  const size_t n = size();
  if (g.size() != n || seen.size() != n || r.size() != n)
    throw std::invalid_argument("DensifyStats::add: size mismatch");
  for (size_t i = 0; i < n; ++i) {
    grad_accum[i] += g[i];
    denom[i] += float(seen[i]);
    max_radii[i] = std::max(max_radii[i], r[i]);
  }
}

std::vector<int64_t> compact_map(GaussianMap<float>& map, golden::GaussianAdam<float>& adam,
                                 const std::vector<uint8_t>& keep) {
  if (keep.size() != map.size()) throw std::invalid_argument("compact_map: mask size");
  std::vector<int64_t> origin;
  origin.reserve(keep.size());
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) origin.push_back(int64_t(i));
  map.compact(keep);
  adam.compact(keep);
  return origin;
}

namespace {
float max_scale(const GaussianMap<float>& m, size_t i) { return m.scale(i).maxCoeff(); }

GaussianMap<float> gather(const GaussianMap<float>& m, const std::vector<uint32_t>& ids) {
  GaussianMap<float> o = m.zeros_like(ids.size());
  for (ParamGroup g : golden::kAllGroups) {
    const size_t st = size_t(m.stride(g));
    const auto& src = m.group(g);
    auto& dst = o.group(g);
    for (size_t k = 0; k < ids.size(); ++k)
      for (size_t j = 0; j < st; ++j) dst[k * st + j] = src[size_t(ids[k]) * st + j];
  }
  return o;
}

std::vector<int64_t> compose(const std::vector<int64_t>& first, const std::vector<int64_t>& second) {
  std::vector<int64_t> o(second.size(), -1);
  for (size_t i = 0; i < second.size(); ++i)
    if (second[i] >= 0) o[i] = first[size_t(second[i])];
  return o;
}
}  // namespace

DensifyResult densify_and_prune(GaussianMap<float>& map, golden::GaussianAdam<float>& adam, DensifyStats& stats,
                                const DensifyParams& p, Rng& rng) {
  DensifyResult res;
  const size_t n = map.size();
  if (stats.size() != n) throw std::invalid_argument("densify_and_prune: stats size differs from the map");
  std::vector<float> grads(n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    const float g = stats.denom[i] > 0 ? stats.grad_accum[i] / stats.denom[i] : 0.0f;
    grads[i] = std::isfinite(g) ? g : 0.0f;
  }
  const float thr = float(p.grad_threshold);
  const float dense = float(p.percent_dense * p.extent);
  std::vector<int64_t> origin(n);
  std::iota(origin.begin(), origin.end(), int64_t(0));

  // Clone.
  std::vector<uint32_t> clone_ids, split_ids;
  for (size_t i = 0; i < n; ++i) {
    if (!(std::fabs(grads[i]) >= thr)) continue;
    if (max_scale(map, i) <= dense)
      clone_ids.push_back(uint32_t(i));
    else
      split_ids.push_back(uint32_t(i));
  }
  if (!clone_ids.empty()) {
    map.append(gather(map, clone_ids));
    adam.append(clone_ids.size());
    origin.resize(map.size(), -1);
  }
  res.cloned = clone_ids.size();

  // Split (parents are original Gaussians only: the clones' padded grads are 0).
  if (!split_ids.empty()) {
    const size_t ns = split_ids.size();
    GaussianMap<float> kids = map.zeros_like(2 * ns);
    const int sst = map.stride(ParamGroup::scaling);
    for (size_t c = 0; c < 2; ++c)
      for (size_t k = 0; k < ns; ++k) {
        const size_t src = split_ids[k], dst = c * ns + k;
        const Vec3f s = map.scale(src);
        Vec3f eps;
        for (int a = 0; a < 3; ++a) eps[a] = float(rng.normal()) * s[a];
        const golden::Mat3<float> R = golden::quat_to_rotmat(map.quat(src));
        const Vec3f mu = R * eps + map.mean(src);
        for (int a = 0; a < 3; ++a) kids.xyz[3 * dst + size_t(a)] = mu[a];
        for (int a = 0; a < sst; ++a)
          kids.scaling[size_t(sst) * dst + size_t(a)] =
              std::log(std::exp(map.scaling[size_t(sst) * src + size_t(a)]) / 1.6f);
        for (int a = 0; a < 4; ++a) kids.rotation[4 * dst + size_t(a)] = map.rotation[4 * src + size_t(a)];
        for (int a = 0; a < 3; ++a) kids.f_dc[3 * dst + size_t(a)] = map.f_dc[3 * src + size_t(a)];
        const size_t fr = size_t(map.stride(ParamGroup::f_rest));
        for (size_t a = 0; a < fr; ++a) kids.f_rest[fr * dst + a] = map.f_rest[fr * src + a];
        kids.opacity[dst] = map.opacity[src];
      }
    map.append(kids);
    adam.append(2 * ns);
    origin.resize(map.size(), -1);
    std::vector<uint8_t> keep(map.size(), 1);
    for (uint32_t s : split_ids) keep[s] = 0;
    origin = compose(origin, compact_map(map, adam, keep));
  }
  res.split = split_ids.size();

  // Prune.
  {
    const size_t m = map.size();
    std::vector<uint8_t> keep(m, 1);
    // The stats were zeroed by any append above (densification_postfix), so the screen-size
    // test only sees the accumulated radii when nothing was appended.
    const bool appended = !clone_ids.empty() || !split_ids.empty();
    size_t pruned = 0;
    for (size_t i = 0; i < m; ++i) {
      bool prune = map.opacity_act(i) < float(p.min_opacity);
      if (p.screen_size_prune) {
        const int64_t o = origin[i];
        const int32_t rad = (!appended && o >= 0) ? stats.max_radii[size_t(o)] : 0;
        prune = prune || double(rad) > p.max_screen_size || double(max_scale(map, i)) > 0.1 * p.extent;
      }
      if (prune) {
        keep[i] = 0;
        ++pruned;
      }
    }
    if (pruned > 0) origin = compose(origin, compact_map(map, adam, keep));
    res.pruned = pruned;
  }
  stats.reset(map.size());
  res.origin = std::move(origin);
  return res;
}

void reset_opacity(GaussianMap<float>& map, golden::GaussianAdam<float>& adam, double value) {
  const float lv = float(golden::inverse_sigmoid(value));
  for (size_t i = 0; i < map.size(); ++i) {
    if (map.opacity_act(i) > float(value)) map.opacity[i] = lv;  // min(o, value); smaller ones keep theirs
  }
  adam.reset_moments(ParamGroup::opacity);
}

void reset_opacity_nonvisible(GaussianMap<float>& map, golden::GaussianAdam<float>& adam,
                              const std::vector<uint8_t>& visible, double value) {
  const float lv = float(golden::inverse_sigmoid(value));
  for (size_t i = 0; i < map.size(); ++i)
    if (i >= visible.size() || !visible[i]) map.opacity[i] = lv;
  adam.reset_moments(ParamGroup::opacity);
}

}  // namespace rtgs::slam
