// Logging for rtgs-vp: spdlog loggers named after the hierarchical module name, one line
// format carrying simulated time, per-module levels ("re=debug,gmu=info"). Quiet by default.
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

namespace rtgs::log {

class LogSpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Configure levels. `spec` is a comma list of `level` (default for all) or `name=level`
/// where name matches a logger's full hierarchical name, a dotted prefix of it, or one of
/// its components with or without a trailing instance number (`re` matches `rtgs.re3`).
/// Levels: trace, debug, info, warn, error, off. Default: warn. Throws LogSpecError.
void configure(const std::string& spec);
/// Logger for a (hierarchical) module name, created on first use with its configured level.
std::shared_ptr<spdlog::logger> get(const std::string& name);
/// Source of the simulated-time text shown in every line (set by the platform to
/// sc_time_stamp); without one the field shows "-".
void set_time_source(std::function<std::string()> src);
/// Redirect all output to a file as well as stderr (empty: stderr only).
void set_file(const std::string& path);
/// The level a logger of this name gets under the current spec.
spdlog::level::level_enum level_for(const std::string& name);

}  // namespace rtgs::log
