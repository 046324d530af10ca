// Replica (NICE-SLAM release) loader: results/frameNNNNNN.jpg, results/depthNNNNNN.png, traj.txt.
#pragma once

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "rtgs/dataset/options.hpp"
#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

inline constexpr double kReplicaDepthScale = 6553.5;
inline constexpr double kReplicaFps = 30.0;  ///< nominal rate used for the synthetic time stamps

/// Default Replica camera: 1200×680, fx = fy = 600, cx = 599.5, cy = 339.5, no distortion.
Intrinsics replica_default_intrinsics();

/// Parses traj.txt: one line per frame, 16 numbers = row-major camera-to-world 4×4; returns
/// world->camera poses. Throws DatasetError naming file:line for a wrong count, non-numeric or
/// NaN/Inf values, a last row other than 0 0 0 1, or a rotation block that is not orthonormal
/// (|RᵀR − I| > 1e-3, det < 0).
std::vector<Mat4d> read_replica_trajectory(const std::filesystem::path& file);
/// Same from a stream (the file's contents); `name` stands for the file in error messages.
std::vector<Mat4d> read_replica_trajectory(std::istream& in, const std::string& name);

/// Opens a Replica scene folder. Frames are the results/frame*.jpg in sorted order, paired with
/// the depth file of the same number and the traj.txt line of the same position (MonoGS);
/// time stamp = position / 30 s. Throws DatasetError.
Sequence open_replica(const std::filesystem::path& dir, const DatasetOptions& options = {});

}  // namespace rtgs::dataset
