// Run timeline (`rtgs-vp run --timeline FILE`): VP instrumentation that records what every unit
// instance, the SM kernels and the host driver did in simulated time, and writes it as Chrome
// trace-event JSON (Perfetto UI, chrome://tracing). Slices ("X"), counters ("C") and instant
// events ("i"); one track per unit instance, grouped into processes. Off unless a run installs
// one (timeline() is null): a hook costs one pointer test. docs/report.md describes the tracks.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <systemc>

namespace rtgs::platform {

class LevelSampler;

class Timeline {
 public:
  /// Fails (std::runtime_error naming the path) unless `path` can be written; writes nothing yet.
  explicit Timeline(std::string path);

  /// A track: thread `name` of process `process` (same names: same track); `sort` orders the
  /// tracks of a process in the viewer.
  uint32_t track(const std::string& process, const std::string& name, int sort = 0);
  /// Items per batched slice (sim.timeline_batch) and the counters' window (sim.timeline_counter_ns).
  void set_detail(uint32_t batch, double counter_window_ns) {
    batch_ = batch ? batch : 1;
    window_ = sc_core::sc_time(counter_window_ns, sc_core::SC_NS);
  }
  uint32_t batch() const { return batch_; }
  const sc_core::sc_time& counter_window() const { return window_; }
  /// Recording on/off (a frame window: --timeline-frames); hooks test recording().
  bool recording() const { return on_; }
  /// Turning it off flushes the level samplers' open windows.
  void set_recording(bool on);
  /// Emits the level samplers' open windows; `forget` drops them (call it while the units
  /// that own them still exist, e.g. right after sc_start returns).
  void flush_levels(bool forget = false);
  void add_sampler(LevelSampler* s) { samplers_.push_back(s); }

  /// A slice [b, e) on `track`; `name` must outlive the timeline (a literal). arg >= 0 is shown
  /// as args.id.
  void slice(uint32_t track, const char* name, const sc_core::sc_time& b, const sc_core::sc_time& e,
             int64_t arg = -1, uint32_t count = 0);
  /// A counter sample on `track`'s process, series `name` (a literal).
  void counter(uint32_t track, const char* name, const sc_core::sc_time& t, double value);
  /// An instant event on `track` (e.g. a flag written); arg >= 0 is shown as args.iteration.
  void instant(uint32_t track, const char* name, const sc_core::sc_time& t, int64_t arg = -1);

  /// A name that lives as long as the timeline (for names built at run time).
  const char* intern(const std::string& s) { return names_.insert(s).first->c_str(); }

  /// Writes the trace (sorted per track by time) through a temporary file renamed into place.
  void write() const;

 private:
  enum Kind : uint8_t { Slice, Counter, Instant };
  struct Ev {
    Kind kind;
    uint32_t track;
    const char* name;
    uint64_t t0, t1;  // ps
    double value;
    int64_t arg;
    uint32_t count;  // a batched slice's items (0: not batched)
  };
  struct Track {
    uint32_t pid, tid;
    std::string process, name;
    int sort;
  };
  std::string path_;
  bool on_ = true;
  uint32_t batch_ = 16;
  sc_core::sc_time window_{1, sc_core::SC_US};
  std::vector<Track> tracks_;
  std::unordered_map<std::string, uint32_t> by_name_, pids_;
  std::unordered_set<std::string> names_;
  std::vector<LevelSampler*> samplers_;
  std::vector<Ev> ev_;
};

/// The run's timeline, or null (no --timeline): an inline variable, so a hook is one load.
inline Timeline* g_timeline = nullptr;
inline Timeline* timeline() { return g_timeline; }
inline void set_timeline(Timeline* t) { g_timeline = t; }
/// The timeline if it is recording now.
inline Timeline* timeline_recording() {
  Timeline* t = timeline();
  return t && t->recording() ? t : nullptr;
}

/// A unit's track, resolved against the timeline on first use (and again if it changes).
class TrackRef {
 public:
  TrackRef(std::string process, std::string name, int sort = 0)
      : process_(std::move(process)), name_(std::move(name)), sort_(sort) {}
  uint32_t id(Timeline& t) {
    if (owner_ != &t) {
      owner_ = &t;
      id_ = t.track(process_, name_, sort_);
    }
    return id_;
  }

 private:
  std::string process_, name_;
  int sort_;
  Timeline* owner_ = nullptr;
  uint32_t id_ = 0;
};

/// Consecutive items of one unit (subtiles, batches) as one slice of up to Timeline::batch()
/// items: [first start, last end), args.id = the first item's id, args.count = the items.
class SliceBatch {
 public:
  void add(Timeline& tl, TrackRef& track, const char* name, const sc_core::sc_time& b, const sc_core::sc_time& e,
           int64_t id) {
    if (n_ == 0) {
      b_ = b;
      e_ = e;
      id_ = id;
      name_ = name;
    }
    if (e > e_) e_ = e;
    if (++n_ >= tl.batch()) emit(tl, track);
  }
  /// The unit's iteration ended: emits what is batched (dropped when nothing records).
  void flush(TrackRef& track) {
    if (Timeline* tl = timeline_recording()) emit(*tl, track);
    n_ = 0;
  }

 private:
  void emit(Timeline& tl, TrackRef& track) {
    if (n_ > 0) tl.slice(track.id(tl), name_, b_, e_, id_, n_);
    n_ = 0;
  }
  sc_core::sc_time b_, e_;
  int64_t id_ = 0;
  const char* name_ = "";
  uint32_t n_ = 0;
};

/// A level (FIFO, buffer) as a counter: its maximum over each Timeline::counter_window() in
/// which it changed, then the last value once the window ends (so an idle level decays); the
/// open window is flushed when recording stops and at the end of the simulation.
class LevelSampler {
 public:
  void sample(Timeline& tl, uint32_t track, const char* name, const sc_core::sc_time& t, double v);
  void flush(Timeline& tl, const sc_core::sc_time& now);

 private:
  void emit(Timeline& tl, const sc_core::sc_time& t);
  Timeline* owner_ = nullptr;
  bool open_ = false;
  uint32_t track_ = 0;
  const char* name_ = "";
  sc_core::sc_time start_;
  double max_ = 0, last_ = 0;
};


}  // namespace rtgs::platform
