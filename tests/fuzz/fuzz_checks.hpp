// The properties the fuzz targets check, shared by the libFuzzer programs (tests/fuzz/fuzz_*.cpp)
// and the Catch2 regression test (tests/fuzz/test_fuzz_regressions.cpp), which replays every
// input kept under tests/fuzz/regressions/<target>/.
//
// Each check_<target>(bytes) feeds the bytes to the parser. The parser may accept the input or
// reject it with its own error type (PlyError, ConfigError, DatasetError, ArgError) whose message
// is one non-empty line. Anything else — another exception type, a result that breaks the
// parser's documented guarantees — throws FuzzFailure; under libFuzzer an escaping exception
// aborts and counts as a crash, as do the sanitizers' reports.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "rtgs/common/config.hpp"
#include "rtgs/dataset/errors.hpp"
#include "rtgs/dataset/parse.hpp"
#include "rtgs/dataset/replica.hpp"
#include "rtgs/dataset/tum.hpp"
#include "rtgs/golden/ply.hpp"
#include "rtgs/golden/se3.hpp"

#include <nlohmann/json.hpp>

namespace rtgs::fuzz {

class FuzzFailure : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

inline void require(bool ok, const std::string& what) {
  if (!ok) throw FuzzFailure(what);
}

/// An error message the user sees: one non-empty line, starting with `prefix` when given.
inline void check_message(const std::exception& e, const std::string& prefix = "") {
  const std::string m = e.what();
  require(!m.empty(), "empty error message");
  require(m.find('\n') == std::string::npos, "error message spans several lines: " + m);
  require(m.compare(0, prefix.size(), prefix) == 0, "error message does not start with '" + prefix + "': " + m);
}

template <class M>
bool all_finite(const M& m) {
  return m.allFinite();
}

/// PLY reader: a map it returns is consistent, finite, and survives a write/read round trip.
inline void check_ply(const std::string& bytes) {
  golden::GaussianMap<float> m;
  try {
    m = golden::parse_ply(bytes, "fuzz.ply");
  } catch (const golden::PlyError& e) {
    check_message(e, "PLY 'fuzz.ply': ");
    return;
  }
  try {
    m.check();
  } catch (const std::exception& e) {
    throw FuzzFailure(std::string("parse_ply returned an inconsistent map: ") + e.what());
  }
  for (golden::ParamGroup g : golden::kAllGroups)
    for (float v : m.group(g)) require(std::isfinite(v), "parse_ply returned a non-finite value");
  const golden::GaussianMap<float> back = golden::parse_ply(golden::serialize_ply(m), "round-trip.ply");
  require(back.sh_degree == m.sh_degree && back.isotropic == m.isotropic, "round trip changed the layout");
  for (golden::ParamGroup g : golden::kAllGroups) require(back.group(g) == m.group(g), "round trip changed values");
}

/// Configuration loader (YAML/JSON text) and the `--set key=value` parser (each line of the
/// input as one assignment): a loaded configuration dumps to YAML that loads back identically.
inline void check_config(const std::string& text) {
  Config c;
  bool loaded = false;
  try {
    config_load_string(c, text, "fuzz.yaml");
    loaded = true;
  } catch (const ConfigError& e) {
    check_message(e, "fuzz.yaml");
  }
  if (loaded) {
    Config d;
    config_load_string(d, config_dump_yaml(c), "dump.yaml");
    require(config_to_json(c) == config_to_json(d), "--dump-config output does not load back identically");
    try {
      config_validate(c);
    } catch (const ConfigError& e) {
      check_message(e);
    }
  }
  std::istringstream lines(text);
  std::string line;
  for (int n = 0; n < 16 && std::getline(lines, line); ++n) {
    Config s;
    try {
      config_set_assignment(s, line);
      // The value set reads back as text that sets the same value.
      const std::string key = line.substr(0, line.find('='));
      size_t b = key.find_first_not_of(" \t\r\n"), e = key.find_last_not_of(" \t\r\n");
      const std::string k = key.substr(b, e - b + 1);
      Config t;
      config_set(t, k, config_get(s, k));
      require(config_to_json(s) == config_to_json(t), "config_get text of '" + k + "' does not set the same value");
    } catch (const ConfigError& e) {
      check_message(e);
    }
  }
}

/// TUM list and trajectory parsers on the same text, then the MonoGS association of the
/// list's time stamps.
inline void check_tum(const std::string& text) {
  {
    std::istringstream in(text);
    try {
      const auto list = dataset::read_tum_list(in, "rgb.txt");
      std::vector<double> t;
      size_t last_line = 0;
      for (const auto& e : list) {
        require(std::isfinite(e.timestamp), "list time stamp not finite");
        require(!e.path.empty(), "empty list path");
        require(e.line > last_line, "list line numbers not increasing");
        last_line = e.line;
        t.push_back(e.timestamp);
      }
      const auto a = dataset::associate_tum(t, t, &t);
      for (const auto& x : a) require(x.rgb < t.size() && x.depth < t.size() && x.gt && *x.gt < t.size(),
                                      "association index out of range");
    } catch (const dataset::DatasetError& e) {
      check_message(e, "rgb.txt:");
    }
  }
  std::istringstream in(text);
  try {
    for (const auto& p : dataset::read_tum_poses(in, "groundtruth.txt")) {
      require(std::isfinite(p.timestamp), "pose time stamp not finite");
      require(all_finite(p.T_cw), "read_tum_poses returned a non-finite pose");
    }
  } catch (const dataset::DatasetError& e) {
    check_message(e, "groundtruth.txt:");
  }
}

/// Replica traj.txt parser.
inline void check_replica(const std::string& text) {
  std::istringstream in(text);
  try {
    for (const auto& T : dataset::read_replica_trajectory(in, "traj.txt"))
      require(all_finite(T), "read_replica_trajectory returned a non-finite pose");
  } catch (const dataset::DatasetError& e) {
    check_message(e, "traj.txt:");
  }
}

/// The command line's string parsers: --pose, --intrinsics (render and run), --size,
/// --depth-scale, --format.
inline void check_cli(const std::string& text) {
  try {
    const auto p = cli::parse_pose("--pose", text);
    for (double v : p) require(std::isfinite(v), "--pose accepted a non-finite number");
    // The rotation of an accepted pose is a proper rotation (the quaternion normalised).
    const golden::Mat4<double> T = golden::T_cw_from_tum<double>(0, 0, 0, p[3], p[4], p[5], p[6]);
    const golden::Mat3<double> R = T.block<3, 3>(0, 0);
    require(all_finite(R) && std::abs(R.determinant() - 1.0) < 1e-6,
            "--pose accepted a quaternion that is no rotation");
  } catch (const cli::ArgError& e) {
    check_message(e, "--pose: ");
  }
  try {
    const auto k = cli::parse_pinhole("--intrinsics", text);
    for (double v : k) require(std::isfinite(v), "--intrinsics accepted a non-finite number");
    require(k[0] > 0 && k[1] > 0, "--intrinsics accepted fx or fy <= 0");
  } catch (const cli::ArgError& e) {
    check_message(e, "--intrinsics: ");
  }
  try {
    const auto s = cli::parse_size("--size", text);
    require(s[0] >= 1 && s[0] <= 16384 && s[1] >= 1 && s[1] <= 16384, "--size out of range");
  } catch (const cli::ArgError& e) {
    check_message(e, "--size: ");
  }
  try {
    const auto k = dataset::parse_intrinsics(text);
    require(std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy) && k.fx > 0 &&
                k.fy > 0,
            "parse_intrinsics accepted bad values");
  } catch (const dataset::DatasetError& e) {
    check_message(e, "intrinsics '");
  }
  try {
    const double s = dataset::parse_depth_scale(text);
    require(std::isfinite(s) && s > 0, "parse_depth_scale accepted a bad value");
  } catch (const dataset::DatasetError& e) {
    check_message(e, "depth scale '");
  }
  try {
    (void)dataset::parse_format(text);
  } catch (const dataset::DatasetError& e) {
    check_message(e, "dataset format '");
  }
}

}  // namespace rtgs::fuzz
