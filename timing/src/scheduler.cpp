// Streaming / static subtile scheduler as a small discrete-event loop (see scheduler.hpp).
#include "rtgs/timing/scheduler.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

SchedulerParams SchedulerParams::from_config(const Config& cfg) {
  SchedulerParams p;
  p.re_count = cfg.re.count;
  p.streaming = cfg.tech.subtile_streaming;
  p.start_time = cfg.re.pipeline_fill_cycles;
  return p;
}

double load_spread(const std::vector<Cycles>& load) {
  if (load.empty()) return 0.0;
  Cycles mx = 0;
  long double sum = 0;
  for (Cycles c : load) {
    mx = std::max(mx, c);
    sum += static_cast<long double>(c);
  }
  if (mx == 0) return 0.0;
  const long double mean = sum / static_cast<long double>(load.size());
  return static_cast<double>((static_cast<long double>(mx) - mean) / static_cast<long double>(mx));
}

namespace {

enum Kind : int { kHook = 0, kFree = 1 };

struct Event {
  Cycles t;
  int kind;
  int re;
};
struct Later {
  bool operator()(const Event& x, const Event& y) const {
    if (x.t != y.t) return x.t > y.t;
    if (x.kind != y.kind) return x.kind > y.kind;
    return x.re > y.re;
  }
};

class Engine {
 public:
  Engine(const SchedulerParams& p, const std::vector<SubtileTask>& tasks, const RetireHook& hook)
      : p_(p), tasks_(tasks), hook_(hook), cur_(static_cast<size_t>(p.re_count), 0) {
    r_.subtiles.resize(tasks.size());
    r_.re_busy.assign(static_cast<size_t>(p.re_count), 0);
    r_.re_subtiles.assign(static_cast<size_t>(p.re_count), 0);
    r_.makespan = p.start_time;
  }

  /// Start task k on RE re at time t; pushes its next event.
  void start(size_t k, int re, Cycles t) {
    const SubtileTask& task = tasks_[k];
    if (task.cost < 0 || task.hook_offset < 0 || task.hook_offset > task.cost)
      throw std::invalid_argument("schedule_subtiles: need 0 <= hook_offset <= cost");
    auto& s = r_.subtiles[k];
    s.re = re;
    s.start = t;
    s.end = t + task.cost;
    r_.re_busy[static_cast<size_t>(re)] += task.cost;
    ++r_.re_subtiles[static_cast<size_t>(re)];
    cur_[static_cast<size_t>(re)] = k;
    if (hook_) {
      q_.push({t + task.hook_offset, kHook, re});
    } else {
      retire(k, s.end);
      q_.push({s.end, kFree, re});
    }
  }

  void retire(size_t k, Cycles when) {
    auto& s = r_.subtiles[k];
    s.retire = std::max(when, s.end);
    r_.retire_stall_cycles += s.retire - s.end;
    r_.makespan = std::max(r_.makespan, s.retire);
  }

  /// Pops one event; for kFree returns true with (re, t) set, hooks are handled internally.
  bool next_free(int& re, Cycles& t) {
    while (!q_.empty()) {
      const Event e = q_.top();
      q_.pop();
      if (e.kind == kHook) {
        const size_t k = cur_[static_cast<size_t>(e.re)];
        const auto& s = r_.subtiles[k];
        retire(k, hook_(k, e.re, s.start, e.t));
        q_.push({r_.subtiles[k].retire, kFree, e.re});
        continue;
      }
      re = e.re;
      t = e.t;
      return true;
    }
    return false;
  }

  void push_free(int re, Cycles t) { q_.push({t, kFree, re}); }

  ScheduleResult finish() {
    r_.load_spread = load_spread(r_.re_busy);
    return std::move(r_);
  }

 private:
  const SchedulerParams& p_;
  const std::vector<SubtileTask>& tasks_;
  const RetireHook& hook_;
  std::vector<size_t> cur_;
  std::priority_queue<Event, std::vector<Event>, Later> q_;
  ScheduleResult r_;
};

}  // namespace

ScheduleResult schedule_subtiles(const SchedulerParams& p, const std::vector<SubtileTask>& tasks,
                                 const RetireHook& hook) {
  if (p.re_count < 1) throw std::invalid_argument("schedule_subtiles: re_count must be >= 1");
  Engine eng(p, tasks, hook);
  const size_t n = tasks.size();
  int re = 0;
  Cycles t = 0;

  if (p.streaming) {
    for (int r = 0; r < p.re_count; ++r) eng.push_free(r, p.start_time);
    size_t next = 0;
    while (next < n && eng.next_free(re, t)) eng.start(next++, re, t);
    while (eng.next_free(re, t)) {
    }  // drain remaining hooks
    return eng.finish();
  }

  // Static: per tile, RE (index mod R) runs its subtiles in order; barrier between tiles.
  const auto R = static_cast<size_t>(p.re_count);
  std::vector<std::vector<size_t>> queue(R);
  std::vector<size_t> pos(R, 0);
  Cycles barrier = p.start_time;
  size_t begin = 0;
  while (begin < n) {
    size_t end = begin;
    while (end < n && tasks[end].tile == tasks[begin].tile) ++end;
    for (auto& q : queue) q.clear();
    std::fill(pos.begin(), pos.end(), 0);
    for (size_t k = begin; k < end; ++k) queue[tasks[k].index_in_tile % R].push_back(k);
    size_t outstanding = 0;
    for (size_t r = 0; r < R; ++r) {
      if (queue[r].empty()) continue;
      ++outstanding;
      eng.start(queue[r][pos[r]++], static_cast<int>(r), barrier);
    }
    while (outstanding > 0 && eng.next_free(re, t)) {
      const auto r = static_cast<size_t>(re);
      if (pos[r] < queue[r].size()) {
        eng.start(queue[r][pos[r]++], re, t);
      } else if (--outstanding == 0) {
        barrier = t;
      }
    }
    begin = end;
  }
  return eng.finish();
}

}  // namespace rtgs::timing
