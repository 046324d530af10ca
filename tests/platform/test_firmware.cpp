// SM stand-in firmware kernels: real data through the modelled memory, results equal to the
// golden library, time from the calibrated cost model.
#include <catch2/catch.hpp>

#include <random>

#include "rtgs/firmware/kernels.hpp"
#include "rtgs/soc/soc.hpp"

using namespace rtgs;
using namespace sc_core;

namespace {

golden::GaussianMap<float> random_scene(size_t n, unsigned seed, int sh_degree = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  golden::GaussianMap<float> m;
  m.sh_degree = sh_degree;
  m.resize(n);
  const int K = golden::sh_rest_count(sh_degree);
  for (size_t i = 0; i < n; ++i) {
    m.xyz[3 * i] = 1.5f * u(rng);
    m.xyz[3 * i + 1] = 1.0f * u(rng);
    m.xyz[3 * i + 2] = 3.0f + 1.5f * u(rng);
    for (int c = 0; c < 3; ++c) m.f_dc[3 * i + c] = u(rng);
    for (int k = 0; k < 3 * K; ++k) m.f_rest[3 * K * i + k] = 0.1f * u(rng);
    m.opacity[i] = 2.f * u(rng);
    for (int c = 0; c < 3; ++c) m.scaling[3 * i + c] = -3.5f + 0.5f * u(rng);
    for (int c = 0; c < 4; ++c) m.rotation[4 * i + c] = u(rng) + (c == 0 ? 1.5f : 0.f);
  }
  return m;
}

golden::Camera<float> camera(int w, int h) {
  golden::Camera<float> c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.8f * float(w);
  c.cx = 0.5f * float(w) - 0.5f;
  c.cy = 0.5f * float(h) - 0.5f;
  return c;
}

struct Rig {
  Config cfg;
  std::unique_ptr<soc::Soc> soc;
  Rig() {
    cfg.dram.size_mb = 256;
    soc = std::make_unique<soc::Soc>("soc", cfg);
  }
  // Run `job` on the SM and stop when it is done.
  void run(std::function<void(platform::SmCluster&)> job) {
    soc->host.app = [this](platform::HostCpu& h) {
      h.bus.sync();
      sc_core::wait(sc_time(1, SC_NS));
      while (!soc->sm.idle()) sc_core::wait(soc->sm.idle_event());
    };
    soc->sm.launch(std::move(job));
    sc_start();
  }
};

constexpr uint64_t kStore = 0x100000, kOut = 0x4000000, kScores = 0x8000000;

}  // namespace

TEST_CASE("Gaussian store round-trips through the SM's bus", "[firmware]") {
  Rig rig;
  auto map = random_scene(257, 1, 2);
  golden::GaussianMap<float> back;
  rig.run([&](platform::SmCluster& sm) {
    firmware::write_store(sm.bus, kStore, map);
    back = firmware::load_store(sm.bus, kStore);
  });
  REQUIRE(back.size() == map.size());
  CHECK(back.sh_degree == 2);
  for (auto g : golden::kAllGroups) CHECK(back.group(g) == map.group(g));
  CHECK(rig.soc->sm.bus.stats().bytes_read == firmware::store_bytes(257, 2, false));
}

TEST_CASE("preprocess kernel writes exactly the golden projection and sorted lists", "[firmware]") {
  Rig rig;
  auto map = random_scene(3000, 2);
  const auto cam = camera(160, 120);
  golden::RasterSettings rs;
  const auto img = firmware::serialize_store(map);
  rig.soc->mem_write(kStore, img.data(), img.size());
  firmware::ProjectedBlock prev, readback, reused;
  firmware::PreprocessStats s1, s2;
  auto cam2 = cam;
  cam2.t.x() += 0.01f;  // a slightly moved camera (next tracking iteration)
  rig.run([&](platform::SmCluster& sm) {
    s1 = firmware::kernel_preprocess(sm, kStore, cam, rs, nullptr, true, prev, kOut);
    readback = firmware::read_projected(sm.bus, kOut);
    s2 = firmware::kernel_preprocess(sm, kStore, cam2, rs, nullptr, false, prev, kOut);
    reused = firmware::read_projected(sm.bus, kOut);
  });
  const auto p = golden::preprocess(map, cam, rs);
  const auto bins = golden::bin(p, cam, rs);
  CHECK(readback.proj.radius == p.radius);
  CHECK(readback.proj.mean2d == p.mean2d);
  CHECK(readback.proj.conic == p.conic);
  CHECK(readback.proj.rgb == p.rgb);
  CHECK(readback.bins.gaussian == bins.gaussian);
  CHECK(readback.bins.range == bins.range);
  CHECK(s1.sorted);
  CHECK(s1.keys == bins.num_intersections());
  CHECK(s1.keys > 1000);
  // Second call: projection redone for the new pose, sorting reused.
  CHECK_FALSE(s2.sorted);
  CHECK(reused.bins.gaussian == bins.gaussian);
  CHECK(reused.proj.mean2d == golden::preprocess(map, cam2, rs).mean2d);
  // Cost model: per Gaussian and per key.
  CHECK(s1.preprocess_ns == Approx(3000 * rig.cfg.sm.preprocess_ns_per_gaussian));
  CHECK(s1.sort_ns == Approx(double(s1.keys) * rig.cfg.sm.sort_ns_per_key));
  const auto& ks = rig.soc->sm.kernel_stats();
  CHECK(ks.at("sort").launches == 1);
  CHECK(ks.at("preprocess").launches == 2);
}

TEST_CASE("SM cost model reproduces the paper's ONX calibration on the reference workload", "[firmware]") {
  // docs/platform.md: reference workload 100k Gaussians, 1M tile-Gaussian keys (assumed).
  Config cfg;
  CHECK(cfg.sm.preprocess_ns_per_gaussian * 100000 * 1e-6 == Approx(0.92));  // ms
  CHECK(cfg.sm.sort_ns_per_key * 1000000 * 1e-6 == Approx(2.55));             // ms
  CHECK(cfg.sm.launch_us == 0.0);
}

TEST_CASE("prune kernel masks the lowest scores among the still-active Gaussians", "[firmware]") {
  Rig rig;
  std::vector<float> scores = {5, 1, 4, 0.5f, 3, 2, 0.1f, 9};
  rig.soc->mem_write(kScores, scores.data(), scores.size() * 4);
  std::vector<uint8_t> mask(8, 1);
  mask[6] = 0;  // already masked
  size_t n1 = 0, n2 = 0;
  std::vector<uint8_t> after_first;
  rig.run([&](platform::SmCluster& sm) {
    n1 = firmware::kernel_prune(sm, kScores, 8, 3, mask);
    after_first = mask;
    n2 = firmware::kernel_prune(sm, kScores, 8, 100, mask);
  });
  CHECK(n1 == 3);
  CHECK(after_first == std::vector<uint8_t>{1, 0, 1, 0, 1, 0, 0, 1});
  CHECK(n2 == 4);
  CHECK(mask == std::vector<uint8_t>(8, 0));
  CHECK(rig.soc->sm.kernel_stats().at("prune").busy_ns == Approx(2 * 8 * rig.cfg.sm.prune_ns_per_gaussian));
}

TEST_CASE("a kernel reading a missing store reports it", "[firmware]") {
  Rig rig;
  std::string err;
  rig.run([&](platform::SmCluster& sm) {
    try {
      firmware::load_store(sm.bus, kStore);
    } catch (const std::exception& e) {
      err = e.what();
    }
  });
  CHECK_THAT(err, Catch::Contains("no Gaussian store at 0x100000"));
}

TEST_CASE("parse_store_into reads back a store image and rejects a bad or mismatching one", "[firmware]") {
  const auto map = random_scene(37, 9, 1);
  const auto img = firmware::serialize_store(map);
  golden::GaussianMap<float> back;
  back.sh_degree = 1;
  firmware::parse_store_into(img.data(), back, 37);
  for (auto g : golden::kAllGroups) CHECK(back.group(g) == map.group(g));
  golden::GaussianMap<float> other;  // SH degree 0: not the layout of the image
  CHECK_THROWS_WITH(firmware::parse_store_into(img.data(), other, 37), Catch::Contains("expected 37"));
  CHECK_THROWS_WITH(firmware::parse_store_into(img.data(), back, 36), Catch::Contains("holds 37 Gaussians"));
  auto bad = img;
  bad[0] ^= 0xFF;
  CHECK_THROWS_WITH(firmware::parse_store_into(bad.data(), back), Catch::Contains("bad header"));
}
