// `rtgs-vp run`: the SLAM run end to end — dataset or built-in scene in, the SLAM loop on the
// chosen engine (platform: the modelled RTGS units over the driver and SM firmware;
// functional: the golden library alone), report.json / trajectory.txt / map.ply / renders/
// out, a progress line per frame and a summary table.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtgs/common/config.hpp"

namespace rtgs::soc {

struct RunArgs {
  std::string dataset;     ///< empty: the built-in synthetic scene
  std::string format = "auto";
  std::string intrinsics;  ///< "fx,fy,cx,cy"
  std::string depth_scale;
  int frames = 0;          ///< first N frames (0: all; built-in scene: its length)
  int stride = 1;
  int width = 0, height = 0;  ///< built-in scene size (0: 160x120)
  uint64_t seed = 1;       ///< built-in scene seed (trajectory phases, textures, objects)
  std::string init_map;    ///< PLY: frame 0's map instead of its initialisation (empty: initialise)
  std::string engine = "platform";
  std::string out;         ///< output folder (default: a fresh folder under runs/)
  bool quiet = false;
  /// Check every input and argument (sequence, map, references, output folder, files to write)
  /// and stop before anything is simulated or written (`run --dry-run`; the sweep's pre-launch
  /// check).
  bool dry_run = false;
  std::string vcd, trace;
  std::string trace_mmio;  ///< register and flag-buffer trace (platform engine); empty: none
  std::string timeline;  ///< Chrome trace-event JSON of the run (platform engine); empty: none
  size_t timeline_first = 0, timeline_last = SIZE_MAX;  ///< frames recorded into it (inclusive)
  /// The run's first N frames without unit simulation (platform engine; docs/units.md#fast-forward).
  size_t fast_forward = 0;
  /// A firmware plug-in whose preprocess callback runs Steps 1-2 of the RTGS frames
  /// (docs/firmware.md); empty: the built-in firmware.
  std::string firmware;
  /// Other runs' output folders (report.json) of the same sequence to compare with
  /// (summary.comparisons; soc/compare.hpp).
  std::vector<std::string> compare;
};

/// Returns the process exit code (0 ok, 1 runtime failure, 2 bad input, 130 interrupted).
int run_slam(const RunArgs& a, const Config& cfg);

}  // namespace rtgs::soc
