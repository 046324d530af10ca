// Timeline recorder and its Chrome trace-event JSON writer (see timeline.hpp).
#include "rtgs/platform/timeline.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <zlib.h>

namespace rtgs::platform {
namespace {

uint64_t ps(const sc_core::sc_time& t) { return uint64_t(t.to_seconds() * 1e12 + 0.5); }

// A name as a JSON string (names built at run time may hold quotes or backslashes).
std::string quoted(const char* s) { return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

// Microseconds with picosecond digits (the format's unit is the microsecond).
void put_us(std::string& out, uint64_t p) { fmt::format_to(std::back_inserter(out), "{}.{:06d}", p / 1000000, p % 1000000); }
}  // namespace


Timeline::Timeline(std::string path) : path_(std::move(path)) {
  // Its folder may be the run's --out, created later: create it now (an uncreatable one is the error).
  const auto parent = std::filesystem::path(path_).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  const std::string probe = path_ + ".tmp";
  {
    std::ofstream os(probe, std::ios::trunc);
    if (!os) throw std::runtime_error(fmt::format("cannot write the timeline '{}': {}", path_, std::strerror(errno)));
  }
  std::remove(probe.c_str());
}

uint32_t Timeline::track(const std::string& process, const std::string& name, int sort) {
  const std::string key = process + '\n' + name;
  auto it = by_name_.find(key);
  if (it != by_name_.end()) return it->second;
  auto p = pids_.find(process);
  const uint32_t pid = p != pids_.end() ? p->second : uint32_t(pids_.size() + 1);
  if (p == pids_.end()) pids_[process] = pid;
  const uint32_t id = uint32_t(tracks_.size());
  tracks_.push_back({pid, id + 1, process, name, sort});
  by_name_[key] = id;
  return id;
}

void Timeline::set_recording(bool on) {
  if (on_ && !on) flush_levels();
  on_ = on;
}

void Timeline::flush_levels(bool forget) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  for (LevelSampler* s : samplers_) s->flush(*this, now);
  if (forget) samplers_.clear();
}

void LevelSampler::sample(Timeline& tl, uint32_t track, const char* name, const sc_core::sc_time& t, double v) {
  const sc_core::sc_time& w = tl.counter_window();
  if (w == sc_core::SC_ZERO_TIME) {
    tl.counter(track, name, t, v);
    return;
  }
  if (owner_ != &tl) {
    owner_ = &tl;
    open_ = false;
    tl.add_sampler(this);
  }
  if (open_ && t < start_ + w) {
    if (v > max_) max_ = v;
    last_ = v;
    return;
  }
  if (open_) emit(tl, t);
  open_ = true;
  track_ = track;
  name_ = name;
  start_ = t;
  max_ = last_ = v;
}

void LevelSampler::emit(Timeline& tl, const sc_core::sc_time& t) {
  tl.counter(track_, name_, start_, max_);
  const sc_core::sc_time end = start_ + tl.counter_window();
  if (t > end || last_ != max_) tl.counter(track_, name_, std::min(end, std::max(t, start_)), last_);
}

void LevelSampler::flush(Timeline& tl, const sc_core::sc_time& now) {
  if (open_) emit(tl, now);
  open_ = false;
}

void Timeline::slice(uint32_t track, const char* name, const sc_core::sc_time& b, const sc_core::sc_time& e,
                     int64_t arg, uint32_t count) {
  if (e < b) return;
  ev_.push_back({Slice, track, name, ps(b), ps(e), 0.0, arg, count});
}

void Timeline::counter(uint32_t track, const char* name, const sc_core::sc_time& t, double value) {
  ev_.push_back({Counter, track, name, ps(t), ps(t), value, -1, 0});
}

void Timeline::instant(uint32_t track, const char* name, const sc_core::sc_time& t, int64_t arg) {
  ev_.push_back({Instant, track, name, ps(t), ps(t), 0.0, arg, 0});
}

void Timeline::write() const {
  // Per track by start time; an enclosing slice (longer) before the ones it contains.
  std::vector<uint32_t> order(ev_.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const Ev &x = ev_[a], &y = ev_[b];
    if (x.track != y.track) return x.track < y.track;
    if (x.t0 != y.t0) return x.t0 < y.t0;
    return (x.t1 - x.t0) > (y.t1 - y.t0);
  });
  // A name ending in .gz is written gzip-compressed (Perfetto and chrome://tracing open it).
  const std::string tmp = path_ + ".tmp";
  const bool gz = path_.size() > 3 && path_.compare(path_.size() - 3, 3, ".gz") == 0;
  std::ofstream os;
  gzFile gzf = nullptr;
  if (gz) {
    gzf = ::gzopen(tmp.c_str(), "wb6");
    if (!gzf) throw std::runtime_error(fmt::format("cannot write the timeline '{}': {}", path_, std::strerror(errno)));
  } else {
    os.open(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw std::runtime_error(fmt::format("cannot write the timeline '{}': {}", path_, std::strerror(errno)));
  }
  bool write_ok = true;
  auto put = [&](const std::string& s) {
    if (s.empty()) return;
    if (gzf) write_ok = write_ok && ::gzwrite(gzf, s.data(), unsigned(s.size())) == int(s.size());
    else os.write(s.data(), std::streamsize(s.size()));
  };
  // A counter sample equal to its series' previous one says nothing: left out.
  std::map<std::pair<uint32_t, const char*>, double> last_value;
  std::string out;
  out.reserve(1 << 20);
  out += "{\"displayTimeUnit\":\"ns\",\"otherData\":{\"producer\":\"rtgs-vp\",\"clock\":\"simulated time\"},\"traceEvents\":[\n";
  bool first = true;
  auto sep = [&] {
    if (!first) out += ",\n";
    first = false;
  };
  for (const auto& [process, pid] : pids_) {
    sep();
    out += fmt::format("{{\"ph\":\"M\",\"name\":\"process_name\",\"pid\":{},\"tid\":0,\"args\":{{\"name\":{}}}}}", pid,
                       nlohmann::json(process).dump());
    out += fmt::format(",\n{{\"ph\":\"M\",\"name\":\"process_sort_index\",\"pid\":{},\"tid\":0,\"args\":{{\"sort_index\":{}}}}}",
                       pid, pid);
  }
  for (const auto& t : tracks_) {
    sep();
    out += fmt::format("{{\"ph\":\"M\",\"name\":\"thread_name\",\"pid\":{},\"tid\":{},\"args\":{{\"name\":{}}}}}", t.pid,
                       t.tid, nlohmann::json(t.name).dump());
    out += fmt::format(",\n{{\"ph\":\"M\",\"name\":\"thread_sort_index\",\"pid\":{},\"tid\":{},\"args\":{{\"sort_index\":{}}}}}",
                       t.pid, t.tid, t.sort);
  }
  for (uint32_t i : order) {
    const Ev& e = ev_[i];
    const Track& t = tracks_[e.track];
    if (e.kind == Counter) {
      auto [it, fresh] = last_value.try_emplace({e.track, e.name}, e.value);
      if (!fresh && it->second == e.value) continue;
      it->second = e.value;
    }
    sep();
    switch (e.kind) {
      case Slice:
        // A slice of no duration is an instant on its track (viewers nest zero-length slices
        // falsely into their neighbours).
        out += fmt::format("{{\"ph\":\"{}\",\"pid\":{},\"tid\":{},\"name\":{},\"ts\":", e.t1 == e.t0 ? "i\",\"s\":\"t" : "X",
                           t.pid, t.tid, quoted(e.name));
        put_us(out, e.t0);
        if (e.t1 != e.t0) {
          out += ",\"dur\":";
          put_us(out, e.t1 - e.t0);
        }
        if (e.count > 0) out += fmt::format(",\"args\":{{\"first_id\":{},\"count\":{}}}", e.arg, e.count);
        else if (e.arg >= 0) out += fmt::format(",\"args\":{{\"id\":{}}}", e.arg);
        out += '}';
        break;
      case Counter:
        out += fmt::format("{{\"ph\":\"C\",\"pid\":{},\"tid\":{},\"name\":{},\"ts\":", t.pid, t.tid, quoted(e.name));
        put_us(out, e.t0);
        out += fmt::format(",\"args\":{{\"value\":{}}}}}", e.value);
        break;
      case Instant:
        out += fmt::format("{{\"ph\":\"i\",\"s\":\"t\",\"pid\":{},\"tid\":{},\"name\":{},\"ts\":", t.pid, t.tid, quoted(e.name));
        put_us(out, e.t0);
        if (e.arg >= 0) out += fmt::format(",\"args\":{{\"iteration\":{}}}", e.arg);
        out += '}';
        break;
    }
    if (out.size() > (1u << 20)) {
      put(out);
      out.clear();
    }
  }
  out += "\n]}\n";
  put(out);
  if (gzf) write_ok = ::gzclose(gzf) == Z_OK && write_ok;
  else {
    os.close();
    write_ok = bool(os);
  }
  if (!write_ok) throw std::runtime_error(fmt::format("cannot write the timeline '{}'", tmp));
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write the timeline '{}': {}", path_, ec.message()));
}

}  // namespace rtgs::platform
