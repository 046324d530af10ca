// Trajectory evaluation: ATE RMSE with SE(3) Umeyama alignment (no scale), TUM trajectory files.
#pragma once

#include <filesystem>
#include <vector>

#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

using Mat3d = golden::Mat3<double>;

/// Rigid transform mapping the estimate onto the reference: p_ref ≈ R·p_est + t.
struct RigidAlignment {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();
};

/// Umeyama SE(3) alignment without scale (math doc §10.1): μ_e, μ_g means,
/// Σ = (1/n) Σ (g_i − μ_g)(e_i − μ_e)ᵀ = U D Vᵀ (Eigen SVD), S = diag(1, 1, ±1) with −1 iff
/// det(U)·det(V) < 0 (reflection fix), R = U S Vᵀ, t = μ_g − R μ_e. Throws std::invalid_argument
/// for different lengths, an empty input or non-finite values.
RigidAlignment umeyama_se3(const std::vector<Vec3d>& est, const std::vector<Vec3d>& gt);

struct AteResult {
  double rmse = 0;               ///< sqrt(mean ‖g_i − (R e_i + t)‖²), metres
  double mean = 0, median = 0, max = 0;  ///< of the per-pose errors ‖g_i − (R e_i + t)‖
  size_t count = 0;
  RigidAlignment alignment;
  std::vector<Vec3d> aligned;    ///< R e_i + t
  std::vector<double> errors;    ///< per-pose error, metres
};

/// ATE on camera-to-world positions (camera centres) est and gt, after umeyama_se3.
AteResult ate_rmse(const std::vector<Vec3d>& est, const std::vector<Vec3d>& gt);
/// Same on world->camera poses (positions = camera centres −Rᵀt).
AteResult ate_rmse(const std::vector<Mat4d>& est_T_cw, const std::vector<Mat4d>& gt_T_cw);

/// Camera centres (camera-to-world positions) of world->camera poses.
std::vector<Vec3d> camera_centres(const std::vector<Mat4d>& T_cw);

/// Writes "timestamp tx ty tz qx qy qz qw" lines (camera-to-world, qw >= 0; time %.6f, others
/// %.9f) with a '#' header. Throws DatasetError if the file cannot be written.
void write_tum_trajectory(const std::filesystem::path& file, const std::vector<TimedPose>& poses);
/// Reads such a file (same rules as read_tum_poses).
std::vector<TimedPose> read_tum_trajectory(const std::filesystem::path& file);

}  // namespace rtgs::dataset
