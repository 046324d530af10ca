// Built-in synthetic RGB-D scene: ray-cast textured box room with objects, exact depth, smooth GT trajectory.
#include "rtgs/dataset/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "detail.hpp"
#include "rtgs/dataset/replica.hpp"
#include "rtgs/dataset/tum.hpp"
#include "rtgs/golden/se3.hpp"

namespace rtgs::dataset {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 mix(V3 a, V3 b, double t) { return a + (b - a) * t; }

/// splitmix64: the scene's only random source (portable, unlike std distributions).
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uni(double a, double b) { return a + (b - a) * double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

inline uint32_t hash3(int x, int y, int z, uint32_t seed) {
  uint32_t h = seed ^ (uint32_t(x) * 0x8da6b343u) ^ (uint32_t(y) * 0xd8163841u) ^ (uint32_t(z) * 0xcb1ab31fu);
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
inline double lattice(int x, int y, int z, uint32_t seed) { return double(hash3(x, y, z, seed) >> 8) * (1.0 / 16777216.0); }
inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double smoothstep(double a, double b, double x) {
  double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

/// Smooth 3-D value noise in [0, 1] (quintic-faded trilinear interpolation of hashed lattice values).
double vnoise(V3 p, uint32_t seed) {
  const double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const int ix = int(fx), iy = int(fy), iz = int(fz);
  const double u = fade(p.x - fx), v = fade(p.y - fy), w = fade(p.z - fz);
  auto L = [&](int dx, int dy, int dz) { return lattice(ix + dx, iy + dy, iz + dz, seed); };
  const double x00 = L(0, 0, 0) + (L(1, 0, 0) - L(0, 0, 0)) * u, x10 = L(0, 1, 0) + (L(1, 1, 0) - L(0, 1, 0)) * u;
  const double x01 = L(0, 0, 1) + (L(1, 0, 1) - L(0, 0, 1)) * u, x11 = L(0, 1, 1) + (L(1, 1, 1) - L(0, 1, 1)) * u;
  const double y0 = x00 + (x10 - x00) * v, y1 = x01 + (x11 - x01) * v;
  return y0 + (y1 - y0) * w;
}
/// Two-octave fractal noise in [0, 1].
double fbm2(V3 p, uint32_t seed) { return (2.0 * vnoise(p, seed) + vnoise(p * 2.03, seed + 17u)) / 3.0; }

enum Material { kFloor, kCeiling, kWallXn, kWallXp, kWallYn, kWallYp, kBoxA, kBoxB, kCabinet, kSphereA, kSphereB,
                kCylinder, kCylinderTop, kMaterials };

struct OBox {
  V3 c, h;  // centre, half extents (local axes)
  double cs = 1, sn = 0;  // yaw
  double bound2 = 0;      // squared bounding radius
  int mat = 0;
};
struct Sphere {
  V3 c;
  double r = 0;
  int mat = 0;
};
struct Cylinder {  // vertical, standing on the floor
  double x = 0, y = 0, r = 0, h = 0;
};

struct Hit {
  double t = kInf;
  V3 n;     // world normal (unit, facing the ray)
  V3 q;     // texture coordinates: local point
  int mat = -1;
};

}  // namespace

struct SyntheticScene::Impl {
  V3 lo{-3, -3, 0}, hi{3, 3, 2.6};
  OBox boxes[3];
  Sphere spheres[2];
  Cylinder cyl;
  V3 light{0.3, -0.2, 2.3};
  V3 colA[kMaterials], colB[kMaterials];
  uint32_t nseed = 0;
  bool shading = true;
  // trajectory
  double th0 = 0, dir = 1, ph[12] = {};

  void intersect(V3 o, V3 d, Hit& h) const;
  V3 shade(V3 o, V3 d) const;
  V3 albedo(const Hit& h, V3 p) const;
};

namespace {

void hit_room(V3 lo, V3 hi, V3 o, V3 d, Hit& h) {
  // Inside an axis-aligned box: the exit distance along each axis; the smallest wins.
  const double oc[3] = {o.x, o.y, o.z}, dc[3] = {d.x, d.y, d.z}, l[3] = {lo.x, lo.y, lo.z}, u[3] = {hi.x, hi.y, hi.z};
  static const int kNeg[3] = {kWallXn, kWallYn, kFloor}, kPos[3] = {kWallXp, kWallYp, kCeiling};
  for (int a = 0; a < 3; ++a) {
    if (dc[a] == 0) continue;
    const double t = ((dc[a] > 0 ? u[a] : l[a]) - oc[a]) / dc[a];
    if (t > 0 && t < h.t) {
      h.t = t;
      V3 n;
      (a == 0 ? n.x : a == 1 ? n.y : n.z) = dc[a] > 0 ? -1.0 : 1.0;
      h.n = n;
      h.mat = dc[a] > 0 ? kPos[a] : kNeg[a];
      h.q = o + d * t;
    }
  }
}

void hit_box(const OBox& b, V3 o, V3 d, Hit& h) {
  const V3 oc = o - b.c;
  // Bounding-sphere rejection.
  const double dd = dot(d, d), bq = dot(oc, d), cq = dot(oc, oc) - b.bound2;
  if (cq > 0 && (bq > 0 || bq * bq < dd * cq)) return;
  // To local axes (rotation about z by -yaw).
  const V3 lo{b.cs * oc.x + b.sn * oc.y, -b.sn * oc.x + b.cs * oc.y, oc.z};
  const V3 ld{b.cs * d.x + b.sn * d.y, -b.sn * d.x + b.cs * d.y, d.z};
  const double O[3] = {lo.x, lo.y, lo.z}, D[3] = {ld.x, ld.y, ld.z}, E[3] = {b.h.x, b.h.y, b.h.z};
  double tmin = -kInf, tmax = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (D[a] == 0) {
      if (std::abs(O[a]) > E[a]) return;
      continue;
    }
    double t1 = (-E[a] - O[a]) / D[a], t2 = (E[a] - O[a]) / D[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tmin) { tmin = t1; axis = a; }
    tmax = std::min(tmax, t2);
  }
  if (axis < 0 || tmin > tmax || tmin <= 1e-9 || tmin >= h.t) return;
  h.t = tmin;
  V3 nl;
  (axis == 0 ? nl.x : axis == 1 ? nl.y : nl.z) = D[axis] > 0 ? -1.0 : 1.0;
  h.n = {b.cs * nl.x - b.sn * nl.y, b.sn * nl.x + b.cs * nl.y, nl.z};
  h.q = lo + ld * tmin;
  h.mat = b.mat;
}

void hit_sphere(const Sphere& s, V3 o, V3 d, Hit& h) {
  const V3 oc = o - s.c;
  const double a = dot(d, d), b = dot(oc, d), c = dot(oc, oc) - s.r * s.r;
  const double disc = b * b - a * c;
  if (disc <= 0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 1e-9 || t >= h.t) return;
  h.t = t;
  h.q = oc + d * t;
  h.n = h.q * (1.0 / s.r);
  h.mat = s.mat;
}

void hit_cylinder(const Cylinder& cy, V3 o, V3 d, Hit& h) {
  const double ox = o.x - cy.x, oy = o.y - cy.y;
  const double a = d.x * d.x + d.y * d.y, b = ox * d.x + oy * d.y, c = ox * ox + oy * oy - cy.r * cy.r;
  if (a > 0) {
    const double disc = b * b - a * c;
    if (disc > 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z + t * d.z;
      if (t > 1e-9 && t < h.t && z >= 0 && z <= cy.h) {
        h.t = t;
        h.q = {ox + t * d.x, oy + t * d.y, z};
        h.n = {h.q.x / cy.r, h.q.y / cy.r, 0};
        h.mat = kCylinder;
      }
    }
  }
  if (d.z != 0) {  // top cap
    const double t = (cy.h - o.z) / d.z;
    if (t > 1e-9 && t < h.t) {
      const double x = ox + t * d.x, y = oy + t * d.y;
      if (x * x + y * y <= cy.r * cy.r) {
        h.t = t;
        h.q = {x, y, cy.h};
        h.n = {0, 0, d.z < 0 ? 1.0 : -1.0};
        h.mat = kCylinderTop;
      }
    }
  }
}

}  // namespace

void SyntheticScene::Impl::intersect(V3 o, V3 d, Hit& h) const {
  hit_room(lo, hi, o, d, h);
  for (const OBox& b : boxes) hit_box(b, o, d, h);
  for (const Sphere& s : spheres) hit_sphere(s, o, d, h);
  hit_cylinder(cyl, o, d, h);
}

V3 SyntheticScene::Impl::albedo(const Hit& h, V3 p) const {
  const V3 q = h.q;
  const uint32_t s = nseed + uint32_t(h.mat) * 101u;
  const V3 A = colA[h.mat], B = colB[h.mat];
  switch (h.mat) {
    case kFloor: {  // planks along x, 0.2 m wide, with grain, seams and per-plank tone
      const double u = (q.y + 3.0) / 0.2;
      const double id = std::floor(u), fu = u - id;
      const double tone = 0.75 + 0.4 * lattice(int(id), 7, 3, s);
      const double seam = smoothstep(0.0, 0.05, fu) * smoothstep(1.0, 0.95, fu);
      const double grain = 0.5 + 0.5 * std::sin(q.y * 130.0 + 5.0 * vnoise({q.x * 1.7 + id * 3.1, q.y * 6, 0.5}, s));
      const double fine = vnoise(p * 11.0, s + 1u);
      return mix(A, B, 0.6 * grain) * (tone * (0.55 + 0.45 * seam) * (0.88 + 0.24 * fine));
    }
    case kCeiling: {  // tiles with grid lines
      const double gx = std::abs(q.x / 0.6 - std::round(q.x / 0.6)), gy = std::abs(q.y / 0.6 - std::round(q.y / 0.6));
      const double line = smoothstep(0.0, 0.04, std::min(gx, gy));
      return A * ((0.8 + 0.3 * fbm2(p * 1.3, s)) * (0.7 + 0.3 * line));
    }
    case kWallXn: case kWallXp: case kWallYn: case kWallYp: {
      const double u = (h.mat == kWallXn || h.mat == kWallXp) ? q.y : q.x;
      const double stripes = 0.5 + 0.5 * std::sin(u * (2 * kPi / 0.3) + 1.5 * vnoise({u * 0.7, q.z * 0.7, 0.0}, s));
      const double big = fbm2(p * 0.8, s + 2u);
      const double fine = vnoise(p * 9.0, s + 3u);
      V3 c = mix(A, B, 0.45 * stripes) * ((0.65 + 0.55 * big) * (0.9 + 0.2 * fine));
      // A poster on the +x wall and the +y wall: fine checker of two colours.
      const bool poster = (h.mat == kWallXp && q.y > 0.4 && q.y < 1.6 && q.z > 0.6 && q.z < 1.5) ||
                          (h.mat == kWallYp && q.x > -1.8 && q.x < -0.6 && q.z > 0.5 && q.z < 1.3);
      if (poster) {
        const double ck = std::sin(u * (2 * kPi / 0.16)) * std::sin(q.z * (2 * kPi / 0.16));
        const double m = smoothstep(-0.25, 0.25, ck);
        c = mix(V3{0.85, 0.2, 0.15}, V3{0.15, 0.3, 0.8}, m) * (0.8 + 0.4 * vnoise(p * 14.0, s + 4u));
      }
      return c;
    }
    case kBoxA: case kBoxB: {  // 3-D checker of 12 cm with noise
      const double cs = 0.12;
      const int k = int(std::floor(q.x / cs)) + int(std::floor(q.y / cs)) + int(std::floor(q.z / cs));
      return ((k & 1) ? A : B) * (0.75 + 0.45 * vnoise(q * 7.0, s));
    }
    case kCabinet: {  // vertical grain, drawer lines every 0.45 m
      const double grain = 0.5 + 0.5 * std::sin(q.y * 60.0 + 4.0 * vnoise(q * 2.5, s));
      const double dz = std::abs(q.z / 0.45 - std::round(q.z / 0.45));
      const double line = smoothstep(0.0, 0.05, dz);
      return mix(A, B, 0.5 * grain) * ((0.5 + 0.5 * line) * (0.85 + 0.3 * vnoise(q * 10.0, s + 1u)));
    }
    case kSphereA: {  // six coloured segments, beach-ball style
      const double lon = std::atan2(q.y, q.x);
      const double seg = 0.5 + 0.5 * std::sin(3.0 * lon);
      return mix(A, B, smoothstep(0.3, 0.7, seg)) * (0.8 + 0.35 * vnoise(q * 12.0, s));
    }
    case kSphereB: {  // smooth latitude stripes
      const double lat = q.z / spheres[1].r;
      return mix(A, B, 0.5 + 0.5 * std::sin(lat * 5.0 * kPi)) * (0.75 + 0.4 * fbm2(q * 9.0, s));
    }
    case kCylinder: {  // rings along the height
      const double ring = 0.5 + 0.5 * std::sin(q.z * 45.0 + 2.0 * vnoise(q * 4.0, s));
      return mix(A, B, ring) * (0.8 + 0.3 * vnoise(q * 15.0, s + 1u));
    }
    case kCylinderTop: {
      const double r = std::sqrt(q.x * q.x + q.y * q.y);
      return mix(A, B, 0.5 + 0.5 * std::sin(r * 70.0)) * (0.85 + 0.3 * vnoise(q * 15.0, s));
    }
    default: return {0.5, 0.5, 0.5};
  }
}

V3 SyntheticScene::Impl::shade(V3 o, V3 d) const {
  Hit h;
  intersect(o, d, h);
  if (h.mat < 0) return {0, 0, 0};
  const V3 p = o + d * h.t;
  V3 c = albedo(h, p);
  if (shading) {
    const V3 L = light - p;
    const double d2 = dot(L, L);
    const double ndl = std::max(0.0, dot(h.n, L) / std::sqrt(d2));
    c = c * (0.38 + 0.8 * ndl / (1.0 + 0.07 * d2));
  }
  return {std::clamp(c.x, 0.0, 1.0), std::clamp(c.y, 0.0, 1.0), std::clamp(c.z, 0.0, 1.0)};
}

Intrinsics synthetic_intrinsics(int width, int height) {
  return Intrinsics(Pinhole{0.8 * width, 0.8 * width, width / 2.0 - 0.5, height / 2.0 - 0.5}, width, height);
}

namespace {
void check_params(const SceneParams& p, bool need_frames = true) {
  if (need_frames && p.frames <= 0) throw DatasetError(fmt::format("synthetic scene: frames = {} must be > 0 (empty sequence)", p.frames));
  if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
    throw DatasetError(fmt::format("synthetic scene: size {}x{} must be 1..16384 per side", p.width, p.height));
  if (p.antialias < 0 || p.antialias > 8)
    throw DatasetError(fmt::format("synthetic scene: antialias = {} must be 0..8", p.antialias));
  if (!std::isfinite(p.fps) || p.fps <= 0) throw DatasetError("synthetic scene: fps must be finite and > 0");
}
}  // namespace

SyntheticScene::SyntheticScene(const SceneParams& params) : params_(params) {
  check_params(params, false);
  auto m = std::make_shared<Impl>();
  Rng rng{params.seed * 0x2545F4914F6CDD1DULL + 0x1234567ULL};
  m->nseed = uint32_t(rng.next());
  m->shading = params.shading;
  auto j = [&](double a) { return rng.uni(-a, a); };
  auto box = [&](OBox& b, V3 c, V3 h, double yaw, int mat) {
    b.h = h;
    b.c = {c.x, c.y, h.z};  // resting on the floor
    b.cs = std::cos(yaw);
    b.sn = std::sin(yaw);
    b.bound2 = dot(h, h) * 1.0001;
    b.mat = mat;
  };
  const double sa = 1 + j(0.1), sb = 1 + j(0.1);
  box(m->boxes[0], {0.35 + j(0.05), -0.25 + j(0.05), 0}, {0.40 * sa, 0.25 * sa, 0.35 * sa}, 0.35 + j(0.2), kBoxA);
  box(m->boxes[1], {-0.5 + j(0.05), 0.45 + j(0.05), 0}, {0.22 * sb, 0.22 * sb, 0.22 * sb}, -0.5 + j(0.2), kBoxB);
  box(m->boxes[2], {2.7, -0.8 + j(0.2), 0}, {0.3, 0.6, 0.9 + j(0.1)}, 0.0, kCabinet);
  const OBox& ta = m->boxes[0];
  m->spheres[0] = {{ta.c.x + j(0.05), ta.c.y + j(0.05), 2 * ta.h.z + 0.17}, 0.17, kSphereA};
  const double rb = 0.24 * (1 + j(0.1));
  m->spheres[1] = {{0.55 + j(0.05), 0.62 + j(0.05), rb}, rb, kSphereB};
  m->cyl = {-0.45 + j(0.05), -0.6 + j(0.05), 0.14, 1.0 + j(0.1)};
  // Palette (two colours per material), jittered per seed.
  const V3 baseA[kMaterials] = {{0.55, 0.36, 0.2},  {0.88, 0.87, 0.84}, {0.75, 0.7, 0.55}, {0.6, 0.72, 0.78},
                                {0.78, 0.62, 0.6},  {0.62, 0.75, 0.6},  {0.85, 0.8, 0.3},  {0.25, 0.5, 0.75},
                                {0.45, 0.28, 0.15}, {0.9, 0.25, 0.2},   {0.2, 0.65, 0.35}, {0.3, 0.3, 0.35},
                                {0.8, 0.8, 0.8}};
  const V3 baseB[kMaterials] = {{0.35, 0.2, 0.1},   {0.88, 0.87, 0.84}, {0.55, 0.5, 0.7},  {0.85, 0.85, 0.7},
                                {0.6, 0.45, 0.35},  {0.9, 0.9, 0.85},   {0.3, 0.55, 0.25}, {0.9, 0.9, 0.9},
                                {0.6, 0.42, 0.25},  {0.95, 0.9, 0.3},   {0.9, 0.9, 0.85},  {0.85, 0.6, 0.2},
                                {0.2, 0.2, 0.6}};
  for (int i = 0; i < kMaterials; ++i) {
    auto jit = [&](V3 c) {
      return V3{std::clamp(c.x * (1 + j(0.12)), 0.02, 1.0), std::clamp(c.y * (1 + j(0.12)), 0.02, 1.0),
                std::clamp(c.z * (1 + j(0.12)), 0.02, 1.0)};
    };
    m->colA[i] = jit(baseA[i]);
    m->colB[i] = jit(baseB[i]);
  }
  m->th0 = rng.uni(0, 2 * kPi);
  m->dir = rng.uni(0, 1) < 0.5 ? -1.0 : 1.0;
  for (double& p : m->ph) p = rng.uni(0, 2 * kPi);
  impl_ = m;
}

Mat4d SyntheticScene::pose_at(double t) const {
  const Impl& m = *impl_;
  const double* ph = m.ph;
  const double th = m.th0 + m.dir * 0.2 * t;
  const double r = 1.6 + 0.1 * std::sin(0.37 * t + ph[0]);
  const double hgt = 1.45 + 0.05 * std::sin(0.53 * t + ph[1]);
  const double w = 2 * kPi;
  Vec3d c(r * std::cos(th), r * std::sin(th), hgt);
  c += 0.004 * Vec3d(std::sin(w * 1.1 * t + ph[2]), std::sin(w * 1.3 * t + ph[3]), std::sin(w * 0.9 * t + ph[4]));
  const Vec3d target(0.25 * std::sin(0.29 * t + ph[5]), 0.25 * std::cos(0.23 * t + ph[6]),
                     0.8 + 0.08 * std::sin(0.41 * t + ph[7]));
  const Vec3d f = (target - c).normalized();
  const Vec3d x = Vec3d(0, 0, -1).cross(f).normalized();
  const Vec3d y = f.cross(x);
  golden::Mat3<double> R_wc;
  R_wc.col(0) = x;
  R_wc.col(1) = y;
  R_wc.col(2) = f;
  const Vec3d wob = 0.005 * Vec3d(std::sin(w * 0.7 * t + ph[8]), std::sin(w * 0.45 * t + ph[9]),
                                  std::sin(w * 0.6 * t + ph[10]));
  R_wc = R_wc * golden::so3_exp<double>(wob);
  Mat4d T = Mat4d::Identity();
  T.block<3, 3>(0, 0) = R_wc.transpose();
  T.block<3, 1>(0, 3) = -R_wc.transpose() * c;
  return T;
}

void SyntheticScene::render(const golden::Camera<double>& cam, golden::Image<float>* rgb,
                            golden::Image<float>* depth) const {
  const Impl& m = *impl_;
  const int W = cam.width, H = cam.height;
  if (rgb) *rgb = golden::Image<float>(W, H, 3);
  if (depth) *depth = golden::Image<float>(W, H, 1);
  const golden::Mat3<double>& R = cam.R;
  const Vec3d cc = cam.center();
  const V3 o{cc.x(), cc.y(), cc.z()};
  // World direction of camera ray (a, b, 1): a·R.row(0) + b·R.row(1) + R.row(2) (= Rᵀ (a, b, 1)).
  const V3 r0{R(0, 0), R(0, 1), R(0, 2)}, r1{R(1, 0), R(1, 1), R(1, 2)}, r2{R(2, 0), R(2, 1), R(2, 2)};
  const double inv_fx = 1.0 / cam.fx, inv_fy = 1.0 / cam.fy;
  auto ray = [&](double px, double py) { return r0 * ((px - cam.cx) * inv_fx) + r1 * ((py - cam.cy) * inv_fy) + r2; };
  if (depth) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        Hit h;
        m.intersect(o, ray(x, y), h);
        // The ray has camera-frame z = 1, so its parameter t is the depth.
        depth->data[size_t(y) * size_t(W) + size_t(x)] = h.mat < 0 ? 0.0f : float(h.t);
      }
  }
  if (!rgb) return;
  const size_t plane = size_t(W) * size_t(H);
  const int k = params_.antialias;
  if (k == 0) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const V3 c = m.shade(o, ray(x, y));
        const size_t pix = size_t(y) * size_t(W) + size_t(x);
        rgb->data[pix] = float(c.x);
        rgb->data[pix + plane] = float(c.y);
        rgb->data[pix + 2 * plane] = float(c.z);
      }
    return;
  }
  // Lattice of rays at pixel coordinates (i/k − 0.5, j/k − 0.5), i = 0..kW, j = 0..kH; a pixel
  // integrates its (k+1)² lattice points with trapezoid weights (1/2 on its border lines).
  const int SW = k * W + 1;
  std::vector<V3> rows(size_t(SW) * size_t(k + 1));  // the k+1 lattice rows of one pixel row
  std::vector<double> wt(size_t(k) + 1, 1.0);
  wt.front() = wt.back() = 0.5;
  const double norm = 1.0 / double(k * k);
  for (int i = 0; i < SW; ++i) rows[size_t(i)] = m.shade(o, ray(double(i) / k - 0.5, -0.5));  // top border
  for (int y = 0; y < H; ++y) {
    // rows[0] holds lattice row y·k (the pixel row's top border); shade rows 1..k.
    for (int j = 1; j <= k; ++j)
      for (int i = 0; i < SW; ++i)
        rows[size_t(j) * SW + size_t(i)] = m.shade(o, ray(double(i) / k - 0.5, y + double(j) / k - 0.5));
    for (int x = 0; x < W; ++x) {
      V3 acc;
      for (int j = 0; j <= k; ++j)
        for (int i = 0; i <= k; ++i) acc = acc + rows[size_t(j) * SW + size_t(x * k + i)] * (wt[size_t(j)] * wt[size_t(i)]);
      const size_t pix = size_t(y) * size_t(W) + size_t(x);
      rgb->data[pix] = float(acc.x * norm);
      rgb->data[pix + plane] = float(acc.y * norm);
      rgb->data[pix + 2 * plane] = float(acc.z * norm);
    }
    std::copy(rows.begin() + std::ptrdiff_t(k) * SW, rows.begin() + std::ptrdiff_t(k + 1) * SW, rows.begin());
  }
}

void SyntheticScene::render_frame(int frame, golden::Image<float>* rgb, golden::Image<float>* depth) const {
  golden::Camera<double> cam = intrinsics().camera<double>();
  cam.set_T_cw(pose(frame));
  render(cam, rgb, depth);
}

Sequence make_synthetic_sequence(const SceneParams& params) {
  check_params(params);
  auto scene = std::make_shared<const SyntheticScene>(params);
  SequenceInfo info;
  info.name = fmt::format("synthetic-seed{}", params.seed);
  info.format = Format::synthetic;
  info.intrinsics = scene->intrinsics();
  info.depth_scale = 1.0;
  info.has_ground_truth = true;
  std::vector<FrameInfo> frames(size_t(params.frames));
  for (int i = 0; i < params.frames; ++i) {
    frames[size_t(i)].timestamp = double(i) / params.fps;
    frames[size_t(i)].T_cw = scene->pose(i);
  }
  Sequence::Loader loader = [scene](const FrameInfo& fi, Frame& f) {
    golden::Camera<double> cam = scene->intrinsics().camera<double>();
    cam.set_T_cw(*fi.T_cw);
    scene->render(cam, &f.rgb, &f.depth);
  };
  return Sequence(std::move(info), std::move(frames), std::move(loader));
}

namespace {
void write_text(const fs::path& file, const std::string& text) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw DatasetError(file.string(), "cannot open for writing");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw DatasetError(file.string(), "error writing file");
}
}  // namespace

void write_scene(const fs::path& dir, Format format, const SceneParams& params) {
  check_params(params);
  if (format != Format::tum && format != Format::replica)
    throw DatasetError(dir.string(), fmt::format("write_scene: format must be tum or replica, not {}", format_name(format)));
  std::error_code ec;
  const fs::path sub_rgb = format == Format::tum ? dir / "rgb" : dir / "results";
  const fs::path sub_depth = format == Format::tum ? dir / "depth" : dir / "results";
  fs::create_directories(sub_rgb, ec);
  if (!ec) fs::create_directories(sub_depth, ec);
  if (ec) throw DatasetError(dir.string(), fmt::format("cannot create folder ({})", ec.message()));
  const SyntheticScene scene(params);
  const Intrinsics in = scene.intrinsics();
  std::string rgb_txt, depth_txt, gt_txt, traj_txt;
  const std::string hdr = fmt::format("# rtgs-vp synthetic scene, seed {}, {} frames, {}x{}\n", params.seed,
                                      params.frames, params.width, params.height);
  rgb_txt = "# color images\n" + hdr + "# timestamp filename\n";
  depth_txt = "# depth maps\n" + hdr + "# timestamp filename\n";
  gt_txt = "# ground truth trajectory\n" + hdr + "# timestamp tx ty tz qx qy qz qw\n";
  const double tum_scale = kTumDepthScale, rep_scale = kReplicaDepthScale;
  for (int i = 0; i < params.frames; ++i) {
    golden::Image<float> rgb, depth;
    const Mat4d T = scene.pose(i);
    golden::Camera<double> cam = in.camera<double>();
    cam.set_T_cw(T);
    scene.render(cam, &rgb, &depth);
    if (format == Format::tum) {
      const std::string ts = fmt::format("{:.6f}", double(i) / params.fps);
      detail::write_image(dir / "rgb" / (ts + ".png"), detail::mat_from_rgb(rgb));
      detail::write_image(dir / "depth" / (ts + ".png"), detail::mat_from_depth(depth, tum_scale));
      rgb_txt += fmt::format("{} rgb/{}.png\n", ts, ts);
      depth_txt += fmt::format("{} depth/{}.png\n", ts, ts);
      const auto v = golden::tum_from_T_cw<double>(T);
      gt_txt += fmt::format("{} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", ts, v[0], v[1], v[2], v[3], v[4],
                            v[5], v[6]);
    } else {
      detail::write_image(dir / "results" / fmt::format("frame{:06d}.jpg", i), detail::mat_from_rgb(rgb),
                          {cv::IMWRITE_JPEG_QUALITY, 95});
      detail::write_image(dir / "results" / fmt::format("depth{:06d}.png", i), detail::mat_from_depth(depth, rep_scale));
      const Mat4d c2w = golden::se3_inverse<double>(T);
      for (int k = 0; k < 16; ++k) traj_txt += fmt::format("{:.12e}{}", c2w(k / 4, k % 4), k == 15 ? "\n" : " ");
    }
  }
  if (format == Format::tum) {
    write_text(dir / "rgb.txt", rgb_txt);
    write_text(dir / "depth.txt", depth_txt);
    write_text(dir / "groundtruth.txt", gt_txt);
  } else {
    write_text(dir / "traj.txt", traj_txt);
  }
  write_text(dir / "intrinsics.txt",
             fmt::format("# rtgs-vp synthetic scene: pinhole intrinsics (no distortion); a custom sequence needs them\n"
                         "# passed explicitly, e.g. --intrinsics {},{},{},{}\n# fx fy cx cy width height\n"
                         "{} {} {} {} {} {}\n",
                         in.fx, in.fy, in.cx, in.cy, in.fx, in.fy, in.cx, in.cy, in.width, in.height));
}

void write_scene(const fs::path& dir, Format format, int frames, int width, int height, uint64_t seed) {
  SceneParams p;
  p.frames = frames;
  p.width = width;
  p.height = height;
  p.seed = seed;
  write_scene(dir, format, p);
}

}  // namespace rtgs::dataset
