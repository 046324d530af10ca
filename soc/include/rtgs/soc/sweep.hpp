// `rtgs-vp sweep`: a design-space sweep. A YAML grid (common `run` arguments, `set` keys with
// value lists, `zip` groups, `args` run options, optional `hw` / `algo` lists, a `where`
// constraint) expands to the product of its axes; each point runs as its own `rtgs-vp run`
// process in DIR/points/KEY/ (KEY: a hash of its arguments), through GNU parallel (local or
// --sshlogin hosts) or one Slurm job array; --collect merges the points into sweep.csv,
// pareto.png and sweep.html (docs/sweeps.md).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rtgs::soc {

struct SweepArgs {
  std::string grid;                 ///< GRID.yaml
  std::string out;                  ///< DIR
  int jobs = 0;                     ///< parallel: concurrent points (0: GNU parallel's default, one per core)
  std::string executor = "parallel";  ///< parallel | slurm
  std::vector<std::string> sshlogin;  ///< parallel: passed through (several hosts)
  std::string partition, time;        ///< slurm: passed through to sbatch
  int cpus_per_task = 0;              ///< slurm: per task (0: the points' largest sim.threads)
  std::string mem;                    ///< slurm: sbatch --mem per task ("" none)
  int max_running = 0;                ///< slurm: array throttle %N (0: none)
  std::vector<std::string> sbatch_args;  ///< slurm: more sbatch options, passed through
  bool collect_job = true;            ///< slurm: a dependent job collects the sweep when the array ends
  size_t sample = 0;                  ///< run only this many points of the grid (0: all of them)
  uint64_t sample_seed = 1;           ///< the draw's seed
  std::string sample_method = "lhs";  ///< lhs (Latin hypercube over the axes) | random
  std::string collect;                ///< --collect DIR: merge the points only
  bool dry_run = false;               ///< list and check the points, launch nothing, write nothing
  bool quiet = false;
};

/// One point of a grid: its axis values (name, text) and the rtgs-vp arguments that run it.
struct SweepPoint {
  std::vector<std::pair<std::string, std::string>> axes;
  std::vector<std::string> args;  ///< global options, then `run` and its arguments (no --out)
  int threads = 2;                ///< its sim.threads (Slurm's --cpus-per-task)
  std::vector<size_t> pick, sizes;  ///< its value index on each axis, and each axis' length
};

/// The grid file's points; throws std::runtime_error naming the file and line of a problem
/// (unknown key, value out of range, empty axis, malformed YAML).
std::vector<SweepPoint> expand_grid(const std::string& path);

/// Merges DIR's points into sweep.csv, pareto.png and sweep.html; returns the exit code.
int collect_sweep(const std::string& dir, bool quiet);

/// Returns the process exit code (0 ok, 1 a point or the executor failed, 2 bad input).
int run_sweep(const SweepArgs& a);

}  // namespace rtgs::soc
