// ATE RMSE with SE(3) Umeyama alignment (no scale) and TUM-format trajectory files.
#include "rtgs/dataset/eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/SVD>
#include <fmt/format.h>

#include "rtgs/golden/se3.hpp"
#include "rtgs/dataset/tum.hpp"

namespace rtgs::dataset {

RigidAlignment umeyama_se3(const std::vector<Vec3d>& est, const std::vector<Vec3d>& gt) {
  if (est.size() != gt.size())
    throw std::invalid_argument(fmt::format("umeyama_se3: {} estimated vs {} reference positions", est.size(), gt.size()));
  if (est.empty()) throw std::invalid_argument("umeyama_se3: no positions");
  const size_t n = est.size();
  Vec3d me = Vec3d::Zero(), mg = Vec3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    if (!est[i].allFinite() || !gt[i].allFinite())
      throw std::invalid_argument(fmt::format("umeyama_se3: position {} is not finite", i));
    me += est[i];
    mg += gt[i];
  }
  me /= double(n);
  mg /= double(n);
  Mat3d sigma = Mat3d::Zero();
  for (size_t i = 0; i < n; ++i) sigma += (gt[i] - mg) * (est[i] - me).transpose();
  sigma /= double(n);
  Eigen::JacobiSVD<Mat3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3d& U = svd.matrixU();
  const Mat3d& V = svd.matrixV();
  Mat3d S = Mat3d::Identity();
  if (U.determinant() * V.determinant() < 0) S(2, 2) = -1;
  RigidAlignment a;
  a.R = U * S * V.transpose();
  a.t = mg - a.R * me;
  return a;
}

AteResult ate_rmse(const std::vector<Vec3d>& est, const std::vector<Vec3d>& gt) {
  AteResult r;
  r.alignment = umeyama_se3(est, gt);
  r.count = est.size();
  double sq = 0;
  for (size_t i = 0; i < est.size(); ++i) {
    const Vec3d p = r.alignment.R * est[i] + r.alignment.t;
    const double e = (gt[i] - p).norm();
    r.aligned.push_back(p);
    r.errors.push_back(e);
    sq += e * e;
    r.mean += e;
    r.max = std::max(r.max, e);
  }
  r.rmse = std::sqrt(sq / double(r.count));
  r.mean /= double(r.count);
  std::vector<double> s = r.errors;
  std::sort(s.begin(), s.end());
  r.median = s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
  return r;
}

std::vector<Vec3d> camera_centres(const std::vector<Mat4d>& T_cw) {
  std::vector<Vec3d> c;
  c.reserve(T_cw.size());
  for (const Mat4d& T : T_cw) c.push_back(-T.block<3, 3>(0, 0).transpose() * T.block<3, 1>(0, 3));
  return c;
}

AteResult ate_rmse(const std::vector<Mat4d>& est_T_cw, const std::vector<Mat4d>& gt_T_cw) {
  return ate_rmse(camera_centres(est_T_cw), camera_centres(gt_T_cw));
}

void write_tum_trajectory(const std::filesystem::path& file, const std::vector<TimedPose>& poses) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw DatasetError(file.string(), "cannot open trajectory file for writing");
  std::fprintf(f, "# camera-to-world trajectory (rtgs-vp)\n# timestamp tx ty tz qx qy qz qw\n");
  for (const TimedPose& p : poses) {
    const auto v = golden::tum_from_T_cw<double>(p.T_cw);
    std::fprintf(f, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.timestamp, v[0], v[1], v[2], v[3], v[4], v[5],
                 v[6]);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw DatasetError(file.string(), "error writing trajectory file");
}

std::vector<TimedPose> read_tum_trajectory(const std::filesystem::path& file) { return read_tum_poses(file); }

}  // namespace rtgs::dataset
