// Golden model core types: planar images, pinhole cameras (world->camera pose) and the
// Gaussian map in structure-of-arrays form. SystemC-free; shared by modules, firmware, tests.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rtgs::golden {

template <class S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec4 = Eigen::Matrix<S, 4, 1>;
template <class S> using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat4 = Eigen::Matrix<S, 4, 4>;

/// Planar (CHW) image, row-major within a channel: at(c, y, x) = data[(c*h + y)*w + x].
template <class S>
struct Image {
  int w = 0, h = 0, c = 0;
  std::vector<S> data;
  Image() = default;
  Image(int width, int height, int channels, S fill = S(0))
      : w(width), h(height), c(channels), data(size_t(width) * height * channels, fill) {}
  S& at(int ch, int y, int x) { return data[(size_t(ch) * h + y) * w + x]; }
  const S& at(int ch, int y, int x) const { return data[(size_t(ch) * h + y) * w + x]; }
  S* plane(int ch) { return data.data() + size_t(ch) * h * w; }
  const S* plane(int ch) const { return data.data() + size_t(ch) * h * w; }
  size_t pixels() const { return size_t(w) * h; }
  bool empty() const { return data.empty(); }
};

/// Pinhole camera. Pose is world->camera: p_C = R * p_W + t (MonoGS's T_cw).
template <class S>
struct Camera {
  int width = 0, height = 0;
  S fx = S(1), fy = S(1), cx = S(0), cy = S(0);
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> t = Vec3<S>::Zero();

  /// Camera centre in world coordinates, c = -R^T t.
  Vec3<S> center() const { return -R.transpose() * t; }
  Mat4<S> T_cw() const {
    Mat4<S> T = Mat4<S>::Identity();
    T.template block<3, 3>(0, 0) = R;
    T.template block<3, 1>(0, 3) = t;
    return T;
  }
  void set_T_cw(const Mat4<S>& T) {
    R = T.template block<3, 3>(0, 0);
    t = T.template block<3, 1>(0, 3);
  }
  /// Same pose, image scaled to (w, h); intrinsics scaled per axis (OpenCV pixel-centre model).
  Camera scaled_to(int w, int h) const {
    Camera c = *this;
    const S sx = S(w) / S(width), sy = S(h) / S(height);
    c.width = w; c.height = h;
    c.fx = fx * sx; c.fy = fy * sy;
    c.cx = (cx + S(0.5)) * sx - S(0.5);
    c.cy = (cy + S(0.5)) * sy - S(0.5);
    return c;
  }
  template <class T> Camera<T> cast() const {
    Camera<T> c;
    c.width = width; c.height = height;
    c.fx = T(fx); c.fy = T(fy); c.cx = T(cx); c.cy = T(cy);
    c.R = R.template cast<T>(); c.t = t.template cast<T>();
    return c;
  }
};

/// Optimisable parameter groups of the map (as in 3DGS / MonoGS).
enum class ParamGroup { xyz, f_dc, f_rest, opacity, scaling, rotation };
inline constexpr ParamGroup kAllGroups[] = {ParamGroup::xyz,     ParamGroup::f_dc,    ParamGroup::f_rest,
                                            ParamGroup::opacity, ParamGroup::scaling, ParamGroup::rotation};
inline const char* group_name(ParamGroup g) {
  switch (g) {
    case ParamGroup::xyz: return "xyz";
    case ParamGroup::f_dc: return "f_dc";
    case ParamGroup::f_rest: return "f_rest";
    case ParamGroup::opacity: return "opacity";
    case ParamGroup::scaling: return "scaling";
    case ParamGroup::rotation: return "rotation";
  }
  return "?";
}

/// Number of SH coefficients per channel beyond band 0 for degree D: (D+1)^2 - 1.
constexpr int sh_rest_count(int degree) { return (degree + 1) * (degree + 1) - 1; }

/// Gaussian map, structure of arrays, raw (pre-activation) parameters, Gaussian i at
/// [i*stride, (i+1)*stride) of each array. The same type holds gradients w.r.t. the raw
/// parameters. Activations: scale = exp(scaling), opacity = sigmoid(opacity),
/// rotation = normalised quaternion (w, x, y, z); isotropic maps keep one log-scale.
template <class S>
struct GaussianMap {
  int sh_degree = 0;       // max SH degree D in 0..3
  bool isotropic = false;  // one log-scale per Gaussian (repeated to 3 axes)
  std::vector<S> xyz;      // 3: world position
  std::vector<S> f_dc;     // 3: SH band-0 coefficient per RGB channel
  std::vector<S> f_rest;   // 3*K, K = sh_rest_count(D): coefficient-major, [k*3 + ch]
  std::vector<S> opacity;  // 1: raw opacity (logit)
  std::vector<S> scaling;  // 3 (1 if isotropic): log-scale
  std::vector<S> rotation; // 4: raw quaternion (w, x, y, z)

  size_t size() const { return opacity.size(); }
  int stride(ParamGroup g) const {
    switch (g) {
      case ParamGroup::xyz: return 3;
      case ParamGroup::f_dc: return 3;
      case ParamGroup::f_rest: return 3 * sh_rest_count(sh_degree);
      case ParamGroup::opacity: return 1;
      case ParamGroup::scaling: return isotropic ? 1 : 3;
      case ParamGroup::rotation: return 4;
    }
    return 0;
  }
  std::vector<S>& group(ParamGroup g) {
    switch (g) {
      case ParamGroup::xyz: return xyz;
      case ParamGroup::f_dc: return f_dc;
      case ParamGroup::f_rest: return f_rest;
      case ParamGroup::opacity: return opacity;
      case ParamGroup::scaling: return scaling;
      case ParamGroup::rotation: return rotation;
    }
    throw std::logic_error("bad ParamGroup");
  }
  const std::vector<S>& group(ParamGroup g) const { return const_cast<GaussianMap*>(this)->group(g); }

  /// Resize every array to n Gaussians (new entries zero).
  void resize(size_t n) {
    for (ParamGroup g : kAllGroups) group(g).resize(n * size_t(stride(g)), S(0));
  }
  /// Same layout (degree, isotropy), n Gaussians, all zero: e.g. a gradient buffer.
  GaussianMap zeros_like(size_t n) const {
    GaussianMap m;
    m.sh_degree = sh_degree; m.isotropic = isotropic;
    m.resize(n);
    return m;
  }
  GaussianMap zeros_like() const { return zeros_like(size()); }
  void set_zero() { for (ParamGroup g : kAllGroups) std::fill(group(g).begin(), group(g).end(), S(0)); }
  /// Append another map of the same layout.
  void append(const GaussianMap& o) {
    if (o.sh_degree != sh_degree || o.isotropic != isotropic)
      throw std::invalid_argument("GaussianMap::append: layouts differ");
    for (ParamGroup g : kAllGroups) group(g).insert(group(g).end(), o.group(g).begin(), o.group(g).end());
  }
  /// Keep only Gaussians with keep[i] != 0 (order preserved).
  void compact(const std::vector<uint8_t>& keep) {
    if (keep.size() != size()) throw std::invalid_argument("GaussianMap::compact: mask size mismatch");
    for (ParamGroup g : kAllGroups) {
      auto& v = group(g);
      const size_t st = size_t(stride(g));
      size_t o = 0;
      for (size_t i = 0; i < keep.size(); ++i)
        if (keep[i]) { for (size_t k = 0; k < st; ++k) v[o * st + k] = v[i * st + k]; ++o; }
      v.resize(o * st);
    }
  }
  /// Consistency of array sizes; throws std::invalid_argument naming the array.
  void check() const {
    const size_t n = size();
    for (ParamGroup g : kAllGroups)
      if (group(g).size() != n * size_t(stride(g)))
        throw std::invalid_argument(std::string("GaussianMap: array '") + group_name(g) + "' has wrong size");
  }

  // --- activations -------------------------------------------------------------
  Vec3<S> mean(size_t i) const { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
  Vec3<S> scale(size_t i) const {
    if (isotropic) { S s = std::exp(scaling[i]); return {s, s, s}; }
    return {std::exp(scaling[3 * i]), std::exp(scaling[3 * i + 1]), std::exp(scaling[3 * i + 2])};
  }
  S opacity_act(size_t i) const { return S(1) / (S(1) + std::exp(-opacity[i])); }
  /// Normalised quaternion (w, x, y, z); raw / max(|raw|, 1e-12).
  Vec4<S> quat(size_t i) const {
    Vec4<S> q(rotation[4 * i], rotation[4 * i + 1], rotation[4 * i + 2], rotation[4 * i + 3]);
    S n = q.norm();
    return q / std::max(n, S(1e-12));
  }

  template <class T> GaussianMap<T> cast() const {
    GaussianMap<T> m;
    m.sh_degree = sh_degree; m.isotropic = isotropic;
    for (ParamGroup g : kAllGroups) {
      const auto& src = group(g);
      m.group(g).assign(src.begin(), src.end());
    }
    return m;
  }
};

constexpr double kSH_C0 = 0.28209479177387814;
inline double inverse_sigmoid(double p) { return std::log(p / (1.0 - p)); }

}  // namespace rtgs::golden
