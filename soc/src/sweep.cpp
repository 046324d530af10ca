// rtgs-vp sweep (see sweep.hpp and docs/sweeps.md).
#include "rtgs/soc/sweep.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "rtgs/dataset/imgio.hpp"

#include "rtgs/common/config.hpp"

namespace fs = std::filesystem;

namespace rtgs::soc {
namespace assets {
std::string chartjs();
std::string sweep_template();
}  // namespace assets

namespace {

std::string where(const std::string& path, const YAML::Node& n) {
  return fmt::format("{}: line {}", path, n.Mark().line + 1);
}

// A scalar's text, or an error naming its line.
std::string scalar(const std::string& path, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) throw std::runtime_error(fmt::format("{}: {} must be a scalar", where(path, n), what));
  return n.Scalar();
}

std::vector<std::string> values(const std::string& path, const YAML::Node& n, const std::string& axis) {
  std::vector<std::string> v;
  if (n.IsScalar()) {
    v.push_back(n.Scalar());
  } else if (n.IsSequence()) {
    for (const auto& e : n) v.push_back(scalar(path, e, "a value of '" + axis + "'"));
  } else {
    throw std::runtime_error(fmt::format("{}: '{}' must be a list of values", where(path, n), axis));
  }
  if (v.empty()) throw std::runtime_error(fmt::format("{}: axis '{}' is empty", where(path, n), axis));
  return v;
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_=+./:,@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void write_file(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    os << text;
    if (!os) throw std::runtime_error(fmt::format("cannot write '{}'", tmp.string()));
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write '{}': {}", p.string(), ec.message()));
}

std::string read_file(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

bool on_path(const std::string& prog) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / prog).c_str(), X_OK) == 0) return true;
  return false;
}

// Runs argv (no shell); returns its exit status (127: could not start) and its stdout.
int run_process(const std::vector<std::string>& argv, std::string* out, bool last_raw = false) {
  std::string cmd;
  for (size_t i = 0; i < argv.size(); ++i)
    cmd += (cmd.empty() ? "" : " ") + (last_raw && i + 1 == argv.size() ? argv[i] : shell_quote(argv[i]));
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return 127;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0)
    if (out) out->append(buf, n);
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop(int sig) { g_stop_signal = sig; }

// Runs argv (GNU parallel) in a process group of its own, so that a terminal's Ctrl-C reaches
// only this process, which then stops the group in order: SIGTERM to parallel (no new jobs),
// again after 1 s (it passes SIGTERM to the running points), SIGKILL to the group after 60 s.
// `stopped_by`: the signal that stopped the sweep (0: none). Returns parallel's exit status.
int run_stoppable(const std::vector<std::string>& argv, int& stopped_by, const std::function<void()>& tick = {}) {
  struct sigaction sa{}, old_int{}, old_term{};
  sa.sa_handler = on_stop;  // no SA_RESTART: waitpid returns EINTR
  g_stop_signal = 0;
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  std::vector<char*> cargv;
  for (const auto& s : argv) cargv.push_back(const_cast<char*>(s.c_str()));
  cargv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execvp(cargv[0], cargv.data());
    ::_exit(127);
  }
  int status = 0, rc = 127;
  if (pid > 0) {
    ::setpgid(pid, pid);  // (both sides: no race with the exec)
    int sent = 0;
    auto since = std::chrono::steady_clock::now();
    for (;;) {
      // With a progress callback: poll, calling it about once a second.
      const pid_t w = ::waitpid(pid, &status, g_stop_signal || tick ? WNOHANG : 0);
      if (w == 0 && tick && !g_stop_signal) {
        tick();
        for (int k = 0; k < 50 && !g_stop_signal; ++k) {
          if (::waitpid(pid, &status, WNOHANG) == pid) {
            rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
            goto done;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        continue;
      }
      if (w == pid) {
        rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        break;
      }
      if (w < 0 && errno != EINTR) break;
      if (!g_stop_signal) continue;
      const auto now = std::chrono::steady_clock::now();
      if (sent == 0 || (sent == 1 && now - since > std::chrono::seconds(1))) {
        ::kill(pid, SIGTERM);
        ++sent;
        since = now;
      } else if (sent == 2 && now - since > std::chrono::seconds(60)) {
        ::kill(-pid, SIGKILL);
        ++sent;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
done:
  stopped_by = int(g_stop_signal);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  return rc;
}

// A run's own message in its output: the last line saying "error" (first: true; e.g.
// "rtgs-vp run: error: ..."), else its last line (CLI11's messages do not say "error").
std::pair<bool, std::string> run_message(const std::string& text) {
  std::stringstream ss(text);
  std::string line, err, last;
  while (std::getline(ss, line)) {
    if (line.find("error") != std::string::npos) err = line;
    if (line.find_first_not_of(" \t\r") != std::string::npos && line.rfind("Run with --help", 0) != 0) last = line;
  }
  return err.empty() ? std::make_pair(false, last) : std::make_pair(true, err);
}

// sweep.csv's per-unit columns from report.json's `units`: for each unit kind its utilisation
// and stall share (busy resp. stalled cycles over busy + stalled + idle, summed over its
// instances), bytes moved, energy (J) and area (mm2); the energy of each memory level.
std::map<std::string, std::string> unit_columns(const nlohmann::json& units) {
  std::map<std::string, std::string> c;
  auto num = [](double v) { return fmt::format("{:.6g}", v); };
  for (const char* kind : {"wsu", "re", "gmu", "stage_buffer", "pe", "merging_tree", "pose_unit"}) {
    if (!units.contains(kind)) continue;
    const nlohmann::json& u = units[kind];
    double busy = 0, stall = 0, all = 0, bytes = 0;
    auto add = [&](const nlohmann::json& x) {
      if (!x.contains("activity")) return;
      const auto& a = x["activity"];
      const double b = a.value("busy_cycles", 0.0);
      const double s = a.value("stall_input_cycles", 0.0) + a.value("stall_memory_cycles", 0.0) + a.value("stall_output_cycles", 0.0);
      busy += b;
      stall += s;
      all += b + s + a.value("idle_cycles", 0.0);
      bytes += x.value("bytes", 0.0);
    };
    if (u.is_array()) for (const auto& x : u) add(x);
    else add(u);
    const std::string k = std::string("unit.") + kind;
    if (all > 0) {
      c[k + ".utilisation"] = num(busy / all);
      c[k + ".stall"] = num(stall / all);
    }
    c[k + ".bytes"] = num(bytes);
    if (units.contains("energy") && units["energy"].contains("by_unit") && units["energy"]["by_unit"].contains(kind))
      c[k + ".energy_j"] = num(units["energy"]["by_unit"][kind].value("total_j", 0.0));
    if (units.contains("area") && units["area"].contains("units") && units["area"]["units"].contains(kind))
      c[k + ".area_mm2"] = num(units["area"]["units"][kind].value("area_mm2", 0.0));
  }
  if (units.contains("energy") && units["energy"].contains("by_level"))
    for (const auto& [lvl, v] : units["energy"]["by_level"].items())
      if (v.is_number()) c["energy." + lvl] = num(v.get<double>());
  return c;
}

// `n` of the grid's points, drawn with `seed`: "random" (uniform, without replacement) or "lhs"
// (a Latin hypercube over the axes: each axis' values are covered in n equal strata, as evenly
// as its length allows; duplicates are replaced by random other points). Grid order is kept.
std::vector<size_t> sample_points(const std::vector<SweepPoint>& pts, size_t n, uint64_t seed, const std::string& method) {
  std::mt19937_64 rng(seed);
  std::vector<size_t> order(pts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::set<size_t> chosen;
  if (method == "lhs" && !pts.empty()) {
    const auto& sizes = pts[0].sizes;
    std::vector<size_t> stride(sizes.size(), 1);  // the product index of a value pick
    for (size_t a = sizes.size(); a-- > 1;) stride[a - 1] = stride[a] * sizes[a];
    std::vector<std::vector<size_t>> perm(sizes.size());
    for (auto& p : perm) {
      p.resize(n);
      for (size_t j = 0; j < n; ++j) p[j] = j;
      std::shuffle(p.begin(), p.end(), rng);
    }
    std::map<size_t, size_t> at;  // product index -> position in pts (a where: may have left points out)
    for (size_t i = 0; i < pts.size(); ++i) {
      size_t idx = 0;
      for (size_t a = 0; a < sizes.size(); ++a) idx += pts[i].pick[a] * stride[a];
      at[idx] = i;
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (size_t j = 0; j < n; ++j) {
      size_t idx = 0;
      for (size_t a = 0; a < sizes.size(); ++a)
        idx += std::min(sizes[a] - 1, size_t((double(perm[a][j]) + u(rng)) / double(n) * double(sizes[a]))) * stride[a];
      if (auto it = at.find(idx); it != at.end()) chosen.insert(it->second);
    }
  }
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i : order) {
    if (chosen.size() >= n) break;
    chosen.insert(i);
  }
  return {chosen.begin(), chosen.end()};
}

// A point's name: 16 hex digits of a 64-bit FNV-1a hash of its arguments.
std::string point_key(const SweepPoint& p) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& a : p.args) {
    for (unsigned char c : a) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0u) * 1099511628211ull;  // argument separator
  }
  return fmt::format("{:016x}", h);
}

// A point is done when its command exited 0 and left a readable report.
bool point_done(const fs::path& dir) {
  if (!fs::exists(dir / "status") || read_file(dir / "status").rfind("0", 0) != 0) return false;
  try {
    return nlohmann::json::parse(read_file(dir / "run" / "report.json")).contains("summary");
  } catch (const std::exception&) {
    return false;
  }
}

std::string summary_text(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) return fmt::format("{:.9g}", v.get<double>());
  return v.dump();
}

void draw_pareto(const fs::path& file, const std::vector<std::array<double, 3>>& pts) {
  // Modelled FPS (y) against energy per frame (x, mJ), coloured by ATE (blue low, red high).
  const int W = 900, H = 620, L = 100, R = 30, T = 60, B = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto text = [&](const std::string& s, cv::Point p, double scale = 0.5) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  };
  text("modelled FPS (tracking) vs energy per frame, colour = ATE", {L, 25}, 0.6);
  if (pts.empty()) {
    text("no point has modelled figures", {L, H / 2}, 0.7);
  } else {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, a0 = 1e300, a1 = -1e300;
    for (const auto& p : pts) {
      x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]), y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
      if (std::isfinite(p[2])) a0 = std::min(a0, p[2]), a1 = std::max(a1, p[2]);
    }
    const double dx = x1 > x0 ? (x1 - x0) * 0.08 : std::max(1e-9, std::abs(x0) * 0.1 + 1e-9);
    const double dy = y1 > y0 ? (y1 - y0) * 0.08 : std::max(1e-9, std::abs(y0) * 0.1 + 1e-9);
    x0 -= dx, x1 += dx, y0 = std::max(0.0, y0 - dy), y1 += dy;
    const auto px = [&](double x, double y) {
      return cv::Point(int(L + (x - x0) / (x1 - x0) * (W - L - R)), int(H - B - (y - y0) / (y1 - y0) * (H - T - B)));
    };
    cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(160, 160, 160));
    for (int k = 0; k <= 4; ++k) {
      const double x = x0 + (x1 - x0) * k / 4, y = y0 + (y1 - y0) * k / 4;
      text(fmt::format("{:.3g}", x), {px(x, y0).x - 15, H - B + 20}, 0.45);
      text(fmt::format("{:.3g}", y), {10, px(x0, y).y + 5}, 0.45);
    }
    text("energy per frame (mJ)", {W / 2 - 80, H - 20}, 0.55);
    text("FPS", {L + 6, T + 18}, 0.55);
    // Pareto front: no other point has more FPS for less energy.
    std::vector<std::array<double, 3>> front;
    for (const auto& p : pts) {
      bool dominated = false;
      for (const auto& q : pts)
        if (q[0] <= p[0] && q[1] >= p[1] && (q[0] < p[0] || q[1] > p[1])) dominated = true;
      if (!dominated) front.push_back(p);
    }
    std::sort(front.begin(), front.end());
    for (size_t i = 1; i < front.size(); ++i)
      cv::line(img, px(front[i - 1][0], front[i - 1][1]), px(front[i][0], front[i][1]), cv::Scalar(120, 120, 120), 1,
               cv::LINE_AA);
    for (const auto& p : pts) {
      const double t = std::isfinite(p[2]) && a1 > a0 ? (p[2] - a0) / (a1 - a0) : 0.0;
      const cv::Scalar c = std::isfinite(p[2]) ? cv::Scalar(220 - 180 * t, 110 - 60 * t, 40 + 200 * t)
                                               : cv::Scalar(136, 136, 136);
      cv::circle(img, px(p[0], p[1]), 6, c, cv::FILLED, cv::LINE_AA);
    }
    if (a1 >= a0) text(fmt::format("ATE {:.2f} cm (blue) .. {:.2f} cm (red); line: Pareto front", a0 * 100, a1 * 100), {L, 48}, 0.5);
  }
  if (!imgio::imwrite(file.string(), img)) throw std::runtime_error(fmt::format("cannot write '{}'", file.string()));
}

}  // namespace

namespace {
// A grid's where: constraint over its axes: comparisons (==, !=, <, <=, >, >=) of an axis name
// with a value (a number, true / false, a bare or quoted word), combined with and, or, not and
// parentheses. Numbers compare as numbers, anything else as text (== and != only).
class WhereExpr {
 public:
  WhereExpr(std::string text, std::vector<std::string> axes) : s_(std::move(text)), axes_(std::move(axes)) {
    pos_ = 0;
    node_ = parse_or();
    skip();
    if (pos_ != s_.size()) fail("unexpected '" + s_.substr(pos_, 12) + "'");
  }
  bool eval(const std::map<std::string, std::string>& v) const { return eval(node_, v); }

 private:
  struct Node {
    std::string op;       // or, and, not, ==, !=, <, <=, >, >=
    std::string name, value;
    int a = -1, b = -1;
  };
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(fmt::format("where: '{}': {} at column {}", s_, why, pos_ + 1));
  }
  void skip() { while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_; }
  bool word(const char* w) {
    skip();
    const size_t n = std::strlen(w);
    if (s_.compare(pos_, n, w) == 0 && (pos_ + n == s_.size() || !std::isalnum(static_cast<unsigned char>(s_[pos_ + n])))) {
      pos_ += n;
      return true;
    }
    return false;
  }
  std::string token() {  // an identifier, a number or a word; or a quoted string
    skip();
    if (pos_ < s_.size() && (s_[pos_] == '\'' || s_[pos_] == '"')) {
      const char q = s_[pos_++];
      const size_t e = s_.find(q, pos_);
      if (e == std::string::npos) fail("unterminated string");
      std::string t = s_.substr(pos_, e - pos_);
      pos_ = e + 1;
      return t;
    }
    const size_t b = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || std::strchr("._-+x", s_[pos_]))) ++pos_;
    if (pos_ == b) fail("expected an axis name or a value");
    return s_.substr(b, pos_ - b);
  }
  int add(Node n) {
    nodes_.push_back(std::move(n));
    return int(nodes_.size()) - 1;
  }
  int parse_or() {
    int l = parse_and();
    while (word("or")) l = add({"or", "", "", l, parse_and()});
    return l;
  }
  int parse_and() {
    int l = parse_not();
    while (word("and")) l = add({"and", "", "", l, parse_not()});
    return l;
  }
  int parse_not() {
    if (word("not")) return add({"not", "", "", parse_not(), -1});
    skip();
    if (pos_ < s_.size() && s_[pos_] == '(') {
      ++pos_;
      const int e = parse_or();
      skip();
      if (pos_ >= s_.size() || s_[pos_] != ')') fail("expected ')'");
      ++pos_;
      return e;
    }
    const std::string name = token();
    if (std::find(axes_.begin(), axes_.end(), name) == axes_.end()) fail("'" + name + "' is not an axis of the grid");
    skip();
    std::string op;
    for (const char* o : {"==", "!=", "<=", ">=", "<", ">"})
      if (s_.compare(pos_, std::strlen(o), o) == 0) {
        op = o;
        break;
      }
    if (op.empty()) fail("expected a comparison (==, !=, <, <=, >, >=)");
    pos_ += op.size();
    return add({op, name, token()});
  }
  static bool number(const std::string& t, double& x) {
    char* e = nullptr;
    x = std::strtod(t.c_str(), &e);
    return !t.empty() && e && *e == '\0';
  }
  bool eval(int i, const std::map<std::string, std::string>& v) const {
    const Node& n = nodes_[size_t(i)];
    if (n.op == "or") return eval(n.a, v) || eval(n.b, v);
    if (n.op == "and") return eval(n.a, v) && eval(n.b, v);
    if (n.op == "not") return !eval(n.a, v);
    const std::string& have = v.at(n.name);
    double x, y;
    if (number(have, x) && number(n.value, y)) {
      if (n.op == "==") return x == y;
      if (n.op == "!=") return x != y;
      if (n.op == "<") return x < y;
      if (n.op == "<=") return x <= y;
      if (n.op == ">") return x > y;
      return x >= y;
    }
    if (n.op == "==") return have == n.value;
    if (n.op == "!=") return have != n.value;
    throw std::runtime_error(fmt::format("where: '{}': {} {} {} compares text", s_, n.name, n.op, n.value));
  }
  std::string s_;
  std::vector<std::string> axes_;
  size_t pos_ = 0;
  std::vector<Node> nodes_;
  int node_ = -1;
};
}  // namespace

std::vector<SweepPoint> expand_grid(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(fmt::format("cannot read the grid '{}'", path));
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(fmt::format("{}: line {}: malformed YAML: {}", path, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw std::runtime_error(fmt::format("{}: the grid must be a mapping with run:, set:, hw:, algo:", path));
  std::vector<std::string> run_args;
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;  // in expansion order
  std::vector<std::string> hw, algo;
  std::vector<std::pair<std::string, std::vector<std::string>>> arg_axes;  // args: run option -> values
  std::vector<std::vector<std::string>> zips;  // zip: groups of keys that vary together
  std::string where_text;                      // where: the constraint on the points
  YAML::Node where_node;
  // A configuration key and its values (set:, zip:), each value checked against the schema.
  auto key_values = [&](const auto& s) {
    const std::string k = scalar(path, s.first, "a configuration key");
    auto vals = values(path, s.second, k);
    for (size_t i = 0; i < vals.size(); ++i) {
      Config probe;
      try {
        config_set(probe, k, vals[i]);
      } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}: {}", where(path, s.second.IsSequence() ? s.second[i] : s.second), e.what()));
      }
    }
    return std::make_pair(k, std::move(vals));
  };
  for (const auto& kv : root) {
    const std::string key = scalar(path, kv.first, "a key");
    const YAML::Node& v = kv.second;
    if (key == "run") {
      if (!v.IsSequence()) throw std::runtime_error(fmt::format("{}: run: must be a list of arguments", where(path, v)));
      for (const auto& e : v) {
        const std::string s = scalar(path, e, "a run: argument");
        if (s == "--out" || s.rfind("--out=", 0) == 0)
          throw std::runtime_error(fmt::format("{}: run: --out is set by the sweep (DIR/points/KEY/run)", where(path, e)));
        run_args.push_back(s);
      }
    } else if (key == "set") {
      if (!v.IsMap()) throw std::runtime_error(fmt::format("{}: set: must map configuration keys to lists of values", where(path, v)));
      for (const auto& s : v) {
        auto [k, vals] = key_values(s);
        axes.emplace_back(k, std::move(vals));
      }
    } else if (key == "where") {
      where_text = scalar(path, v, "a where: expression");
      where_node = v;
    } else if (key == "zip") {  // configuration keys whose values go together (one axis of the product)
      if (!v.IsMap() || v.size() < 2)
        throw std::runtime_error(fmt::format("{}: zip: must map two or more configuration keys to lists of values "
                                             "of one length", where(path, v)));
      std::vector<std::string> group;
      size_t len = 0;
      std::string first;
      for (const auto& s : v) {
        auto [k, vals] = key_values(s);
        if (group.empty()) {
          len = vals.size();
          first = k;
        } else if (vals.size() != len) {
          throw std::runtime_error(fmt::format("{}: zip: {} has {} values but {} has {}: zipped keys need one length",
                                               where(path, s.first), k, vals.size(), first, len));
        }
        group.push_back(k);
        axes.emplace_back(k, std::move(vals));
      }
      zips.push_back(std::move(group));
    } else if (key == "args") {  // run arguments as axes: `--size: [64x48, 160x120]`
      if (!v.IsMap()) throw std::runtime_error(fmt::format("{}: args: must map run options to lists of values", where(path, v)));
      static const std::set<std::string> kRunAxes = {"--size", "--seed", "--frames", "--dataset", "--stride",
                                                     "--intrinsics", "--depth-scale", "--init-map", "--engine"};
      for (const auto& s : v) {
        const std::string opt = scalar(path, s.first, "a run option");
        if (!kRunAxes.count(opt))
          throw std::runtime_error(fmt::format("{}: args: '{}' cannot be an axis (allowed: --size, --seed, --frames, "
                                               "--dataset, --stride, --intrinsics, --depth-scale, --init-map, --engine)",
                                               where(path, s.first), opt));
        arg_axes.emplace_back(opt, values(path, s.second, opt));
      }
    } else if (key == "hw" || key == "algo") {
      auto vals = values(path, v, key);
      for (size_t i = 0; i < vals.size(); ++i) {
        Config probe;
        try {
          config_apply_preset(probe, key, vals[i]);
        } catch (const std::exception& e) {
          throw std::runtime_error(fmt::format("{}: {}", where(path, v.IsSequence() ? v[i] : v), e.what()));
        }
      }
      (key == "hw" ? hw : algo) = std::move(vals);
    } else {
      throw std::runtime_error(
          fmt::format("{}: unknown grid key '{}' (allowed: run, args, set, zip, where, hw, algo)", where(path, kv.first), key));
    }
  }
  for (const auto& [opt, vals] : arg_axes) {
    if (std::find(run_args.begin(), run_args.end(), opt) != run_args.end())
      throw std::runtime_error(fmt::format("{}: args: {} is also in run: (give it in one place)", path, opt));
    axes.emplace_back(opt.substr(2), vals);  // the axis is named without the dashes
  }
  if (!algo.empty()) axes.insert(axes.begin(), {"algo", algo});
  if (!hw.empty()) axes.insert(axes.begin(), {"hw", hw});
  // The product's dimensions: one per axis, except that a zip group's keys share one.
  std::vector<std::vector<size_t>> dims;  // the axes of each dimension
  std::map<std::string, size_t> dim_of_zip;
  for (size_t a = 0; a < axes.size(); ++a) {
    const std::vector<std::string>* group = nullptr;
    for (const auto& z : zips)
      if (std::find(z.begin(), z.end(), axes[a].first) != z.end()) group = &z;
    if (group) {
      auto [it, fresh] = dim_of_zip.try_emplace(group->front(), dims.size());
      if (fresh) dims.emplace_back();
      dims[it->second].push_back(a);
    } else {
      dims.push_back({a});
    }
  }
  for (size_t a = 0; a < axes.size(); ++a)
    for (size_t b = a + 1; b < axes.size(); ++b)
      if (axes[a].first == axes[b].first)
        throw std::runtime_error(fmt::format("{}: '{}' is an axis twice (set: and zip:?)", path, axes[a].first));
  size_t n = 1;
  for (const auto& d : dims) {
    n *= axes[d.front()].second.size();
    if (n > 100000) throw std::runtime_error(fmt::format("{}: the grid has more than 100000 points", path));
  }
  std::unique_ptr<WhereExpr> constraint;
  if (!where_text.empty()) {
    std::vector<std::string> names;
    for (const auto& ax : axes) names.push_back(ax.first);
    try {
      constraint = std::make_unique<WhereExpr>(where_text, names);
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("{}: {}", where(path, where_node), e.what()));
    }
  }
  std::vector<SweepPoint> points;
  for (size_t i = 0; i < n; ++i) {
    SweepPoint p;
    p.args = {"--quiet"};
    size_t rest = i;
    std::vector<size_t> pick(axes.size()), dpick(dims.size());
    for (size_t d = dims.size(); d-- > 0;) {  // the last dimension varies fastest
      const size_t len = axes[dims[d].front()].second.size();
      dpick[d] = rest % len;
      rest /= len;
      for (size_t a : dims[d]) pick[a] = dpick[d];
    }
    Config cfg;
    for (size_t a = 0; a < axes.size(); ++a) {
      const auto& [k, v] = axes[a];
      p.axes.emplace_back(k, v[pick[a]]);
      if (k == "hw" || k == "algo") {
        p.args.insert(p.args.end(), {"--" + k, v[pick[a]]});
        config_apply_preset(cfg, k, v[pick[a]]);
      }
    }
    std::vector<std::string> point_run_args;  // the args: axes' values, after `run`
    for (size_t a = 0; a < axes.size(); ++a) {
      const auto& [k, v] = axes[a];
      if (k == "hw" || k == "algo") continue;
      if (a >= axes.size() - arg_axes.size()) {
        point_run_args.insert(point_run_args.end(), {"--" + k, v[pick[a]]});
        continue;
      }
      p.args.insert(p.args.end(), {"--set", k + "=" + v[pick[a]]});
      config_set(cfg, k, v[pick[a]]);
    }
    if (constraint) {
      std::map<std::string, std::string> vals(p.axes.begin(), p.axes.end());
      bool keep;
      try {
        keep = constraint->eval(vals);
      } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}: {}", where(path, where_node), e.what()));
      }
      if (!keep) continue;  // (a point the constraint leaves out is not validated either)
    }
    try {
      config_validate(cfg);
    } catch (const std::exception& e) {
      std::string desc;
      for (const auto& [k, v] : p.axes) desc += (desc.empty() ? "" : ", ") + k + "=" + v;
      throw std::runtime_error(fmt::format("{}: point {} ({}): {}", path, i, desc, e.what()));
    }
    p.args.push_back("run");
    p.args.insert(p.args.end(), run_args.begin(), run_args.end());
    p.args.insert(p.args.end(), point_run_args.begin(), point_run_args.end());
    p.pick = dpick;
    for (const auto& d : dims) p.sizes.push_back(axes[d.front()].second.size());
    p.threads = int(cfg.sim.threads);
    for (size_t r = 0; r + 1 < run_args.size(); ++r)  // a --set sim.threads=N among the run: arguments
      if (run_args[r] == "--set" && run_args[r + 1].rfind("sim.threads=", 0) == 0)
        p.threads = std::max(1, std::atoi(run_args[r + 1].c_str() + 12));
    points.push_back(std::move(p));
  }
  if (points.empty()) throw std::runtime_error(fmt::format("{}: where: '{}' leaves no point of the grid", path, where_text));
  return points;
}

namespace {
int collect_points(const std::string& dir_s, bool quiet, const std::vector<std::string>* keys);
}

int collect_sweep(const std::string& dir_s, bool quiet) { return collect_points(dir_s, quiet, nullptr); }

namespace {
// The rows of `keys` (the current grid's points, in its order), or of every point folder
// (points/index.txt's order first: the last grid run here, then the others by name).
int collect_points(const std::string& dir_s, bool quiet, const std::vector<std::string>* keys) {
  const fs::path dir(dir_s), pts_dir = dir / "points";
  if (!fs::is_directory(pts_dir)) {
    std::fprintf(stderr, "rtgs-vp sweep: error: --collect: '%s' holds no sweep (no points/ folder)\n", dir_s.c_str());
    return 2;
  }
  std::vector<fs::path> pdirs;
  if (keys) {
    for (const auto& k : *keys)
      if (fs::exists(pts_dir / k / "point.json")) pdirs.push_back(pts_dir / k);
  } else {
    std::set<fs::path> seen;
    if (fs::exists(pts_dir / "index.txt")) {
      std::stringstream ss(read_file(pts_dir / "index.txt"));
      size_t i;
      std::string k;
      while (ss >> i >> k)
        if (fs::exists(pts_dir / k / "point.json") && seen.insert(pts_dir / k).second) pdirs.push_back(pts_dir / k);
    }
    std::vector<fs::path> rest;
    for (const auto& e : fs::directory_iterator(pts_dir))
      if (e.is_directory() && fs::exists(e.path() / "point.json") && !seen.count(e.path())) rest.push_back(e.path());
    std::sort(rest.begin(), rest.end());
    pdirs.insert(pdirs.end(), rest.begin(), rest.end());
  }
  std::vector<std::string> axis_names, names;
  std::set<std::string> summary_keys, unit_keys;
  struct Row {
    std::map<std::string, std::string> axes, summary, units;
    std::string status, error;
  };
  std::vector<Row> rows;
  for (const auto& pd : pdirs) {
    Row r;
    nlohmann::json pj;
    try {
      pj = nlohmann::json::parse(read_file(pd / "point.json"));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp sweep: error: %s: %s\n", (pd / "point.json").c_str(), e.what());
      return 2;
    }
    for (const auto& a : pj.at("axes")) {
      const std::string k = a.at(0).get<std::string>();
      r.axes[k] = a.at(1).get<std::string>();
      if (std::find(axis_names.begin(), axis_names.end(), k) == axis_names.end()) axis_names.push_back(k);
    }
    if (!fs::exists(pd / "status")) {
      r.status = "pending";
    } else {
      const std::string st = read_file(pd / "status");
      const std::string code = st.substr(0, st.find('\n'));
      // 130 / 143: the point was stopped (the sweep or its point got SIGINT / SIGTERM), not failed.
      r.status = code == "0" ? "ok" : code == "130" || code == "143" ? "interrupted" : "failed";
      if (r.status == "failed") r.error = "exit status " + code;
      if (r.status == "interrupted")
        r.error = std::string("the sweep or the point was stopped by ") + (code == "130" ? "SIGINT" : "SIGTERM") +
                  " before the point finished; a re-run runs it";
    }
    if (fs::exists(pd / "run" / "report.json")) {
      try {
        const auto rep = nlohmann::json::parse(read_file(pd / "run" / "report.json"));
        for (const auto& [k, v] : rep.at("summary").items()) {
          if (k == "error") continue;
          summary_keys.insert(k);
          r.summary[k] = summary_text(v);
        }
        if (rep.contains("units") && rep["units"].is_object())
          for (auto& [k, v] : unit_columns(rep["units"])) {
            unit_keys.insert(k);
            r.units[k] = v;
          }
        if (rep.at("summary").contains("error")) r.error = rep["summary"]["error"].get<std::string>();
      } catch (const std::exception& e) {
        if (r.status == "ok") r.status = "failed";
        r.error = std::string("unreadable report.json: ") + e.what();
      }
    }
    if (r.status == "failed" && fs::exists(pd / "stderr.log")) {
      const auto [said_error, m] = run_message(read_file(pd / "stderr.log"));
      if (said_error) r.error = m;
      else if (!m.empty()) r.error = m + " (" + r.error + ")";
    }
    rows.push_back(std::move(r));
  }
  std::string csv;
  std::vector<std::string> header(axis_names);
  // A summary key that is also an axis name (e.g. hw) gets a "summary." prefix.
  for (const auto& k : summary_keys)
    header.push_back(std::find(axis_names.begin(), axis_names.end(), k) != axis_names.end() ? "summary." + k : k);
  // sweep.csv also carries the per-unit columns (unit_columns); sweep.html's table does not.
  std::vector<std::string> csv_header(header);
  csv_header.insert(csv_header.end(), unit_keys.begin(), unit_keys.end());
  header.push_back("status");
  header.push_back("error");
  csv_header.push_back("status");
  csv_header.push_back("error");
  for (size_t i = 0; i < csv_header.size(); ++i) csv += (i ? "," : "") + csv_field(csv_header[i]);
  csv += "\n";
  nlohmann::json jrows = nlohmann::json::array(), jpoints = nlohmann::json::array();
  std::vector<std::array<double, 3>> pareto;
  size_t ok = 0, failed = 0, pending = 0, interrupted = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Row& row = rows[r];
    std::vector<std::string> f;
    for (const auto& a : axis_names) f.push_back(row.axes.count(a) ? row.axes.at(a) : "");
    for (const auto& k : summary_keys) f.push_back(row.summary.count(k) ? row.summary.at(k) : "");
    std::vector<std::string> fc(f);
    for (const auto& k : unit_keys) fc.push_back(row.units.count(k) ? row.units.at(k) : "");
    f.push_back(row.status);
    f.push_back(row.error);
    fc.push_back(row.status);
    fc.push_back(row.error);
    for (size_t i = 0; i < fc.size(); ++i) csv += (i ? "," : "") + csv_field(fc[i]);
    csv += "\n";
    jrows.push_back(f);
    jpoints.push_back(pdirs[r].filename().string());
    ok += row.status == "ok";
    failed += row.status == "failed";
    pending += row.status == "pending";
    interrupted += row.status == "interrupted";
    const auto num = [&](const char* k) {
      auto it = row.summary.find(k);
      return it == row.summary.end() || it->second.empty() ? NAN : std::atof(it->second.c_str());
    };
    const double e = num("modelled_energy_per_frame_j"), fps = num("modelled_fps_tracking");
    if (row.status == "ok" && std::isfinite(e) && std::isfinite(fps)) pareto.push_back({e * 1e3, fps, num("ate_rmse_m")});
  }
  try {
    write_file(dir / "sweep.csv", csv);
    draw_pareto(dir / "pareto.png", pareto);
    nlohmann::json d = {{"dir", fs::absolute(dir).string()}, {"header", header}, {"rows", jrows}, {"points", jpoints},
                        {"axes", axis_names}};
    std::string data = d.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    for (size_t p = 0; (p = data.find("</", p)) != std::string::npos; p += 3) data.replace(p, 2, "<\\/");
    std::string page = assets::sweep_template();
    page.replace(page.find("/*@CHARTJS@*/"), 13, assets::chartjs());
    page.replace(page.find("/*@DATA@*/"), 10, data);
    write_file(dir / "sweep.html", page);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp sweep: error: %s\n", e.what());
    return 1;
  }
  if (!quiet)
    std::printf("rtgs-vp sweep: %zu points: %zu ok, %zu failed, %zu pending%s -> %s, %s, %s\n", rows.size(), ok, failed,
                pending, interrupted ? fmt::format(", {} interrupted", interrupted).c_str() : "",
                (dir / "sweep.csv").c_str(), (dir / "pareto.png").c_str(), (dir / "sweep.html").c_str());
  if (pending > 0 && !quiet)
    std::printf("rtgs-vp sweep: %zu point(s) have no exit status yet (still running, or killed before the end)\n", pending);
  return failed > 0 || pending > 0 || interrupted > 0 ? 1 : 0;
}
}  // namespace

int run_sweep(const SweepArgs& a) {
  if (!a.collect.empty()) return collect_sweep(a.collect, a.quiet);
  if (a.grid.empty() || a.out.empty()) {
    std::fprintf(stderr, "rtgs-vp sweep: error: needs --grid GRID.yaml and --out DIR (or --collect DIR)\n");
    return 2;
  }
  std::vector<SweepPoint> points;
  try {
    points = expand_grid(a.grid);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp sweep: error: %s\n", e.what());
    return 2;
  }
  if (a.sample > 0) {
    if (a.sample > points.size()) {
      std::fprintf(stderr, "rtgs-vp sweep: error: --sample %zu: the grid has only %zu points\n", a.sample, points.size());
      return 2;
    }
    if (a.sample_method != "lhs" && a.sample_method != "random") {
      std::fprintf(stderr, "rtgs-vp sweep: error: --sample-method '%s': expected lhs or random\n", a.sample_method.c_str());
      return 2;
    }
    std::vector<SweepPoint> drawn;
    for (size_t i : sample_points(points, a.sample, a.sample_seed, a.sample_method)) drawn.push_back(points[i]);
    points = std::move(drawn);
  }
  const std::string tool = a.executor == "slurm" ? "sbatch" : "parallel";
  if (!on_path(tool)) {
    std::fprintf(stderr, "rtgs-vp sweep: error: --executor %s needs '%s' on PATH (Debian: %s)\n", a.executor.c_str(),
                 tool.c_str(), a.executor == "slurm" ? "slurm-client" : "parallel");
    return 2;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    std::fprintf(stderr, "rtgs-vp sweep: error: cannot find the rtgs-vp binary: %s\n", ec.message().c_str());
    return 1;
  }
  const fs::path dir = fs::absolute(a.out);
  const fs::path cwd = fs::current_path();
  // Points are named by their arguments' content (point_key): a grid that gains values or axes
  // finds the points it shares with an earlier run done, and a point's folder cannot hold
  // another point's run. The current grid's index of each point is in points/index.txt.
  std::vector<std::string> keys;
  for (const auto& p : points) keys.push_back(point_key(p));
  // Before anything is written or launched, every point that will run is checked by the binary
  // itself (`run --dry-run`: its configuration, sequence, map, output folder): a bad `run:`
  // argument is an error naming the point and the run's message, exit 2.
  std::vector<size_t> todo;  // the points not done before, in grid order
  for (size_t i = 0; i < points.size(); ++i) {
    const fs::path pd = dir / "points" / keys[i];
    if (point_done(pd)) continue;
    todo.push_back(i);
    std::vector<std::string> argv = {self.string()};
    argv.insert(argv.end(), points[i].args.begin(), points[i].args.end());
    argv.insert(argv.end(), {"--out", (pd / "run").string(), "--dry-run"});
    std::string msg;
    argv.push_back("2>&1");  // (run_process goes through the shell: the run's message with its output)
    const int rc = run_process(argv, &msg, /*last_raw=*/true);
    if (a.dry_run) {
      std::string axes;
      for (const auto& [k, v] : points[i].axes) axes += (axes.empty() ? "" : " ") + k + "=" + v;
      std::printf("point %zu %s  %-40s %s\n", i, keys[i].c_str(), axes.c_str(), rc == 0 ? "ok" : "BAD");
    }
    if (rc != 0) {
      std::string args;
      for (const auto& s : points[i].args) args += (args.empty() ? "" : " ") + s;
      std::fprintf(stderr, "rtgs-vp sweep: error: point %zu (%s) would fail: %s\nrtgs-vp sweep: nothing launched, "
                   "nothing written\n", i, args.c_str(), run_message(msg).second.c_str());
      return 2;
    }
  }
  if (a.dry_run) {
    std::printf("rtgs-vp sweep: dry run: %zu points, %zu to run, all checked; nothing launched, nothing written\n",
                points.size(), todo.size());
    return 0;
  }
  std::vector<size_t> pending;
  try {
    fs::create_directories(dir / "points");
    write_file(dir / "grid.yaml", read_file(a.grid));
    std::string index;
    for (size_t i = 0; i < points.size(); ++i) index += fmt::format("{} {}\n", i, keys[i]);
    write_file(dir / "points" / "index.txt", index);
    for (size_t i : todo) {  // (the points done before keep their folders as they are)
      const fs::path pd = dir / "points" / keys[i];
      fs::create_directories(pd);
      pending.push_back(i);
      std::string cmd = shell_quote(self.string());
      for (const auto& s : points[i].args) cmd += " " + shell_quote(s);
      cmd += " --out " + shell_quote((pd / "run").string());
      nlohmann::json pj = {{"index", i}, {"key", keys[i]}, {"axes", nlohmann::json::array()}, {"args", points[i].args},
                           {"command", cmd}};
      for (const auto& [k, v] : points[i].axes) pj["axes"].push_back({k, v});
      write_file(pd / "point.json", pj.dump(2) + "\n");
      // Run from the folder the sweep was started in (relative paths of the grid's run: arguments
      // mean what they meant there). A point stopped by SIGTERM / SIGINT passes SIGINT on to its
      // run (which then writes what it finished) and records 143 / 130: "interrupted".
      const std::string q = shell_quote(pd.string());
      write_file(pd / "command.sh",
                 fmt::format("#!/usr/bin/env bash\n# point {} of the sweep in {} (written by rtgs-vp sweep)\n"
                             "point={}\ncd {} || exit 1\nrm -rf \"$point/status\" \"$point/run\"\n"
                             "finish() {{ echo \"$1\" > \"$point/status.tmp\" && mv \"$point/status.tmp\" \"$point/status\"; exit \"$1\"; }}\n"
                             "stop() {{ kill -INT \"$run\" 2>/dev/null; wait \"$run\"; finish \"$1\"; }}\n"
                             "trap 'stop 143' TERM\ntrap 'stop 130' INT\n"
                             "{} >\"$point/stdout.log\" 2>\"$point/stderr.log\" &\nrun=$!\nwait $run\nfinish $?\n",
                             keys[i], dir.string(), q, shell_quote(cwd.string()), cmd));
      fs::permissions(pd / "command.sh", fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                      fs::perm_options::add);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtgs-vp sweep: error: %s\n", e.what());
    return 1;
  }
  if (!a.quiet)
    std::printf("rtgs-vp sweep: %zu points, %zu done before, %zu to run (%s) in %s\n", points.size(),
                points.size() - pending.size(), pending.size(), a.executor.c_str(), dir.c_str());
  if (a.executor == "slurm") {
    if (pending.empty()) return collect_points(dir.string(), a.quiet, &keys);
    std::string list;
    int cpus = a.cpus_per_task;
    for (size_t i : pending) {
      list += (list.empty() ? "" : ",") + std::to_string(i);
      if (a.cpus_per_task == 0) cpus = std::max(cpus, points[i].threads);
    }
    if (a.max_running > 0) list += "%" + std::to_string(a.max_running);
    std::string script = fmt::format(
        "#!/usr/bin/env bash\n#SBATCH --job-name=rtgs-sweep\n#SBATCH --array={}\n#SBATCH --cpus-per-task={}\n"
        "# Written by rtgs-vp sweep; one array task per point (its index in the grid: points/index.txt\n"
        "# names its folder); the log (--output) is given on sbatch's command line: points/slurm-<index>.out.\n"
        "points={}\n"
        "key=$(awk -v i=\"$SLURM_ARRAY_TASK_ID\" '$1 == i {{ print $2 }}' \"$points/index.txt\")\n"
        "exec bash \"$points/$key/command.sh\"\n",
        list, std::max(1, cpus), shell_quote((dir / "points").string()));
    try {
      write_file(dir / "sweep.sbatch", script);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp sweep: error: %s\n", e.what());
      return 1;
    }
    std::vector<std::string> common;  // for the array and the collect job
    if (!a.partition.empty()) common.insert(common.end(), {"--partition", a.partition});
    if (!a.time.empty()) common.insert(common.end(), {"--time", a.time});
    common.insert(common.end(), a.sbatch_args.begin(), a.sbatch_args.end());
    std::vector<std::string> argv = {"sbatch", "--parsable"};
    argv.insert(argv.end(), common.begin(), common.end());
    if (!a.mem.empty()) argv.insert(argv.end(), {"--mem", a.mem});
    std::string log = (dir / "points").string();
    for (size_t p = 0; (p = log.find('%', p)) != std::string::npos; p += 2) log.insert(p, "%");  // sbatch's escape
    argv.insert(argv.end(), {"--output", log + "/slurm-%a.out"});
    argv.push_back((dir / "sweep.sbatch").string());
    std::string out;
    const int rc = run_process(argv, &out);
    if (rc != 0) {
      std::fprintf(stderr, "rtgs-vp sweep: error: sbatch failed (exit %d): %s\n", rc, out.c_str());
      return 1;
    }
    out.erase(std::remove(out.begin(), out.end(), '\n'), out.end());
    write_file(dir / "slurm-job", out + "\n");
    if (!a.collect_job) {
      std::printf("rtgs-vp sweep: submitted Slurm job array %s (%zu points, %d CPUs each); when it has finished: "
                  "rtgs-vp sweep --collect %s\n", out.c_str(), pending.size(), cpus, dir.c_str());
      return 0;
    }
    // A job that runs once the array has ended (afterany: also after failed or cancelled
    // points) and collects the sweep: sweep.csv appears without a manual step.
    std::vector<std::string> cargv = {"sbatch", "--parsable", "--job-name=rtgs-sweep-collect",
                                      "--dependency=afterany:" + out, "--output", (dir / "collect.out").string()};
    cargv.insert(cargv.end(), common.begin(), common.end());
    cargv.insert(cargv.end(), {"--wrap", shell_quote(self.string()) + " sweep --collect " + shell_quote(dir.string())});
    std::string cout_s;
    if (const int crc = run_process(cargv, &cout_s); crc != 0) {
      std::fprintf(stderr, "rtgs-vp sweep: error: the array %s is submitted, but its collect job was refused (sbatch exit %d): "
                   "%s; collect by hand: rtgs-vp sweep --collect %s\n", out.c_str(), crc, cout_s.c_str(), dir.c_str());
      return 1;
    }
    cout_s.erase(std::remove(cout_s.begin(), cout_s.end(), '\n'), cout_s.end());
    write_file(dir / "slurm-collect-job", cout_s + "\n");
    std::printf("rtgs-vp sweep: submitted Slurm job array %s (%zu points, %d CPUs each) and collect job %s (after the "
                "array: sweep.csv, pareto.png, sweep.html in %s)\n", out.c_str(), pending.size(), cpus, cout_s.c_str(),
                dir.c_str());
    return 0;
  }
  if (!pending.empty()) {
    std::string jobs;
    for (size_t i : pending) jobs += "bash " + shell_quote((dir / "points" / keys[i] / "command.sh").string()) + "\n";
    try {
      write_file(dir / "jobs.txt", jobs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp sweep: error: %s\n", e.what());
      return 1;
    }
    std::vector<std::string> argv = {"parallel", "--will-cite", "--halt", "never", "--joblog", (dir / "parallel.log").string()};
    if (a.jobs > 0) argv.insert(argv.end(), {"--jobs", std::to_string(a.jobs)});
    for (const auto& s : a.sshlogin) argv.insert(argv.end(), {"--sshlogin", s});
    argv.insert(argv.end(), {"-a", (dir / "jobs.txt").string()});
    // The progress line: points done / running / failed and an estimate of the time left; on a
    // terminal rewritten in place, elsewhere a line whenever a point ends.
    std::fflush(stdout);
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    const auto t0 = std::chrono::steady_clock::now();
    size_t last_ended = 0;
    auto tick = [&] {
      size_t ok = 0, bad = 0, running = 0;
      for (size_t i : pending) {
        const fs::path pd = dir / "points" / keys[i];
        if (fs::exists(pd / "status")) (read_file(pd / "status").rfind("0", 0) == 0 ? ok : bad)++;
        else if (fs::exists(pd / "stdout.log")) ++running;
      }
      const size_t ended = ok + bad;
      if (!tty && ended == last_ended) return;
      last_ended = ended;
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string eta = ended ? fmt::format(", about {:.0f} s left", el / double(ended) * double(pending.size() - ended)) : "";
      std::fprintf(stderr, "%srtgs-vp sweep: %zu/%zu points done (%zu ok, %zu failed), %zu running, %.0f s%s%s",
                   tty ? "\r" : "", ended, pending.size(), ok, bad, running, el, eta.c_str(), tty ? "   " : "\n");
      std::fflush(stderr);
    };
    int stopped_by = 0;
    const int rc = run_stoppable(argv, stopped_by, a.quiet ? std::function<void()>{} : std::function<void()>(tick));
    if (!a.quiet) {
      tick();
      if (tty) std::fputc('\n', stderr);
    }
    if (stopped_by) {
      // The points that never started are interrupted too (their status: the signal's code).
      for (size_t i : pending) {
        const fs::path pd = dir / "points" / keys[i];
        if (!fs::exists(pd / "status")) write_file(pd / "status", std::to_string(128 + stopped_by) + "\n");
      }
      collect_points(dir.string(), a.quiet, &keys);
      std::fflush(stdout);
      std::fprintf(stderr, "rtgs-vp sweep: stopped by %s: the running points were stopped, they and the points not "
                   "started are recorded as interrupted; run the same command again to continue\n",
                   stopped_by == SIGINT ? "SIGINT" : "SIGTERM");
      return 128 + stopped_by;
    }
    if (rc == 127 || rc >= 255) {
      std::fprintf(stderr, "rtgs-vp sweep: error: GNU parallel failed (exit %d)\n", rc);
      return 1;
    }
  }
  return collect_points(dir.string(), a.quiet, &keys);
}

}  // namespace rtgs::soc
