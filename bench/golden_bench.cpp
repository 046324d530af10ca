// Benchmark of the golden rasterizer: Step 1 preprocessing, Step 2 sorting, Step 3 rendering,
// Step 4 rendering BP, Step 5 preprocessing BP at 640x480 with 50k / 200k random Gaussians.
//
//   rtgs_golden_bench --benchmark_filter=ForwardBackward --benchmark_min_time=1
//
// Kernel ISA (avx512, avx2 or baseline) is printed in the context; RTGS_GOLDEN_ISA=avx2 (or
// baseline) limits it, RTGS_GOLDEN_BASELINE=1 forces the baseline kernels.
//
// Args: {number of Gaussians, threads}. Counter `fragments` = per-pixel entries visited by the
// forward pass (GD's `contributor` counter, incl. skipped ones) per second; `frag_per_px` =
// average of that counter per pixel; `isect` = tile-Gaussian intersections.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/golden/se3.hpp"

using namespace rtgs::golden;

namespace {

struct BenchScene {
  GaussianMap<float> map;
  Camera<float> cam;
  Image<float> dL_dcolor, dL_ddepth;
};

/// TUM-like camera; Gaussians uniformly in the frustum at 0.8-5 m, log-normal sizes around
/// 2 cm (3-4 px at 3 m), anisotropic, random orientation, opacity 0.3-0.95 (a SLAM map after
/// opacity pruning).
const BenchScene& scene(int n) {
  static std::map<int, std::unique_ptr<BenchScene>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<BenchScene>();
  BenchScene& b = *slot;
  Camera<float>& cam = b.cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 525.f;
  cam.fy = 525.f;
  cam.cx = 319.5f;
  cam.cy = 239.5f;
  cam.R = so3_exp<float>(Vec3<float>(0.05f, -0.1f, 0.02f));
  cam.t = Vec3<float>(0.1f, -0.2f, 0.3f);
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  GaussianMap<float>& m = b.map;
  m.sh_degree = 0;
  m.resize(size_t(n));
  const double tx = 0.5 * 640 / 525.0 * 1.1, ty = 0.5 * 480 / 525.0 * 1.1;
  for (size_t i = 0; i < size_t(n); ++i) {
    const double z = 0.8 + 4.2 * U(rng);
    const Vec3<double> pc((2 * U(rng) - 1) * tx * z, (2 * U(rng) - 1) * ty * z, z);
    const Vec3<double> pw = cam.R.cast<double>().transpose() * (pc - cam.t.cast<double>());
    for (int k = 0; k < 3; ++k) m.xyz[3 * i + size_t(k)] = float(pw[k]);
    const double s = std::exp(std::log(0.02) + 0.5 * N(rng));
    for (int k = 0; k < 3; ++k) m.scaling[3 * i + size_t(k)] = float(std::log(s * (0.5 + U(rng))));
    Vec4<double> q(N(rng), N(rng), N(rng), N(rng));
    q.normalize();
    for (int k = 0; k < 4; ++k) m.rotation[4 * i + size_t(k)] = float(q[k]);
    m.opacity[i] = float(inverse_sigmoid(0.3 + 0.65 * U(rng)));
    for (int ch = 0; ch < 3; ++ch) m.f_dc[3 * i + size_t(ch)] = float((U(rng) - 0.5) / kSH_C0);
  }
  b.dL_dcolor = Image<float>(640, 480, 3);
  b.dL_ddepth = Image<float>(640, 480, 1);
  for (auto& v : b.dL_dcolor.data) v = float(2 * U(rng) - 1) * 1e-5f;
  for (auto& v : b.dL_ddepth.data) v = float(2 * U(rng) - 1) * 1e-6f;
  return b;
}

RasterSettings settings_for(const benchmark::State& st) {
  RasterSettings s;
  s.threads = int(st.range(1));
  return s;
}

void counters(benchmark::State& st, const RenderResult<float>& r) {
  const double frags = double(r.fwd.total_visited());
  st.counters["fragments"] = benchmark::Counter(frags, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["frag_per_px"] = frags / double(r.fwd.visited.size());
  st.counters["blend_per_px"] = double(r.fwd.total_blended()) / double(r.fwd.visited.size());
  st.counters["isect"] = double(r.bins.num_intersections());
}

void BM_Preprocess(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  for (auto _ : st) benchmark::DoNotOptimize(preprocess(b.map, b.cam, s));
}

void BM_Bin(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const Projected<float> p = preprocess(b.map, b.cam, s);
  for (auto _ : st) benchmark::DoNotOptimize(bin(p, b.cam, s));
  st.counters["isect"] = double(p.num_intersections());
}

void BM_Forward(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  for (auto _ : st) benchmark::DoNotOptimize(forward(r.proj, r.bins, b.cam, s));
  counters(st, r);
}

void BM_Backward(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  for (auto _ : st) benchmark::DoNotOptimize(backward(r.proj, r.bins, r.fwd, b.cam, b.dL_dcolor, b.dL_ddepth, s));
  counters(st, r);
}

void BM_PreprocessBackward(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  const Grad2D<float> g2 = backward(r.proj, r.bins, r.fwd, b.cam, b.dL_dcolor, b.dL_ddepth, s);
  for (auto _ : st) benchmark::DoNotOptimize(preprocess_backward(b.map, b.cam, r.proj, g2, s, true, true));
}

/// Step 5 as the Preprocessing Engines run it in tracking (pose gradient + per-Gaussian
/// gradients): the intermediates recomputed in a pass of their own, then Step 5 ...
void BM_PeStep5Separate(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  const Grad2D<float> g2 = backward(r.proj, r.bins, r.fwd, b.cam, b.dL_dcolor, b.dL_ddepth, s);
  for (auto _ : st) {
    const Projected<float> p = preprocess_intermediates(b.map, b.cam, s, r.proj.radius);
    benchmark::DoNotOptimize(preprocess_backward(b.map, b.cam, p, g2, s, false, true, true));
  }
}
/// ... and recomputed inside Step 5's pass (what the platform runs).
void BM_PeStep5Fused(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  const Grad2D<float> g2 = backward(r.proj, r.bins, r.fwd, b.cam, b.dL_dcolor, b.dL_ddepth, s);
  for (auto _ : st)
    benchmark::DoNotOptimize(preprocess_backward_recompute(b.map, b.cam, r.proj.radius, g2, s, false, true, true));
}

/// The target figure: Step 3 + Step 4 (forward + backward) on a prepared sorted list.
void BM_ForwardBackward(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  for (auto _ : st) {
    const ForwardResult<float> f = forward(r.proj, r.bins, b.cam, s);
    benchmark::DoNotOptimize(backward(r.proj, r.bins, f, b.cam, b.dL_dcolor, b.dL_ddepth, s));
  }
  counters(st, r);
}

/// Same, reusing the output buffers across iterations (what an iterative tracking loop does).
void BM_ForwardBackwardReuse(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  const RenderResult<float> r = render(b.map, b.cam, s);
  ForwardResult<float> f;
  Grad2D<float> g;
  for (auto _ : st) {
    forward_into(r.proj, r.bins, b.cam, s, f);
    backward_into(r.proj, r.bins, f, b.cam, b.dL_dcolor, b.dL_ddepth, s, g);
    benchmark::DoNotOptimize(g.mean2d.data());
  }
  counters(st, r);
}

/// One full iteration: Steps 1-5 (preprocess, bin, forward, backward, preprocess BP + pose).
void BM_FullIteration(benchmark::State& st) {
  const BenchScene& b = scene(int(st.range(0)));
  const RasterSettings s = settings_for(st);
  RenderResult<float> last;
  for (auto _ : st) {
    RenderResult<float> r = render(b.map, b.cam, s);
    const Grad2D<float> g2 = backward(r.proj, r.bins, r.fwd, b.cam, b.dL_dcolor, b.dL_ddepth, s);
    benchmark::DoNotOptimize(preprocess_backward(b.map, b.cam, r.proj, g2, s, true, true));
    last = std::move(r);
  }
  counters(st, last);
}

void args(benchmark::internal::Benchmark* b) {
  for (int n : {50000, 200000})
    for (int t : {1, 2}) b->Args({n, t});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_Preprocess)->Apply(args);
BENCHMARK(BM_Bin)->Apply(args);
BENCHMARK(BM_Forward)->Apply(args);
BENCHMARK(BM_Backward)->Apply(args);
BENCHMARK(BM_PreprocessBackward)->Apply(args);
BENCHMARK(BM_PeStep5Separate)->Apply(args);
BENCHMARK(BM_PeStep5Fused)->Apply(args);
BENCHMARK(BM_ForwardBackward)->Apply(args);
BENCHMARK(BM_ForwardBackwardReuse)->Apply(args);
BENCHMARK(BM_FullIteration)->Apply(args);

int main(int argc, char** argv) {
  const char* env = std::getenv("RTGS_GOLDEN_BASELINE");
  if (env && *env && *env != '0') raster_force_baseline_kernels(true);
  if (const char* isa = std::getenv("RTGS_GOLDEN_ISA"); isa && !raster_limit_kernel_isa(isa)) {
    std::fprintf(stderr, "RTGS_GOLDEN_ISA=%s: expected baseline, avx2, avx512 or auto\n", isa);
    return 2;
  }
  benchmark::AddCustomContext("raster_kernels", raster_kernel_isa());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
