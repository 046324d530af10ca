#include "rtgs/common/log.hpp"

#include <cctype>
#include <mutex>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace rtgs::log {
namespace {

struct State {
  std::mutex mu;
  spdlog::level::level_enum default_level = spdlog::level::warn;
  std::vector<std::pair<std::string, spdlog::level::level_enum>> rules;
  std::function<std::string()> time_src;
  std::vector<spdlog::sink_ptr> sinks;
};

State& state() {
  static State s;
  return s;
}

class SimTimeFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg&, const std::tm&, spdlog::memory_buf_t& dest) override {
    std::string t = state().time_src ? state().time_src() : std::string("-");
    dest.append(t.data(), t.data() + t.size());
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<SimTimeFlag>(); }
};

std::unique_ptr<spdlog::formatter> make_formatter() {
  auto f = std::make_unique<spdlog::pattern_formatter>();
  f->add_flag<SimTimeFlag>('*').set_pattern("[%L %*] %n: %v");
  return f;
}

std::vector<spdlog::sink_ptr>& sinks_locked() {
  auto& s = state();
  if (s.sinks.empty()) {
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    sink->set_formatter(make_formatter());
    s.sinks.push_back(sink);
  }
  return s.sinks;
}

spdlog::level::level_enum parse_level(const std::string& t) {
  static const std::pair<const char*, spdlog::level::level_enum> names[] = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug}, {"info", spdlog::level::info},
      {"warn", spdlog::level::warn},   {"warning", spdlog::level::warn}, {"error", spdlog::level::err},
      {"off", spdlog::level::off}};
  for (auto& [n, l] : names)
    if (t == n) return l;
  throw LogSpecError(fmt::format("unknown log level '{}' (allowed: trace, debug, info, warn, error, off)", t));
}

std::string strip_digits(const std::string& s) {
  size_t e = s.size();
  while (e > 0 && std::isdigit(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(0, e);
}

bool matches(const std::string& pat, const std::string& name) {
  if (pat == name) return true;
  if (name.size() > pat.size() && name.compare(0, pat.size(), pat) == 0 && name[pat.size()] == '.') return true;
  size_t b = 0;
  while (b <= name.size()) {
    size_t e = name.find('.', b);
    if (e == std::string::npos) e = name.size();
    std::string comp = name.substr(b, e - b);
    if (comp == pat || strip_digits(comp) == pat) return true;
    b = e + 1;
  }
  return false;
}

spdlog::level::level_enum level_locked(const std::string& name) {
  auto& s = state();
  auto lvl = s.default_level;
  for (const auto& [pat, l] : s.rules)  // later rules win
    if (matches(pat, name)) lvl = l;
  return lvl;
}

}  // namespace

void configure(const std::string& spec) {
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mu);
  spdlog::level::level_enum def = spdlog::level::warn;
  std::vector<std::pair<std::string, spdlog::level::level_enum>> rules;
  size_t b = 0;
  while (b <= spec.size() && !spec.empty()) {
    size_t e = spec.find(',', b);
    if (e == std::string::npos) e = spec.size();
    std::string item = spec.substr(b, e - b);
    b = e + 1;
    if (item.empty()) continue;
    auto eq = item.find('=');
    if (eq == std::string::npos) {
      def = parse_level(item);
    } else {
      std::string name = item.substr(0, eq);
      if (name.empty()) throw LogSpecError(fmt::format("malformed log spec item '{}': expected name=level", item));
      rules.emplace_back(name, parse_level(item.substr(eq + 1)));
    }
  }
  s.default_level = def;
  s.rules = std::move(rules);
  spdlog::details::registry::instance().apply_all(
      [&](std::shared_ptr<spdlog::logger> l) { l->set_level(level_locked(l->name())); });
}

std::shared_ptr<spdlog::logger> get(const std::string& name) {
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mu);
  if (auto l = spdlog::get(name)) return l;
  auto& sk = sinks_locked();
  auto l = std::make_shared<spdlog::logger>(name, sk.begin(), sk.end());
  l->set_level(level_locked(name));
  l->flush_on(spdlog::level::warn);
  spdlog::register_logger(l);
  return l;
}

spdlog::level::level_enum level_for(const std::string& name) {
  std::lock_guard<std::mutex> lock(state().mu);
  return level_locked(name);
}

void set_time_source(std::function<std::string()> src) {
  std::lock_guard<std::mutex> lock(state().mu);
  state().time_src = std::move(src);
}

void set_file(const std::string& path) {
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mu);
  sinks_locked();
  if (path.empty()) return;
  auto fs = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, true);
  fs->set_formatter(make_formatter());
  s.sinks.push_back(fs);
  spdlog::details::registry::instance().apply_all(
      [&](std::shared_ptr<spdlog::logger> l) { l->sinks().push_back(fs); });
}

}  // namespace rtgs::log
