// Tests of Step 4 (rendering BP) and Step 5 (preprocessing BP, parameter gradients): finite
// differences in double, bit-exact agreement with a naive transcription, determinism.
#include <catch2/catch.hpp>

#include <cstring>
#include <tuple>

#include "raster_test_util.hpp"

using namespace rtgs::golden;
using namespace rtgs::golden::test;

namespace {

void report(const FdReport& rep, const char* what) {
  INFO(what << ": checked " << rep.checked << ", skipped " << rep.skipped << ", worst rel " << rep.worst_rel
            << " (" << rep.worst << ")");
  for (const auto& f : rep.failures) UNSCOPED_INFO(f);
  CHECK(rep.failed == 0);
  CHECK(rep.checked > 0);
  CHECK(rep.skipped * 10 <= rep.checked);
}

/// FD of the full chain w.r.t. every raw parameter of every Gaussian.
FdReport fd_raw_params(const Scene<double>& sc, const RasterSettings& s, const LossWeights& w) {
  const FullGrads an = analytic(sc.map, sc.cam, s, w);
  Signature base;
  eval_loss(sc.map, sc.cam, s, w, &base);
  FdReport rep;
  for (ParamGroup grp : kAllGroups) {
    const size_t st = size_t(sc.map.stride(grp));
    for (size_t i = 0; i < sc.map.size(); ++i)
      for (size_t k = 0; k < st; ++k) {
        const size_t idx = i * st + k;
        const double x0 = sc.map.group(grp)[idx];
        GaussianMap<double> m = sc.map;
        auto eval = [&](double x, Signature* sg) {
          m.group(grp)[idx] = x;
          return eval_loss(m, sc.cam, s, w, sg);
        };
        double fd;
        if (!central_diff(eval, x0, fd_step(x0), base, fd)) { ++rep.skipped; continue; }
        fd_record(rep, std::string(group_name(grp)) + "[" + std::to_string(i) + "," + std::to_string(k) + "]", fd,
                  an.g3.grads.group(grp)[idx]);
      }
  }
  return rep;
}

}  // namespace

TEST_CASE("raster backward: finite differences of the 2D intermediates", "[golden][raster][fd]") {
  for (uint64_t seed : {1u, 2u, 3u}) {
    for (bool use_opa : {false, true}) {
      SceneOptions so;
      so.n = 15;
      const Scene<double> sc = make_scene(seed, so);
      const RasterSettings s = exact_settings();
      const LossWeights w = make_weights(seed, so.width, so.height, use_opa);
      const RenderResult<double> r = render(sc.map, sc.cam, s);
      const Grad2D<double> g2 = backward(r.proj, r.bins, r.fwd, sc.cam, w.wc, w.wd, s, use_opa ? &w.wo : nullptr);
      const Signature base = signature_of(r.proj, r.bins, s);
      FdReport rep;
      struct Field {
        const char* name;
        std::vector<double> Projected<double>::*arr;
        int stride, comp;
        const std::vector<double> Grad2D<double>::*grad;
        double factor;  // analytic multiplier (B: stored half convention)
      };
      const Field fields[] = {
          {"u", &Projected<double>::mean2d, 2, 0, &Grad2D<double>::mean2d, 1},
          {"v", &Projected<double>::mean2d, 2, 1, &Grad2D<double>::mean2d, 1},
          {"A", &Projected<double>::conic, 3, 0, &Grad2D<double>::conic, 1},
          {"B", &Projected<double>::conic, 3, 1, &Grad2D<double>::conic, 2},
          {"C", &Projected<double>::conic, 3, 2, &Grad2D<double>::conic, 1},
          {"o", &Projected<double>::opacity, 1, 0, &Grad2D<double>::opacity, 1},
          {"r", &Projected<double>::rgb, 3, 0, &Grad2D<double>::rgb, 1},
          {"g", &Projected<double>::rgb, 3, 1, &Grad2D<double>::rgb, 1},
          {"b", &Projected<double>::rgb, 3, 2, &Grad2D<double>::rgb, 1},
          {"depth", &Projected<double>::depth, 1, 0, &Grad2D<double>::depth, 1},
      };
      for (size_t i = 0; i < r.proj.size(); ++i) {
        if (!r.proj.visible(i)) continue;
        for (const Field& f : fields) {
          const size_t idx = i * size_t(f.stride) + size_t(f.comp);
          Projected<double> p = r.proj;
          const double x0 = (p.*f.arr)[idx];
          auto eval = [&](double x, Signature* sg) {
            (p.*f.arr)[idx] = x;
            const ForwardResult<double> fw = forward(p, r.bins, sc.cam, s);
            if (sg) *sg = signature_of(p, r.bins, s);
            return loss_of(fw, w);
          };
          double fd;
          if (!central_diff(eval, x0, fd_step(x0), base, fd)) { ++rep.skipped; continue; }
          fd_record(rep, std::string(f.name) + "[" + std::to_string(i) + "]", fd, f.factor * (g2.*f.grad)[idx]);
        }
      }
      report(rep, use_opa ? "2D intermediates (with opacity-image loss)" : "2D intermediates");
    }
  }
}

TEST_CASE("raster backward: finite differences of raw parameters, anisotropic, SH degree 0..3",
          "[golden][raster][fd]") {
  for (int deg = 0; deg <= 3; ++deg) {
    SceneOptions so;
    so.n = 10;
    so.sh_degree = deg;
    so.n_clamped_fov = 2;
    so.n_clamped_rgb = 1;
    const Scene<double> sc = make_scene(100 + uint64_t(deg), so);
    const LossWeights w = make_weights(100 + uint64_t(deg), so.width, so.height);
    const FdReport rep = fd_raw_params(sc, exact_settings(), w);
    report(rep, ("raw params, degree " + std::to_string(deg)).c_str());
  }
}

TEST_CASE("raster backward: finite differences of raw parameters, isotropic", "[golden][raster][fd]") {
  for (int deg : {0, 2}) {
    SceneOptions so;
    so.n = 12;
    so.sh_degree = deg;
    so.isotropic = true;
    so.n_clamped_fov = 1;
    const Scene<double> sc = make_scene(200 + uint64_t(deg), so);
    const LossWeights w = make_weights(200 + uint64_t(deg), so.width, so.height, true);
    const FdReport rep = fd_raw_params(sc, exact_settings(), w);
    report(rep, "raw params, isotropic");
  }
}

TEST_CASE("raster backward: alpha cap gradient, exact vs parity", "[golden][raster][fd]") {
  SceneOptions so;
  so.n = 8;
  so.o_min = 0.993;
  so.o_max = 0.999;
  so.sigma_px_min = 4;
  so.sigma_px_max = 8;
  const Scene<double> sc = make_scene(300, so);
  const LossWeights w = make_weights(300, so.width, so.height);
  const RasterSettings exact = exact_settings();
  RasterSettings parity = exact;
  parity.parity_alpha_cap_grad = true;

  const RenderResult<double> r = render(sc.map, sc.cam, exact);
  const NaiveForward<double> nf = naive_forward(r.proj, r.bins, exact);
  uint32_t capped = 0;
  for (uint32_t c : nf.capped) capped += c;
  REQUIRE(capped > 0);  // the scene really exercises the cap

  const FdReport rep = fd_raw_params(sc, exact, w);
  report(rep, "raw params under the 0.99 cap (exact)");

  // Parity (straight-through) differs exactly in the opacity / geometry gradients.
  const Grad2D<double> ge = backward(r.proj, r.bins, r.fwd, sc.cam, w.wc, w.wd, exact);
  const Grad2D<double> gp = backward(r.proj, r.bins, r.fwd, sc.cam, w.wc, w.wd, parity);
  CHECK(ge.rgb == gp.rgb);
  CHECK(ge.depth == gp.depth);
  CHECK(ge.opacity != gp.opacity);
  CHECK(ge.mean2d != gp.mean2d);
}

TEST_CASE("raster backward: bit-identical to the naive transcription (float)", "[golden][raster]") {
  for (uint64_t seed : {7u, 8u}) {
    SceneOptions so;
    so.width = 150;
    so.height = 110;  // partial tiles and subtiles at the border
    so.fx = 140;
    so.fy = 135;
    so.n = 900;
    so.o_min = 0.05;
    so.o_max = 0.999;
    so.sigma_px_min = 0.3;
    so.sigma_px_max = 25;
    so.fov_fill = 1.3;
    so.n_clamped_fov = 10;
    const Scene<double> sd = make_scene(seed, so);
    const GaussianMap<float> map = sd.map.cast<float>();
    const Camera<float> cam = sd.cam.cast<float>();
    RasterSettings s = exact_settings();
    s.parity_alpha_cap_grad = seed == 8;
    if (seed == 8) s.bg[0] = s.bg[1] = s.bg[2] = 0.0;  // black background (the kernels skip its term)
    const LossWeights wd = make_weights(seed, so.width, so.height, true);
    Image<float> wc(so.width, so.height, 3), wdep(so.width, so.height, 1), wo(so.width, so.height, 1);
    for (size_t i = 0; i < wc.data.size(); ++i) wc.data[i] = float(wd.wc.data[i]);
    for (size_t i = 0; i < wdep.data.size(); ++i) wdep.data[i] = float(wd.wd.data[i]);
    for (size_t i = 0; i < wo.data.size(); ++i) wo.data[i] = float(wd.wo.data[i]);

    for (const std::string& isa : raster_available_kernel_isas()) {
      // Every kernel build the CPU runs (AVX-512, AVX2, baseline) must agree with the transcription.
      REQUIRE(raster_limit_kernel_isa(isa));
      INFO("kernels: " << raster_kernel_isa());
      const RenderResult<float> r = render(map, cam, s);
      REQUIRE(r.fwd.total_blended() > 0);
      const Grad2D<float> g = backward(r.proj, r.bins, r.fwd, cam, wc, wdep, s, &wo);
      const Grad2D<float> gn = naive_backward(r.proj, r.bins, r.fwd, wc, &wdep, &wo, s);
      const auto same = [](const std::vector<float>& a, const std::vector<float>& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
      };
      CHECK(same(g.mean2d, gn.mean2d));
      CHECK(same(g.conic, gn.conic));
      CHECK(same(g.opacity, gn.opacity));
      CHECK(same(g.rgb, gn.rgb));
      CHECK(same(g.depth, gn.depth));
      // Without the optional depth / opacity gradients as well.
      const Grad2D<float> g0 = backward(r.proj, r.bins, r.fwd, cam, wc, Image<float>(), s);
      const Grad2D<float> gn0 = naive_backward<float>(r.proj, r.bins, r.fwd, wc, nullptr, nullptr, s);
      CHECK(same(g0.mean2d, gn0.mean2d));
      CHECK(same(g0.opacity, gn0.opacity));
      CHECK(same(g0.depth, gn0.depth));
    }
    raster_limit_kernel_isa("auto");
  }
}

TEST_CASE("raster forward/backward: other tile / subtile sizes equal the naive transcription", "[golden][raster]") {
  SceneOptions so;
  so.width = 101;
  so.height = 67;
  so.n = 400;
  so.fx = 95;
  so.fy = 95;
  so.o_max = 0.995;
  so.sigma_px_max = 14;
  const Scene<double> sd = make_scene(77, so);
  const GaussianMap<float> map = sd.map.cast<float>();
  const Camera<float> cam = sd.cam.cast<float>();
  Image<float> wc(so.width, so.height, 3), wdep(so.width, so.height, 1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  for (auto& v : wc.data) v = U(rng);
  for (auto& v : wdep.data) v = U(rng);
  for (auto ts : {std::pair<int, int>{16, 8}, {16, 16}, {32, 8}, {8, 2}, {12, 3}}) {
    RasterSettings s = exact_settings();
    s.tile = ts.first;
    s.subtile = ts.second;
    INFO("tile " << s.tile << " subtile " << s.subtile);
    const RenderResult<float> r = render(map, cam, s);
    const NaiveForward<float> nf = naive_forward(r.proj, r.bins, s);
    CHECK(r.fwd.color.data == nf.color);
    CHECK(r.fwd.visited == nf.visited);
    CHECK(r.fwd.n_touched == nf.n_touched);
    const Grad2D<float> g = backward(r.proj, r.bins, r.fwd, cam, wc, wdep, s);
    const Grad2D<float> gn = naive_backward<float>(r.proj, r.bins, r.fwd, wc, &wdep, nullptr, s);
    CHECK(g.mean2d == gn.mean2d);
    CHECK(g.conic == gn.conic);
    CHECK(g.opacity == gn.opacity);
    CHECK(g.rgb == gn.rgb);
    CHECK(g.depth == gn.depth);
  }
}

TEST_CASE("raster backward: double-precision kernels equal the naive transcription", "[golden][raster]") {
  SceneOptions so;
  so.width = 70;
  so.height = 50;
  so.n = 120;
  so.o_max = 0.999;
  so.n_clamped_fov = 3;
  const Scene<double> sc = make_scene(9, so);
  const RasterSettings s = exact_settings();
  const LossWeights w = make_weights(9, so.width, so.height, true);
  for (const std::string& isa : raster_available_kernel_isas()) {
    REQUIRE(raster_limit_kernel_isa(isa));
    INFO("kernels: " << raster_kernel_isa());
    const RenderResult<double> r = render(sc.map, sc.cam, s);
    const NaiveForward<double> nf = naive_forward(r.proj, r.bins, s);
    CHECK(r.fwd.color.data == nf.color);
    CHECK(r.fwd.n_contrib == nf.n_contrib);
    const Grad2D<double> g = backward(r.proj, r.bins, r.fwd, sc.cam, w.wc, w.wd, s, &w.wo);
    const Grad2D<double> gn = naive_backward(r.proj, r.bins, r.fwd, w.wc, &w.wd, &w.wo, s);
    CHECK(g.mean2d == gn.mean2d);
    CHECK(g.conic == gn.conic);
    CHECK(g.opacity == gn.opacity);
    CHECK(g.rgb == gn.rgb);
    CHECK(g.depth == gn.depth);
  }
  raster_limit_kernel_isa("auto");
}

TEST_CASE("raster backward: tile and subtile entry points compose to the whole-image result",
          "[golden][raster]") {
  SceneOptions so;
  so.width = 100;
  so.height = 70;
  so.n = 300;
  so.fx = 90;
  so.fy = 90;
  const Scene<double> sd = make_scene(21, so);
  const GaussianMap<float> map = sd.map.cast<float>();
  const Camera<float> cam = sd.cam.cast<float>();
  const RasterSettings s = exact_settings();
  const RenderResult<float> r = render(map, cam, s);
  Image<float> wc(so.width, so.height, 3, 0.25f), wdep(so.width, so.height, 1, -0.5f);
  const Grad2D<float> ref = backward(r.proj, r.bins, r.fwd, cam, wc, wdep, s);

  // Platform-style: per tile, zeroed entry buffer, subtiles one by one, commit in tile order.
  PixelGradView<float> view;
  for (int ch = 0; ch < 3; ++ch) view.color[ch] = wc.plane(ch);
  view.depth = wdep.plane(0);
  Grad2D<float> g;
  g.resize(map.size());
  TileWork<float> w;
  std::vector<EntryGrad<float>> acc;
  for (int t = 0; t < r.bins.num_tiles(); ++t) {
    load_tile(r.proj, r.bins, t, s, w);
    acc.assign(w.count, EntryGrad<float>{});
    for (int st = 0; st < s.subtiles_per_tile(); ++st) backward_subtile(w, st, r.fwd, view, s, acc.data());
    commit_tile_grads(w, acc.data(), g);
  }
  CHECK(g.mean2d == ref.mean2d);
  CHECK(g.conic == ref.conic);
  CHECK(g.opacity == ref.opacity);
  CHECK(g.rgb == ref.rgb);
  CHECK(g.depth == ref.depth);
}

TEST_CASE("raster forward/backward: *_into reuse buffers and equal the by-value results", "[golden][raster]") {
  SceneOptions so;
  so.width = 90;
  so.height = 60;
  so.n = 200;
  ForwardResult<float> f;
  Grad2D<float> g;
  for (uint64_t seed : {61u, 62u}) {  // the second pass reuses the first pass's buffers
    const Scene<double> sd = make_scene(seed, so);
    const GaussianMap<float> map = sd.map.cast<float>();
    const Camera<float> cam = sd.cam.cast<float>();
    const RasterSettings s = exact_settings();
    const RenderResult<float> r = render(map, cam, s);
    Image<float> wc(so.width, so.height, 3, 0.5f), wd(so.width, so.height, 1, 0.25f);
    forward_into(r.proj, r.bins, cam, s, f);
    CHECK(f.color.data == r.fwd.color.data);
    CHECK(f.n_contrib == r.fwd.n_contrib);
    CHECK(f.n_touched == r.fwd.n_touched);
    backward_into(r.proj, r.bins, f, cam, wc, wd, s, g);
    const Grad2D<float> ref = backward(r.proj, r.bins, r.fwd, cam, wc, wd, s);
    CHECK(g.mean2d == ref.mean2d);
    CHECK(g.conic == ref.conic);
    CHECK(g.rgb == ref.rgb);
  }
}

TEST_CASE("raster backward: results are bit-identical for 1 and 2 threads", "[golden][raster]") {
  SceneOptions so;
  so.width = 200;
  so.height = 150;
  so.fx = 180;
  so.fy = 180;
  so.n = 3000;
  so.sh_degree = 1;
  so.o_min = 0.1;
  so.o_max = 0.99;
  so.sigma_px_min = 0.5;
  so.sigma_px_max = 12;
  const Scene<double> sd = make_scene(42, so);
  const GaussianMap<float> map = sd.map.cast<float>();
  const Camera<float> cam = sd.cam.cast<float>();
  Image<float> wc(so.width, so.height, 3), wdep(so.width, so.height, 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  for (auto& v : wc.data) v = U(rng);
  for (auto& v : wdep.data) v = U(rng);

  auto run = [&](int threads) {
    RasterSettings s = exact_settings();
    s.threads = threads;
    RenderResult<float> r = render(map, cam, s);
    Grad2D<float> g2 = backward(r.proj, r.bins, r.fwd, cam, wc, wdep, s);
    PreprocessGrads<float> g3 = preprocess_backward(map, cam, r.proj, g2, s, true, true, true);
    return std::make_tuple(std::move(r), std::move(g2), std::move(g3));
  };
  const auto a = run(1);
  const auto b = run(2);
  const auto& ra = std::get<0>(a);
  const auto& rb = std::get<0>(b);
  CHECK(ra.proj.mean2d == rb.proj.mean2d);
  CHECK(ra.proj.conic == rb.proj.conic);
  CHECK(ra.bins.gaussian == rb.bins.gaussian);
  CHECK(ra.fwd.color.data == rb.fwd.color.data);
  CHECK(ra.fwd.depth.data == rb.fwd.depth.data);
  CHECK(ra.fwd.n_touched == rb.fwd.n_touched);
  const auto& ga = std::get<1>(a);
  const auto& gb = std::get<1>(b);
  CHECK(std::memcmp(ga.mean2d.data(), gb.mean2d.data(), ga.mean2d.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(ga.conic.data(), gb.conic.data(), ga.conic.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(ga.opacity.data(), gb.opacity.data(), ga.opacity.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(ga.rgb.data(), gb.rgb.data(), ga.rgb.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(ga.depth.data(), gb.depth.data(), ga.depth.size() * sizeof(float)) == 0);
  const auto& pa = std::get<2>(a);
  const auto& pb = std::get<2>(b);
  for (ParamGroup grp : kAllGroups) CHECK(pa.grads.group(grp) == pb.grads.group(grp));
  CHECK(std::memcmp(pa.pose.data(), pb.pose.data(), 6 * sizeof(float)) == 0);
  CHECK(pa.mean3d_grad_norm == pb.mean3d_grad_norm);
  CHECK(pa.cov3d_grad_norm == pb.cov3d_grad_norm);
}

TEST_CASE("raster backward: only visible Gaussians get gradients, NDC helper", "[golden][raster]") {
  SceneOptions so;
  so.n = 10;
  Scene<double> sc = make_scene(55, so);
  // Gaussian 0 behind the near plane, Gaussian 1 masked out.
  const Vec3<double> pc(0.0, 0.0, 0.1);
  const Vec3<double> pw = sc.cam.R.transpose() * (pc - sc.cam.t);
  for (int k = 0; k < 3; ++k) sc.map.xyz[k] = pw[k];
  std::vector<uint8_t> mask(sc.map.size(), 1);
  mask[1] = 0;
  const RasterSettings s = exact_settings();
  const LossWeights w = make_weights(55, so.width, so.height);
  const RenderResult<double> r = render(sc.map, sc.cam, s, mask.data());
  CHECK(r.proj.radius[0] == 0);
  CHECK(r.proj.radius[1] == 0);
  const Grad2D<double> g2 = backward(r.proj, r.bins, r.fwd, sc.cam, w.wc, w.wd, s);
  const PreprocessGrads<double> g3 = preprocess_backward(sc.map, sc.cam, r.proj, g2, s, true, true, true);
  for (size_t i : {size_t(0), size_t(1)}) {
    for (ParamGroup grp : kAllGroups) {
      const size_t st = size_t(sc.map.stride(grp));
      for (size_t k = 0; k < st; ++k) CHECK(g3.grads.group(grp)[i * st + k] == 0.0);
    }
    CHECK(g3.pose_per_gaussian[i] == Vec6<double>::Zero());
    CHECK(g3.mean3d_grad_norm[i] == 0.0);
  }
  // Pose total = ascending-index sum of the per-Gaussian contributions.
  Vec6<double> sum = Vec6<double>::Zero();
  for (const auto& v : g3.pose_per_gaussian) sum += v;
  CHECK(sum == g3.pose);
  // Importance norms are the norms of the reported 3D gradients.
  for (size_t i = 2; i < sc.map.size(); ++i) {
    const Vec3<double> m(g3.dL_dmean3d[3 * i], g3.dL_dmean3d[3 * i + 1], g3.dL_dmean3d[3 * i + 2]);
    CHECK(g3.mean3d_grad_norm[i] == Approx(m.norm()));
    for (int k = 0; k < 3; ++k) CHECK(g3.dL_dmean3d[3 * i + size_t(k)] == g3.grads.xyz[3 * i + size_t(k)]);
  }
  const Vec2<double> ndc = g2.mean2d_ndc(3, so.width, so.height);
  CHECK(ndc.x() == g2.mean2d[6] * 0.5 * so.width);
  CHECK(ndc.y() == g2.mean2d[7] * 0.5 * so.height);
}

TEST_CASE("raster backward: extended finite-difference sweep", "[golden][raster][fd][slow]") {
  for (uint64_t seed = 1000; seed < 1012; ++seed) {
    SceneOptions so;
    so.n = 16;
    so.sh_degree = int(seed % 4);
    so.isotropic = (seed % 3) == 0;
    so.n_clamped_fov = 2;
    so.n_clamped_rgb = 1;
    const Scene<double> sc = make_scene(seed, so);
    const LossWeights w = make_weights(seed, so.width, so.height, seed % 2 == 0);
    const FdReport rep = fd_raw_params(sc, exact_settings(), w);
    report(rep, ("extended sweep, seed " + std::to_string(seed)).c_str());
  }
}

namespace {
// Every output of two Step 5 runs is the same bit for bit.
template <class S> void check_same_step5(const PreprocessGrads<S>& a, const PreprocessGrads<S>& b) {
  for (auto grp : kAllGroups) CHECK(a.grads.group(grp) == b.grads.group(grp));
  CHECK(a.pose == b.pose);
  CHECK(a.pose_per_gaussian == b.pose_per_gaussian);
  CHECK(a.dL_dmean3d == b.dL_dmean3d);
  CHECK(a.dL_dcov3d == b.dL_dcov3d);
  CHECK(a.mean3d_grad_norm == b.mean3d_grad_norm);
  CHECK(a.cov3d_grad_norm == b.cov3d_grad_norm);
}
}  // namespace

TEST_CASE("preprocess_intermediates / preprocess_backward_recompute: Step 5's inputs and gradients bit-identical to preprocess()'s", "[golden][raster]") {
  for (int deg : {0, 1, 3}) {
    SceneOptions so;
    so.width = 90;
    so.height = 70;
    so.n = 300;
    so.sh_degree = deg;
    so.n_clamped_fov = 5;
    const Scene<double> sd = make_scene(40 + uint64_t(deg), so);
    GaussianMap<float> map = sd.map.cast<float>();
    for (size_t i = 0; i < map.size(); i += 7) map.f_dc[3 * i + i % 3] = -4.f;  // clamped colours
    const Camera<float> cam = sd.cam.cast<float>();
    RasterSettings s = exact_settings();
    std::vector<uint8_t> mask(map.size());
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = i % 5 != 0;
    const Projected<float> full = preprocess(map, cam, s, mask.data());
    REQUIRE(full.num_visible() > 0);
    const Projected<float> lite = preprocess_intermediates(map, cam, s, full.radius);
    INFO("sh degree " << deg);
    CHECK(lite.sh_degree == full.sh_degree);
    CHECK(lite.radius == full.radius);
    CHECK(lite.opacity == full.opacity);
    CHECK(lite.cov3d == full.cov3d);
    CHECK(lite.clamped == full.clamped);
    // And Step 5 gives the same gradients from either.
    Grad2D<float> g2;
    g2.resize(map.size());
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(-1.f, 1.f);
    for (auto* v : {&g2.mean2d, &g2.conic, &g2.opacity, &g2.rgb, &g2.depth})
      for (auto& x : *v) x = U(rng);
    check_same_step5(preprocess_backward(map, cam, full, g2, s, true, true, true),
                     preprocess_backward(map, cam, lite, g2, s, true, true, true));
    // The Preprocessing Engines' fused pass (intermediates recomputed inside Step 5) too, with
    // every output switch; some colours are clamped, so the recomputed clamp flags matter.
    size_t n_clamped = 0;
    for (uint8_t c : full.clamped) n_clamped += c;
    CHECK(n_clamped > 0);
    for (int flags = 1; flags < 8; ++flags) {
      const bool wp = flags & 1, wpose = flags & 2, wpg = flags & 4;
      INFO("flags " << flags);
      check_same_step5(preprocess_backward_recompute(map, cam, full.radius, g2, s, wp, wpose, wpg),
                       preprocess_backward(map, cam, full, g2, s, wp, wpose, wpg));
    }
    CHECK_THROWS_AS(preprocess_backward_recompute(map, cam, std::vector<int32_t>(3, 1), g2, s, true, true),
                    std::invalid_argument);
    // double, with the settings capping the SH degree below the map's.
    RasterSettings sd_s = s;
    if (deg == 3) sd_s.sh_degree = 1;
    GaussianMap<double> md = sd.map;
    for (size_t i = 0; i < md.size(); i += 7) md.f_dc[3 * i + i % 3] = -4.0;
    const Projected<double> fd = preprocess(md, sd.cam, sd_s, mask.data());
    Grad2D<double> gd;
    gd.resize(md.size());
    for (size_t k = 0; k < g2.mean2d.size(); ++k) gd.mean2d[k] = g2.mean2d[k];
    for (size_t k = 0; k < g2.conic.size(); ++k) gd.conic[k] = g2.conic[k];
    for (size_t k = 0; k < g2.rgb.size(); ++k) gd.rgb[k] = g2.rgb[k];
    for (size_t k = 0; k < g2.opacity.size(); ++k) gd.opacity[k] = g2.opacity[k];
    for (size_t k = 0; k < g2.depth.size(); ++k) gd.depth[k] = g2.depth[k];
    check_same_step5(preprocess_backward_recompute(md, sd.cam, fd.radius, gd, sd_s, true, true, true),
                     preprocess_backward(md, sd.cam, fd, gd, sd_s, true, true, true));
  }
}
