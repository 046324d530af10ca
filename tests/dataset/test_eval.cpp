// Tests of the trajectory evaluation: Umeyama SE(3) alignment, ATE RMSE, TUM trajectory files.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/eval.hpp"
#include "rtgs/golden/se3.hpp"

using namespace rtgs::dataset;
using namespace rtgs::dataset::test;
using Catch::Contains;

namespace {
std::vector<Vec3d> random_path(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Vec3d> p;
  Vec3d x(0.3, -0.2, 1.0);
  for (int i = 0; i < n; ++i) {
    x += 0.05 * Vec3d(N(rng), N(rng), N(rng));
    p.push_back(x);
  }
  return p;
}
Mat3d rot(double ax, double ay, double az) { return rtgs::golden::so3_exp<double>(Vec3d(ax, ay, az)); }
}  // namespace

TEST_CASE("dataset eval: ATE of identical trajectories is zero", "[dataset][eval]") {
  const auto g = random_path(50, 1);
  const AteResult r = ate_rmse(g, g);
  CHECK(r.rmse < 1e-12);
  CHECK(r.count == 50);
  CHECK((r.alignment.R - Mat3d::Identity()).norm() < 1e-12);
  CHECK(r.alignment.t.norm() < 1e-12);
  CHECK(r.aligned.size() == 50);
  // One pose: aligned by translation only.
  CHECK(ate_rmse(std::vector<Vec3d>{Vec3d(1, 2, 3)}, std::vector<Vec3d>{Vec3d(-1, 0, 5)}).rmse < 1e-12);
}

TEST_CASE("dataset eval: rigidly moved trajectory aligns to ATE ~0", "[dataset][eval]") {
  const auto g = random_path(80, 2);
  const Mat3d R = rot(0.4, -1.1, 2.0);
  const Vec3d t(3.0, -7.0, 0.5);
  std::vector<Vec3d> e;
  for (const Vec3d& p : g) e.push_back(R * p + t);  // est = R g + t, so g = Rᵀ (e − t)
  const AteResult r = ate_rmse(e, g);
  CHECK(r.rmse < 1e-10);
  CHECK((r.alignment.R - R.transpose()).norm() < 1e-10);
  CHECK((r.alignment.t + R.transpose() * t).norm() < 1e-10);
  CHECK(std::abs(r.alignment.R.determinant() - 1.0) < 1e-12);
  for (size_t i = 0; i < g.size(); ++i) CHECK((r.aligned[i] - g[i]).norm() < 1e-10);
  // The pose overload uses camera centres.
  std::vector<Mat4d> gt_T, est_T;
  for (size_t i = 0; i < g.size(); ++i) {
    Mat4d c2w = Mat4d::Identity();
    c2w.block<3, 3>(0, 0) = rot(0.01 * double(i), 0.2, -0.3);
    c2w.block<3, 1>(0, 3) = g[i];
    gt_T.push_back(rtgs::golden::se3_inverse<double>(c2w));
    Mat4d c2w_e = c2w;
    c2w_e.block<3, 3>(0, 0) = R * c2w.block<3, 3>(0, 0);
    c2w_e.block<3, 1>(0, 3) = e[i];
    est_T.push_back(rtgs::golden::se3_inverse<double>(c2w_e));
  }
  CHECK(ate_rmse(est_T, gt_T).rmse < 1e-10);
  const auto centres = camera_centres(gt_T);
  CHECK((centres[7] - g[7]).norm() < 1e-12);
}

TEST_CASE("dataset eval: known noise gives the hand-computed RMSE", "[dataset][eval]") {
  // Octahedron g = ±e_x, ±e_y, ±e_z. Offsets +eps·e_z on the ±x points, −eps·e_z on the ±y
  // points, 0 on the ±z points: zero mean and Σ (g − μ) δᵀ = 0, so the optimal alignment is the
  // identity and RMSE = sqrt(4·eps² / 6) = eps·sqrt(2/3). Moving the estimate rigidly changes nothing.
  const double eps = 0.03;
  const std::vector<Vec3d> g = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const std::vector<Vec3d> d = {{0, 0, eps}, {0, 0, eps}, {0, 0, -eps}, {0, 0, -eps}, {0, 0, 0}, {0, 0, 0}};
  std::vector<Vec3d> e;
  for (size_t i = 0; i < g.size(); ++i) e.push_back(g[i] + d[i]);
  const double expected = eps * std::sqrt(2.0 / 3.0);  // 0.0244949
  const AteResult r = ate_rmse(e, g);
  CHECK(r.rmse == Approx(expected).epsilon(1e-12));
  CHECK((r.alignment.R - Mat3d::Identity()).norm() < 1e-12);
  CHECK(r.max == Approx(eps));
  CHECK(r.median == Approx(eps));
  CHECK(r.mean == Approx(4 * eps / 6));
  const Mat3d R = rot(-0.7, 0.3, 1.9);
  const Vec3d t(10, 20, -30);
  for (Vec3d& p : e) p = R * p + t;
  CHECK(ate_rmse(e, g).rmse == Approx(expected).epsilon(1e-9));
}

TEST_CASE("dataset eval: reflection is never returned", "[dataset][eval]") {
  // A mirrored trajectory: the best orthogonal map is a reflection (RMSE 0); Umeyama's fix
  // must return a proper rotation instead, with a positive residual.
  const auto g = random_path(40, 3);
  std::vector<Vec3d> e;
  for (const Vec3d& p : g) e.push_back(Vec3d(p.x(), p.y(), -p.z()));
  const AteResult r = ate_rmse(e, g);
  CHECK(r.alignment.R.determinant() == Approx(1.0));
  CHECK((r.alignment.R.transpose() * r.alignment.R - Mat3d::Identity()).norm() < 1e-12);
  CHECK(r.rmse > 1e-3);
}

TEST_CASE("dataset eval: invalid inputs", "[dataset][eval]") {
  const auto g = random_path(5, 4);
  CHECK_THROWS_AS(ate_rmse(random_path(4, 4), g), std::invalid_argument);
  CHECK_THROWS_AS(ate_rmse(std::vector<Vec3d>{}, std::vector<Vec3d>{}), std::invalid_argument);
  auto bad = g;
  bad[2].x() = std::nan("");
  CHECK_THROWS_AS(umeyama_se3(bad, g), std::invalid_argument);
}

TEST_CASE("dataset eval: TUM trajectory file round trip", "[dataset][eval]") {
  TempDir tmp("eval-traj");
  std::vector<TimedPose> poses;
  for (int i = 0; i < 10; ++i) {
    Mat4d c2w = Mat4d::Identity();
    c2w.block<3, 3>(0, 0) = rot(0.3 * i, -0.2, 0.1 * i - 2.9);
    c2w.block<3, 1>(0, 3) = Vec3d(0.1 * i, -1.5, 2.0 + 0.01 * i);
    poses.push_back({1305031102.175304 + i / 30.0, rtgs::golden::se3_inverse<double>(c2w)});
  }
  const fs::path f = tmp / "traj.txt";
  write_tum_trajectory(f, poses);
  const auto back = read_tum_trajectory(f);
  REQUIRE(back.size() == poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    CHECK(back[i].timestamp == Approx(poses[i].timestamp).margin(1e-6));
    CHECK((back[i].T_cw - poses[i].T_cw).cwiseAbs().maxCoeff() < 1e-8);
  }
  // The file holds camera-to-world: the translation column is the camera centre.
  const auto lines = read_lines(f);
  CHECK(lines[0][0] == '#');
  CHECK_THAT(lines[2], Contains(" 0.000000000 -1.500000000 2.000000000 "));
  replace_line(f, 4, "1.0 2.0 3.0");
  CHECK_THAT(error_of([&] { (void)read_tum_trajectory(f); }), Contains("traj.txt:4: expected 8 fields"));
  CHECK_THAT(error_of([&] { write_tum_trajectory(tmp / "no" / "dir" / "t.txt", poses); }),
             Contains("cannot open trajectory file for writing"));
}
