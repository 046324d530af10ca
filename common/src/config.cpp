#include "rtgs/common/config.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace rtgs {
namespace {

struct Entry {
  ParamInfo info;
  void* (*field)(Config&);
};

std::vector<std::string> split_choices(const char* s) {
  std::vector<std::string> out;
  std::string cur;
  for (const char* p = s; *p; ++p) {
    if (*p == '|') { out.push_back(cur); cur.clear(); } else { cur += *p; }
  }
  out.push_back(cur);
  return out;
}

// 12 significant digits when that reads back as the same double (the schema's defaults and
// typical values), otherwise 17 (exact), so --dump-config output loads back identically.
std::string real_text(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  if (std::strtod(os.str().c_str(), nullptr) == v) return os.str();
  std::ostringstream exact;
  exact << std::setprecision(17) << v;
  return exact.str();
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    std::vector<Entry> t;
#define RTGS_SECTION(sec, desc)
#define RTGS_END(sec)
#define RTGS_INT(sec, name, def, lo, hi, unit, desc)                                        \
  t.push_back({ParamInfo{#sec "." #name, #sec, ParamType::Int, double(lo), double(hi), {}, unit, \
                         desc, std::to_string(def)},                                          \
               [](Config& c) -> void* { return &c.sec.name; }});
#define RTGS_REAL(sec, name, def, lo, hi, unit, desc)                                        \
  t.push_back({ParamInfo{#sec "." #name, #sec, ParamType::Real, double(lo), double(hi), {}, unit, \
                         desc, real_text(def)},                                                \
               [](Config& c) -> void* { return &c.sec.name; }});
#define RTGS_BOOL(sec, name, def, desc)                                                      \
  t.push_back({ParamInfo{#sec "." #name, #sec, ParamType::Bool, 0, 1, {}, "", desc,          \
                         (def) ? "true" : "false"},                                           \
               [](Config& c) -> void* { return &c.sec.name; }});
#define RTGS_ENUM(sec, name, def, choices, desc)                                             \
  t.push_back({ParamInfo{#sec "." #name, #sec, ParamType::Enum, 0, 0, split_choices(choices), "", \
                         desc, def},                                                           \
               [](Config& c) -> void* { return &c.sec.name; }});
#include "rtgs/common/config_schema.def"
#undef RTGS_SECTION
#undef RTGS_INT
#undef RTGS_REAL
#undef RTGS_BOOL
#undef RTGS_ENUM
#undef RTGS_END
    return t;
  }();
  return table;
}

const std::map<std::string, size_t>& index() {
  static const std::map<std::string, size_t> idx = [] {
    std::map<std::string, size_t> m;
    for (size_t i = 0; i < entries().size(); ++i) m[entries()[i].info.key] = i;
    return m;
  }();
  return idx;
}

// Text from the user (keys, values, parser messages quoting the input) as one printable line:
// control characters become \n, \t, \xHH.
std::string printable(const std::string& s) {
  std::string o;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n') o += "\\n";
    else if (c == '\t') o += "\\t";
    else if (c < 0x20 || c == 0x7f) o += fmt::format("\\x{:02x}", unsigned(c));
    else o += ch;
  }
  return o;
}

const Entry& entry_or_throw(const std::string& key) {
  auto it = index().find(key);
  if (it == index().end()) {
    // Suggest keys of the same section or with the same name.
    std::string hint;
    auto dot = key.find('.');
    std::string sec = key.substr(0, dot);
    std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
    int n = 0;
    for (const auto& e : entries()) {
      auto edot = e.info.key.find('.');
      if ((e.info.section == sec || e.info.key.substr(edot + 1) == name) && n < 6) {
        hint += (n++ ? ", " : "") + e.info.key;
      }
    }
    throw ConfigError(fmt::format("unknown configuration key '{}'{}{}", printable(key),
                                  hint.empty() ? "" : "; keys nearby: ", hint));
  }
  return entries()[it->second];
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string range_text(const ParamInfo& p) {
  switch (p.type) {
    case ParamType::Int: return fmt::format("an integer in [{}, {}]", (long long)p.min, (long long)p.max);
    case ParamType::Real: return fmt::format("a number in [{}, {}]", real_text(p.min), real_text(p.max));
    case ParamType::Bool: return "true or false";
    case ParamType::Enum: {
      std::string s = "one of ";
      for (size_t i = 0; i < p.choices.size(); ++i) s += (i ? "|" : "") + p.choices[i];
      return s;
    }
  }
  return "";
}

}  // namespace

const std::vector<ParamInfo>& config_schema() {
  static const std::vector<ParamInfo> infos = [] {
    std::vector<ParamInfo> v;
    for (const auto& e : entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

const std::vector<std::pair<std::string, std::string>>& config_sections() {
  static const std::vector<std::pair<std::string, std::string>> secs = [] {
    std::vector<std::pair<std::string, std::string>> v;
#define RTGS_SECTION(sec, desc) v.emplace_back(#sec, desc);
#define RTGS_END(sec)
#define RTGS_INT(...)
#define RTGS_REAL(...)
#define RTGS_BOOL(...)
#define RTGS_ENUM(...)
#include "rtgs/common/config_schema.def"
#undef RTGS_SECTION
#undef RTGS_INT
#undef RTGS_REAL
#undef RTGS_BOOL
#undef RTGS_ENUM
#undef RTGS_END
    return v;
  }();
  return secs;
}

const ParamInfo* config_find(const std::string& key) {
  auto it = index().find(key);
  return it == index().end() ? nullptr : &entries()[it->second].info;
}

void config_set(Config& cfg, const std::string& key, const std::string& value_in) {
  const Entry& e = entry_or_throw(key);
  const ParamInfo& p = e.info;
  const std::string value = trim(value_in);
  auto bad = [&](const char* what) {
    return ConfigError(fmt::format("configuration key '{}': {} value '{}' (allowed: {})", key, what,
                                   printable(value), range_text(p)));
  };
  if (value.empty()) throw bad("empty");
  switch (p.type) {
    case ParamType::Int: {
      long long v = 0;
      auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
      if (ec == std::errc::result_out_of_range) throw bad("out-of-range");
      if (ec != std::errc() || ptr != value.data() + value.size()) throw bad("non-integer");
      if (double(v) < p.min || double(v) > p.max) throw bad("out-of-range");
      *static_cast<int*>(e.field(cfg)) = int(v);
      break;
    }
    case ParamType::Real: {
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size()) throw bad("non-numeric");
      if (errno == ERANGE) throw bad("out-of-range");  // overflows or underflows a double
      if (!std::isfinite(v)) throw bad("non-finite");
      if (v < p.min || v > p.max) throw bad("out-of-range");
      *static_cast<double*>(e.field(cfg)) = v;
      break;
    }
    case ParamType::Bool: {
      std::string l;
      for (char c : value) l += char(std::tolower(static_cast<unsigned char>(c)));
      bool v;
      if (l == "true" || l == "1" || l == "on" || l == "yes") v = true;
      else if (l == "false" || l == "0" || l == "off" || l == "no") v = false;
      else throw bad("non-boolean");
      *static_cast<bool*>(e.field(cfg)) = v;
      break;
    }
    case ParamType::Enum: {
      bool ok = false;
      for (const auto& c : p.choices) ok = ok || c == value;
      if (!ok) throw bad("unknown");
      *static_cast<std::string*>(e.field(cfg)) = value;
      break;
    }
  }
}

void config_set_assignment(Config& cfg, const std::string& a) {
  auto eq = a.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(
        fmt::format("malformed override '{}': expected key=value, e.g. re.alpha_cycles=12", printable(a)));
  config_set(cfg, trim(a.substr(0, eq)), a.substr(eq + 1));
}

std::string config_get(const Config& cfg_in, const std::string& key) {
  const Entry& e = entry_or_throw(key);
  Config& cfg = const_cast<Config&>(cfg_in);  // field accessors are non-const; read only here
  switch (e.info.type) {
    case ParamType::Int: return std::to_string(*static_cast<int*>(e.field(cfg)));
    case ParamType::Real: return real_text(*static_cast<double*>(e.field(cfg)));
    case ParamType::Bool: return *static_cast<bool*>(e.field(cfg)) ? "true" : "false";
    case ParamType::Enum: return *static_cast<std::string*>(e.field(cfg));
  }
  return "";
}

// GCC 12 reports a false -Wdangling-pointer inside yaml-cpp 0.7's node iterators once
// they are inlined here (yaml-cpp's own headers, not this code).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdangling-pointer"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
namespace {
void load_node(Config& cfg, const YAML::Node& node, const std::string& prefix,
               const std::string& origin) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const auto kv = *it;
    const YAML::Node knode = kv.first;
    const YAML::Node v = kv.second;
    const std::string k = knode.as<std::string>();
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    auto where = [&](const YAML::Node& n) {
      return n.Mark().line >= 0 ? fmt::format("{}:{}", origin, n.Mark().line + 1) : origin;
    };
    if (v.IsMap()) {
      // Keys are section.name: a map under a dotted key can hold no valid key. Stopping here
      // also ends self-referencing aliases (`a: &x {b: *x}`), which would recurse forever.
      if (key.find('.') != std::string::npos) {
        if (config_find(key))
          throw ConfigError(fmt::format("{}: configuration key '{}' must be a scalar, not a map", where(knode), key));
        throw ConfigError(fmt::format("{}: unknown configuration key '{}' (keys are section.name; nothing nests "
                                      "deeper)", where(knode), printable(key)));
      }
      load_node(cfg, v, key, origin);
    } else if (v.IsScalar()) {
      try {
        config_set(cfg, key, v.Scalar());
      } catch (const ConfigError& err) {
        throw ConfigError(fmt::format("{}: {}", where(knode), err.what()));
      }
    } else if (v.IsNull()) {
      throw ConfigError(fmt::format("{}: configuration key '{}' has no value", where(knode), printable(key)));
    } else {
      throw ConfigError(
          fmt::format("{}: configuration key '{}' must be a scalar, not a list", where(knode), printable(key)));
    }
  }
}
}  // namespace

#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic pop
#endif

void config_load_string(Config& cfg, const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    throw ConfigError(fmt::format("{}:{}: malformed YAML/JSON: {}", origin, ex.mark.line + 1, printable(ex.msg)));
  }
  if (root.IsNull()) return;  // empty file: defaults
  if (!root.IsMap())
    throw ConfigError(fmt::format("{}: top level must be a map of sections/keys", origin));
  try {
    load_node(cfg, root, "", origin);
  } catch (const YAML::Exception& ex) {
    throw ConfigError(fmt::format("{}:{}: {}", origin, ex.mark.line + 1, printable(ex.msg)));
  }
}

void config_load_file(Config& cfg, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("cannot open configuration file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  config_load_string(cfg, ss.str(), path);
}

void config_validate(const Config& c) {
  if (c.tile.size % c.tile.subtile != 0)
    throw ConfigError(fmt::format("tile.size ({}) must be a multiple of tile.subtile ({})", c.tile.size,
                                  c.tile.subtile));
  if (c.wsu.count != 0 && c.wsu.count != c.re.count)
    throw ConfigError(fmt::format("wsu.count ({}) must equal re.count ({}): one WSU per Rendering Engine (0, the "
                                  "default, follows re.count)",
                                  c.wsu.count, c.re.count));
  if (c.wsu.fifo_depth + c.wsu.lifo_depth != c.tile.subtile * c.tile.subtile)
    throw ConfigError(fmt::format(
        "wsu.fifo_depth + wsu.lifo_depth ({} + {}) must equal the pixels of a subtile ({})",
        c.wsu.fifo_depth, c.wsu.lifo_depth, c.tile.subtile * c.tile.subtile));
  if (c.l2.size_kb * 1024 % (c.l2.line_bytes * c.l2.ways) != 0)
    throw ConfigError(fmt::format("l2.size_kb*1024 ({}) must be a multiple of l2.line_bytes*l2.ways ({})",
                                  c.l2.size_kb * 1024, c.l2.line_bytes * c.l2.ways));
  if (c.gcache.size_kb * 1024 % (c.gcache.line_bytes * c.gcache.ways) != 0)
    throw ConfigError(fmt::format(
        "gcache.size_kb*1024 ({}) must be a multiple of gcache.line_bytes*gcache.ways ({})",
        c.gcache.size_kb * 1024, c.gcache.line_bytes * c.gcache.ways));
  if (c.dram.model == "lpddr5") {
    if (c.dram.bus_bits % 16 != 0)
      throw ConfigError(fmt::format("dram.bus_bits ({}) must be a multiple of 16 with dram.model lpddr5 (x16 channels)",
                                    c.dram.bus_bits));
    if (c.dram.refresh == "per_bank" && c.dram.banks % 2 != 0)
      throw ConfigError(fmt::format("dram.banks ({}) must be even with dram.refresh per_bank (banks refresh in pairs)",
                                    c.dram.banks));
    if (c.dram.banks % c.dram.bank_groups != 0)
      throw ConfigError(fmt::format("dram.banks ({}) must be a multiple of dram.bank_groups ({})", c.dram.banks,
                                    c.dram.bank_groups));
    if (c.dram.interleave_bytes % c.dram.burst_bytes != 0 || c.dram.row_bytes % c.dram.burst_bytes != 0)
      throw ConfigError(fmt::format("dram.interleave_bytes ({}) and dram.row_bytes ({}) must be multiples of "
                                    "dram.burst_bytes ({})",
                                    c.dram.interleave_bytes, c.dram.row_bytes, c.dram.burst_bytes));
  }
  if (const int k = c.sim.memory_sample; k > 1) {
    if (k & (k - 1)) throw ConfigError(fmt::format("sim.memory_sample ({}) must be a power of two", k));
    struct Geo {
      const char* name;
      int size_kb, line, ways;
    };
    for (const Geo& g : {Geo{"l2", c.l2.size_kb, c.l2.line_bytes, c.l2.ways},
                         Geo{"gcache", c.gcache.size_kb, c.gcache.line_bytes, c.gcache.ways}}) {
      const int64_t set_bytes = int64_t(g.size_kb) * 1024 / g.ways;  // sets x line_bytes
      if (g.line > 128 || 128 % g.line != 0 || set_bytes % (int64_t(k) * 128) != 0)
        throw ConfigError(fmt::format("sim.memory_sample {} needs {}.line_bytes <= 128 dividing 128 ({}) and "
                                      "{}.size_kb*1024/{}.ways ({}) a multiple of {}",
                                      k, g.name, g.line, g.name, g.name, set_bytes, k * 128));
    }
  }
  if (c.fault.dram_error_addr >= 0 &&
      int64_t(c.fault.dram_error_addr) + c.fault.dram_error_bytes > int64_t(c.dram.size_mb) * 1024 * 1024)
    throw ConfigError(fmt::format("fault.dram_error_addr + fault.dram_error_bytes (0x{:x} + {}) must lie inside the "
                                  "DRAM (dram.size_mb = {}: bus addresses 0 to 0x{:x})",
                                  c.fault.dram_error_addr, c.fault.dram_error_bytes, c.dram.size_mb,
                                  int64_t(c.dram.size_mb) * 1024 * 1024 - 1));
  if (c.sim.poll_max_interval_ns < c.sim.poll_interval_ns)
    throw ConfigError(fmt::format("sim.poll_max_interval_ns ({}) must not be below sim.poll_interval_ns ({})",
                                  c.sim.poll_max_interval_ns, c.sim.poll_interval_ns));
  // Every buffer holds at least one of what it holds (its unit's share of the paper's total).
  struct Buf {
    const char* key;
    int64_t bytes;  // one unit's share
    int64_t entry;
    const char* what;
  };
  const int64_t re_n = std::max(1, c.re.count), pe_n = std::max(1, c.pe.count);
  const int64_t px = int64_t(c.tile.subtile) * c.tile.subtile;
  int64_t bits = 1;  // ceil(log2(px)) bits per pixel id
  while ((int64_t(1) << bits) < px) ++bits;
  const int64_t table = (px * bits + 7) / 8;
  for (const Buf& b : {Buf{"re.pixel_buffer_kb", int64_t(c.re.pixel_buffer_kb) * 1024 / re_n, c.re.pixel_state_bytes,
                           "pixel's state (re.pixel_state_bytes)"},
                       Buf{"re.fifo2d_kb", int64_t(c.re.fifo2d_kb) * 1024 / re_n, 48, "2D record"},
                       Buf{"re.rb_buffer_kb", int64_t(c.re.rb_buffer_kb) * 1024 / re_n, c.re.rb_value_bytes,
                           "R&B value (re.rb_value_bytes)"},
                       Buf{"wsu.buffer_kb", int64_t(c.wsu.buffer_kb) * 1024, table, "pairing table"},
                       Buf{"stage.size_kb", int64_t(c.stage.size_kb) * 1024, c.stage.entry_bytes,
                           "Gaussian entry (stage.entry_bytes)"},
                       Buf{"pe.buffer3d_kb", int64_t(c.pe.buffer3d_kb) * 1024 / pe_n, 40,
                           "Gaussian's position, scale and rotation"},
                       Buf{"pe.output_buffer_kb", int64_t(c.pe.output_buffer_kb) * 1024 / pe_n, 28,
                           "Gaussian's pose gradient and score"}})
    if (b.bytes < b.entry)
      throw ConfigError(fmt::format("{} gives each of its units {} B, less than one {} ({} B)", b.key, b.bytes, b.what,
                                    b.entry));
  if (c.algo.downsample_max > c.algo.downsample_start)
    throw ConfigError(fmt::format("algo.downsample_max ({}) must not exceed algo.downsample_start ({})",
                                  c.algo.downsample_max, c.algo.downsample_start));
}

void config_apply_preset(Config& c, const std::string& group, const std::string& name) {
  if (group == "hw") {
    bool on;
    if (name == "rtgs" || name == "edge-gpu") on = true;
    else if (name == "baseline") on = false;
    else throw ConfigError(fmt::format("unknown --hw preset '{}' (allowed: rtgs|baseline|edge-gpu)", name));
    c.tech.re_pe_pipelining = c.tech.rb_reuse = c.tech.wsu_pairing = c.tech.subtile_streaming =
        c.tech.gmu = on;
    c.tech.offload = name != "edge-gpu";  // edge-gpu: the SMs render and backpropagate
  } else if (group == "algo") {
    bool on;
    if (name == "rtgs") on = true;
    else if (name == "baseline") on = false;
    else throw ConfigError(fmt::format("unknown --algo preset '{}' (allowed: rtgs|baseline)", name));
    c.algo.adaptive_pruning = c.algo.dynamic_downsampling = on;
  } else {
    throw ConfigError(fmt::format("unknown preset group '{}'", group));
  }
}

std::string config_dump_yaml(const Config& cfg) {
  std::ostringstream os;
  os << "# rtgs-vp effective configuration (load with --config FILE)\n";
  for (const auto& [sec, desc] : config_sections()) {
    os << "\n# " << desc << "\n" << sec << ":\n";
    for (const auto& p : config_schema()) {
      if (p.section != sec) continue;
      std::string name = p.key.substr(sec.size() + 1);
      std::string val = config_get(cfg, p.key);
      std::string line = fmt::format("  {}: {}", name, val);
      os << fmt::format("{:<40} # {}{}{}\n", line, p.description, p.unit.empty() ? "" : " [",
                        p.unit.empty() ? "" : p.unit + "]");
    }
  }
  return os.str();
}

std::string config_reference_markdown() {
  auto esc = [](std::string t) {
    std::string o;
    for (char ch : t) { if (ch == '|') o += "\\|"; else o += ch; }
    return o;
  };
  std::ostringstream os;
  os << "# Configuration reference\n\n"
        "Generated by `rtgs-vp --config-reference` from `common/include/rtgs/common/config_schema.def`;\n"
        "a test fails when this page and the schema disagree. Set keys in a YAML/JSON file\n"
        "(`--config FILE`, nested `section: {key: value}` or dotted `section.key: value`) or on the\n"
        "command line (`--set section.key=value`, repeatable, applied last).\n";
  for (const auto& [sec, desc] : config_sections()) {
    os << "\n## `" << sec << "` - " << desc << "\n\n| key | default | allowed | unit | meaning |\n|---|---|---|---|---|\n";
    for (const auto& p : config_schema()) {
      if (p.section != sec) continue;
      os << "| `" << p.key << "` | " << p.default_text << " | " << esc(range_text(p)) << " | " << p.unit
         << " | " << esc(p.description) << " |\n";
    }
  }
  return os.str();
}

nlohmann::json config_to_json(const Config& cfg) {
  nlohmann::json j = nlohmann::json::object();
  Config& c = const_cast<Config&>(cfg);
  for (const auto& e : entries()) {
    const auto& p = e.info;
    auto& sec = j[p.section];
    std::string name = p.key.substr(p.section.size() + 1);
    switch (p.type) {
      case ParamType::Int: sec[name] = *static_cast<int*>(e.field(c)); break;
      case ParamType::Real: sec[name] = *static_cast<double*>(e.field(c)); break;
      case ParamType::Bool: sec[name] = *static_cast<bool*>(e.field(c)); break;
      case ParamType::Enum: sec[name] = *static_cast<std::string*>(e.field(c)); break;
    }
  }
  return j;
}

}  // namespace rtgs
