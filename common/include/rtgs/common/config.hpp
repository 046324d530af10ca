// Platform configuration: one typed schema (config_schema.def) for every latency, size,
// count, switch and hyper-parameter, loaded from YAML/JSON and overridden by --set key=value.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace rtgs {

/// The effective configuration. Fields are generated from config_schema.def, so
/// `cfg.re.alpha_cycles` and the key "re.alpha_cycles" are the same thing.
struct Config {
#define RTGS_SECTION(sec, desc) struct sec##_section {
#define RTGS_INT(sec, name, def, lo, hi, unit, desc) int name = def;
#define RTGS_REAL(sec, name, def, lo, hi, unit, desc) double name = def;
#define RTGS_BOOL(sec, name, def, desc) bool name = def;
#define RTGS_ENUM(sec, name, def, choices, desc) std::string name = def;
#define RTGS_END(sec) } sec;
#include "rtgs/common/config_schema.def"
#undef RTGS_SECTION
#undef RTGS_INT
#undef RTGS_REAL
#undef RTGS_BOOL
#undef RTGS_ENUM
#undef RTGS_END
};

/// Raised for unknown keys, malformed values, out-of-range values and unreadable files.
/// The message always names the key (and the file/line when there is one).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ParamType { Int, Real, Bool, Enum };

struct ParamInfo {
  std::string key;          // "section.name"
  std::string section;
  ParamType type;
  double min = 0, max = 0;  // Int / Real
  std::vector<std::string> choices;  // Enum
  std::string unit;
  std::string description;
  std::string default_text;
};

/// Every key of the schema, in schema order.
const std::vector<ParamInfo>& config_schema();
/// Section descriptions in schema order: (section, description).
const std::vector<std::pair<std::string, std::string>>& config_sections();
const ParamInfo* config_find(const std::string& key);

/// Set one key from its text form; throws ConfigError naming key, value and allowed range.
void config_set(Config& cfg, const std::string& key, const std::string& value);
/// Apply "key=value".
void config_set_assignment(Config& cfg, const std::string& assignment);
/// Text form of one key's current value.
std::string config_get(const Config& cfg, const std::string& key);
/// Load a YAML (or JSON) file: nested maps (`re: {count: 8}`) or dotted keys (`re.count: 8`).
void config_load_file(Config& cfg, const std::string& path);
/// Load from YAML/JSON text; `origin` names the source in errors.
void config_load_string(Config& cfg, const std::string& text, const std::string& origin);
/// Cross-key checks (e.g. subtile divides tile); throws ConfigError.
void config_validate(const Config& cfg);
/// Named presets: "hw=rtgs|baseline", "algo=rtgs|baseline".
void config_apply_preset(Config& cfg, const std::string& group, const std::string& name);

/// Effective configuration as commented YAML (loadable again with --config).
std::string config_dump_yaml(const Config& cfg);
nlohmann::json config_to_json(const Config& cfg);
/// The schema as a Markdown reference (docs/configuration-reference.md is generated from it).
std::string config_reference_markdown();

}  // namespace rtgs
