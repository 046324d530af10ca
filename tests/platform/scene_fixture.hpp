// Small deterministic scenes for platform tests: a textured wall of Gaussians in front of an
// identity camera, its golden render as the observation, and helpers that place the map,
// observation and pose blocks in the SoC's DRAM.
#pragma once

#include <cmath>
#include <random>

#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/se3.hpp"

namespace rtgs_test {

inline rtgs::golden::GaussianMap<float> wall_scene(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  rtgs::golden::GaussianMap<float> m;
  m.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    m.xyz[3 * i] = -1.2f + 2.4f * u(rng);
    m.xyz[3 * i + 1] = -0.9f + 1.8f * u(rng);
    m.xyz[3 * i + 2] = 2.5f + 0.5f * u(rng);
    for (int c = 0; c < 3; ++c) m.f_dc[3 * i + c] = float((u(rng) - 0.5) / rtgs::golden::kSH_C0);
    m.opacity[i] = 1.5f;
    for (int c = 0; c < 3; ++c) m.scaling[3 * i + c] = std::log(0.04f + 0.03f * u(rng));
    m.rotation[4 * i] = 1.f;
  }
  return m;
}

inline rtgs::golden::Camera<float> small_camera(int w = 96, int h = 72) {
  rtgs::golden::Camera<float> c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.94f * float(w);
  c.cx = 0.5f * float(w) - 0.5f;
  c.cy = 0.5f * float(h) - 0.5f;
  return c;
}

}  // namespace rtgs_test
