// Host wall-clock profile buckets (see host_profile.hpp).
#include "rtgs/common/host_profile.hpp"

#include <deque>
#include <mutex>

namespace rtgs {

struct HostProfile::Impl {
  mutable std::mutex mu;
  std::deque<Entry> entries;  // stable addresses
};

HostProfile& HostProfile::global() {
  static HostProfile p;
  return p;
}

HostProfile::Impl& HostProfile::impl() const {
  static Impl i;
  return i;
}

std::size_t HostProfile::bucket(const char* name, bool concurrent) {
  auto& m = impl();
  std::lock_guard<std::mutex> lk(m.mu);
  for (std::size_t i = 0; i < m.entries.size(); ++i)
    if (m.entries[i].name == name) {
      m.entries[i].concurrent = m.entries[i].concurrent || concurrent;
      return i;
    }
  m.entries.push_back(Entry{name, 0.0, 0, concurrent});
  return m.entries.size() - 1;
}

void HostProfile::add(std::size_t b, double seconds) {
  auto& m = impl();
  std::lock_guard<std::mutex> lk(m.mu);
  if (b >= m.entries.size()) return;
  m.entries[b].seconds += seconds;
  ++m.entries[b].calls;
}

std::vector<HostProfile::Entry> HostProfile::snapshot() const {
  auto& m = impl();
  std::lock_guard<std::mutex> lk(m.mu);
  return {m.entries.begin(), m.entries.end()};
}

void HostProfile::reset() {
  auto& m = impl();
  std::lock_guard<std::mutex> lk(m.mu);
  for (auto& e : m.entries) {
    e.seconds = 0;
    e.calls = 0;
  }
}

}  // namespace rtgs
