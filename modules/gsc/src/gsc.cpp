// Gaussian Sharing Cache (see gsc.hpp).
#include "rtgs/modules/gsc.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rtgs::modules {

using sc_core::sc_time;

GaussianSharingCache::GaussianSharingCache(sc_core::sc_module_name name, const Config& cfg)
    : platform::Cache(name, platform::Cache::gcache_params(cfg)) {
  set_external_ports(true);
  unlimited_ = ports() == 0;
  free_at_.assign(unlimited_ ? 1 : ports(), sc_time());
  lookahead_ = sc_time(double(cfg.sim.gsc_lookahead_cycles) * 1000.0 / cfg.clock.freq_mhz, sc_core::SC_NS);
  SC_METHOD(serve);
  sensitive << queued_;
  dont_initialize();
}

void GaussianSharingCache::end_of_elaboration() {
  served_.clear();
  for (unsigned i = 0; i < socket.size(); ++i) served_.push_back(std::make_unique<sc_core::sc_event>());
}

void GaussianSharingCache::b_transport(int id, tlm::tlm_generic_payload& tx, sc_time& delay) {
  if (sc_core::sc_get_current_process_handle().proc_kind() != sc_core::SC_THREAD_PROC_)
    throw std::logic_error(std::string(name()) + ": b_transport must be called from a requester's SC_THREAD");
  if (delay > sc_core::SC_ZERO_TIME) {  // the request exists at its issue time, not before
    sc_core::wait(delay);
    delay = sc_core::SC_ZERO_TIME;
  }
  Blocked b;
  enqueue(Request{id, &tx, sc_core::sc_time_stamp(), &b});
  sc_core::sc_event& ev = *served_[size_t(id)];
  while (!b.served || sc_core::sc_time_stamp() < b.start) sc_core::wait(ev);
  delay = b.done - sc_core::sc_time_stamp();
}

tlm::tlm_sync_enum GaussianSharingCache::nb_transport_fw(int id, tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase,
                                                         sc_time& delay) {
  if (phase != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;  // (END_RESP never comes: we complete on BEGIN_RESP)
  if (delay > sc_core::SC_ZERO_TIME)
    throw std::logic_error(std::string(name()) + ": a split request must be issued at its time (annotated delay " +
                           delay.to_string() + ")");
  enqueue(Request{id, &tx, sc_core::sc_time_stamp(), nullptr});
  phase = tlm::END_REQ;
  return tlm::TLM_UPDATED;
}

void GaussianSharingCache::enqueue(const Request& r) {
  queue_.push_back(r);
  ++qstats_.requests;
  qstats_.max_depth = std::max<uint64_t>(qstats_.max_depth, queue_.size());
  traced_queue_ = uint32_t(queue_.size());
  queued_.notify();  // the port process runs in this evaluation phase
}

void GaussianSharingCache::serve() {
  // The ports take the waiting requests oldest first, each on the earliest-free port (the lowest
  // index among equals), at max(its arrival, that port's free time); a port is held for its
  // request's transfer time. Starts are monotone in queue order, so every request whose start
  // falls within the lookahead is served now, each at its own start (the cache walks it with
  // that offset); the process runs again when the next start is beyond it. Woken by a new
  // request when the queue was empty.
  const sc_time now = sc_core::sc_time_stamp();
  while (!queue_.empty()) {
    size_t p = 0;
    for (size_t i = 1; i < free_at_.size(); ++i)
      if (free_at_[i] < free_at_[p]) p = i;
    const Request r = queue_.front();
    const sc_time start = unlimited_ ? now : std::max(now, free_at_[p]);
    if (start > now + lookahead_) {
      sc_core::next_trigger(start - now);
      break;
    }
    queue_.pop_front();
    if (start > r.arrival) {
      ++qstats_.waited;
      add_port_wait(start - r.arrival);
    }
    sc_time d = start - now;
    Cache::b_transport(r.id, *r.tx, d);  // the tag walk, fills and write-backs, from `start`
    if (!unlimited_) free_at_[p] = start + last_occupancy();
    if (r.blocked != nullptr) {
      r.blocked->start = start;
      r.blocked->done = now + d;
      r.blocked->served = true;
      if (start > now) served_[size_t(r.id)]->notify(start - now);  // the requester resumes at the start
      else served_[size_t(r.id)]->notify();
    } else {
      tlm::tlm_phase ph = tlm::BEGIN_RESP;
      socket[r.id]->nb_transport_bw(*r.tx, ph, d);  // the answer, its data due at now + d
    }
  }
  traced_queue_ = uint32_t(queue_.size());
}

GaussianSharingCache::Actions GaussianSharingCache::actions() const {
  const auto& s = stats();
  Actions a;
  a.line_accesses = (s.total.line_hits + s.total.line_misses) * s.sample;
  a.fills = s.fill_bytes / line_bytes();
  a.writebacks = s.writeback_bytes / line_bytes();
  return a;
}

double GaussianSharingCache::port_utilisation(const sc_core::sc_time& span) const {
  const double cap = span.to_seconds() * double(ports());
  return cap > 0 ? stats().port_busy.to_seconds() / cap : 0.0;
}

}  // namespace rtgs::modules
