#include "rtgs/soc/serve.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <vector>

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "rtgs/driver/rtgs_wire.h"
#include "rtgs/rtgs_regs.h"
#include "rtgs/soc/sm_program.hpp"
#include "rtgs/soc/soc.hpp"
#include "rtgs/soc/tracer.hpp"

namespace rtgs::soc {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* type_name(uint16_t t) {
  switch (t) {
    case RTGS_WIRE_HELLO: return "HELLO";
    case RTGS_WIRE_REG_READ: return "REG_READ";
    case RTGS_WIRE_REG_WRITE: return "REG_WRITE";
    case RTGS_WIRE_MEM_READ: return "MEM_READ";
    case RTGS_WIRE_MEM_WRITE: return "MEM_WRITE";
    case RTGS_WIRE_WAIT_NS: return "WAIT_NS";
    case RTGS_WIRE_NOW_NS: return "NOW_NS";
    case RTGS_WIRE_WAIT_IRQ: return "WAIT_IRQ";
    case RTGS_WIRE_TRACE: return "TRACE";
    case RTGS_WIRE_SM_RUN_FRAME: return "SM_RUN_FRAME";
    case RTGS_WIRE_SM_JOIN: return "SM_JOIN";
    case RTGS_WIRE_BYE: return "BYE";
    default: return nullptr;
  }
}


struct ClientRecord {
  unsigned index = 0;
  std::string name;
  uint32_t pid = 0;
  uint64_t requests = 0, doorbells = 0, bytes_in = 0, bytes_out = 0, refused = 0;
  std::string ended;  // "bye", or what went wrong
};

// One connection: reads requests, carries them out on the host CPU model, answers.
class Session {
 public:
  Session(Soc& soc, platform::HostCpu& host, int fd, ClientRecord& rec, double msg_timeout_s,
          std::shared_ptr<const FirmwarePlugin> firmware)
      : soc_(soc), port_(host.port()), host_(host), fd_(fd), rec_(rec), timeout_ms_(int(msg_timeout_s * 1000)),
        firmware_(std::move(firmware)) {}

  void run() {
    for (;;) {
      rtgs_wire_header h{};
      const int got = read_exact(&h, sizeof h, /*at_boundary=*/true);
      if (got == 0) {
        rec_.ended = bye_ ? "bye" : "disconnected without BYE";
        return;
      }
      if (got < 0) return;
      if (h.magic != RTGS_WIRE_MAGIC)
        return fail(fmt::format("not an rtgs-vp wire message (magic 0x{:08x}, expected 0x{:08x})", h.magic, RTGS_WIRE_MAGIC));
      if (h.version != RTGS_WIRE_VERSION)
        return fail(fmt::format("wire protocol version {}; this server speaks version {}", h.version, RTGS_WIRE_VERSION));
      if (h.length > RTGS_WIRE_MAX_PAYLOAD)
        return fail(fmt::format("message of {} bytes exceeds the limit of {} bytes", h.length, RTGS_WIRE_MAX_PAYLOAD));
      const char* tn = type_name(h.type);
      if (!tn) return fail(fmt::format("unknown message type {}", h.type));
      payload_.resize(h.length);
      if (h.length && read_exact(payload_.data(), h.length, false) <= 0) {
        rec_.ended = fmt::format("truncated {} message: {}", tn, rec_.ended);  // nothing of it was carried out
        return;
      }
      rec_.bytes_in += sizeof h + h.length;
      ++rec_.requests;
      if (!hello_ && h.type != RTGS_WIRE_HELLO) return fail(fmt::format("the first message must be HELLO, not {}", tn));
      if (!handle(h)) return;
      if (bye_) {
        rec_.ended = "bye";
        return;
      }
    }
  }

 private:
  // 1: done; 0: clean EOF before the first byte at a message boundary; -1: error / truncated.
  int read_exact(void* dst, size_t n, bool at_boundary) {
    auto* b = static_cast<uint8_t*>(dst);
    size_t done = 0;
    // The next request usually follows within microseconds: spin before sleeping in recv (a
    // round trip then pays no scheduler wake-up); a client that computes longer costs one.
    const auto spin_until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
    while (done < n) {
      const ssize_t q = ::recv(fd_, b + done, n - done, MSG_DONTWAIT);
      if (q > 0) {
        done += size_t(q);
        continue;
      }
      if (q < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && std::chrono::steady_clock::now() < spin_until) continue;
      if (q == 0) {  // end of stream
        if (at_boundary && done == 0) return 0;
        if (rec_.ended.empty()) rec_.ended = "connection closed inside a message";
        return -1;
      }
      if (!(at_boundary && done == 0)) {  // inside a message: the rest must come in time
        pollfd p{fd_, POLLIN, 0};
        const int r = ::poll(&p, 1, timeout_ms_);
        if (r == 0) {
          rec_.ended = fmt::format("message incomplete after {} s ({} of {} bytes)", timeout_ms_ / 1000.0, done, n);
          return -1;
        }
      }
      const ssize_t k = ::recv(fd_, b + done, n - done, 0);
      if (k < 0 && errno == EINTR) {
        if (g_stop) { rec_.ended = "server stopped"; return -1; }
        continue;
      }
      if (k <= 0) {
        if (at_boundary && done == 0) return 0;
        if (rec_.ended.empty()) rec_.ended = k == 0 ? "connection closed inside a message" : std::string("recv: ") + std::strerror(errno);
        return -1;
      }
      done += size_t(k);
    }
    return 1;
  }
  bool send_all(const void* p, size_t n) {
    auto* b = static_cast<const uint8_t*>(p);
    while (n) {
      const ssize_t k = ::send(fd_, b, n, MSG_NOSIGNAL);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) {
        rec_.ended = "connection lost while answering";
        return false;
      }
      b += k;
      n -= size_t(k);
      rec_.bytes_out += size_t(k);
    }
    return true;
  }
  bool reply(const rtgs_wire_header& req, int32_t status, uint32_t value, const void* data = nullptr, size_t len = 0) {
    rtgs_wire_reply r{status, value, port_->now_ns(port_->ctx)};
    rtgs_wire_header h{RTGS_WIRE_MAGIC, RTGS_WIRE_VERSION, uint16_t(req.type | RTGS_WIRE_REPLY), uint32_t(sizeof r + len), req.tag};
    if (len == 0 || len <= sizeof small_) {  // one send for the usual small reply
      uint8_t* q = small_;
      std::memcpy(q, &h, sizeof h);
      std::memcpy(q + sizeof h, &r, sizeof r);
      if (len) std::memcpy(q + sizeof h + sizeof r, data, len);
      return send_all(small_, sizeof h + sizeof r + len);
    }
    return send_all(&h, sizeof h) && send_all(&r, sizeof r) && send_all(data, len);
  }
  // A refused access: the reason goes back to the client and into the log; the session goes on.
  bool refuse(const rtgs_wire_header& req, const std::string& why) {
    ++rec_.refused;
    log::get("serve")->warn("client {} ({}): {} refused: {}", rec_.index, rec_.name, type_name(req.type), why);
    return reply(req, -1, 0, why.data(), why.size());
  }
  void fail(const std::string& why) {
    log::get("serve")->error("client {} ({}): {}; closing the connection", rec_.index, rec_.name.empty() ? "?" : rec_.name, why);
    rec_.ended = "protocol error: " + why;
    rtgs_wire_header h{RTGS_WIRE_MAGIC, RTGS_WIRE_VERSION, RTGS_WIRE_ERROR, uint32_t(why.size() + 1), 0};
    send_all(&h, sizeof h);
    send_all(why.c_str(), why.size() + 1);
  }
  bool expect(const rtgs_wire_header& h, size_t n) {
    if (payload_.size() == n) return true;
    fail(fmt::format("{} carries {} bytes, expects {}", type_name(h.type), payload_.size(), n));
    return false;
  }
  template <class T>
  T get(size_t off) const {
    T v;
    std::memcpy(&v, payload_.data() + off, sizeof v);
    return v;
  }
  bool in_dram(uint64_t addr, uint64_t len) const { return len == 0 || (addr + len >= addr && soc_.in_dram(addr, len)); }

  bool handle(const rtgs_wire_header& h) {
    switch (h.type) {
      case RTGS_WIRE_HELLO: {
        if (!expect(h, sizeof(rtgs_wire_hello))) return false;
        if (hello_) return fail("HELLO twice"), false;
        rtgs_wire_hello m = get<rtgs_wire_hello>(0);
        m.name[sizeof m.name - 1] = 0;
        rec_.name = m.name;
        rec_.pid = m.pid;
        hello_ = true;
        log::get("serve")->info("client {} ({}, pid {}) connected", rec_.index, rec_.name, rec_.pid);
        return reply(h, 0, RTGS_WIRE_VERSION);
      }
      case RTGS_WIRE_REG_READ: {
        if (!expect(h, 4)) return false;
        const uint32_t off = get<uint32_t>(0);
        if (off >= RTGS_REGS_SIZE) return refuse(h, fmt::format("register offset 0x{:x} outside the register block (0x{:x} bytes)", off, RTGS_REGS_SIZE));
        uint32_t v = 0;
        const int rc = port_->reg_read(port_->ctx, off, &v);
        return reply(h, rc ? -1 : 0, v);
      }
      case RTGS_WIRE_REG_WRITE: {
        if (!expect(h, 8)) return false;
        const uint32_t off = get<uint32_t>(0), v = get<uint32_t>(4);
        if (off >= RTGS_REGS_SIZE) return refuse(h, fmt::format("register offset 0x{:x} outside the register block (0x{:x} bytes)", off, RTGS_REGS_SIZE));
        if (off == RTGS_REG_DOORBELL) ++rec_.doorbells;
        return reply(h, port_->reg_write(port_->ctx, off, v) ? -1 : 0, 0);
      }
      case RTGS_WIRE_MEM_READ: {
        if (!expect(h, 16)) return false;
        const uint64_t addr = get<uint64_t>(0), len = get<uint64_t>(8);
        if (len > RTGS_WIRE_MAX_PAYLOAD - sizeof(rtgs_wire_reply))
          return refuse(h, fmt::format("read of {} bytes exceeds the message limit; split it", len));
        if (!in_dram(addr, len)) return refuse(h, fmt::format("read [0x{:x}, +{}) outside DRAM", addr, len));
        data_.resize(len);
        const int rc = len ? port_->mem_read(port_->ctx, addr, data_.data(), len) : 0;
        return rc ? reply(h, -1, 0) : reply(h, 0, 0, data_.data(), len);
      }
      case RTGS_WIRE_MEM_WRITE: {
        if (payload_.size() < 8) return expect(h, 8);
        const uint64_t addr = get<uint64_t>(0), len = payload_.size() - 8;
        if (!in_dram(addr, len)) return refuse(h, fmt::format("write [0x{:x}, +{}) outside DRAM", addr, len));
        const int rc = len ? port_->mem_write(port_->ctx, addr, payload_.data() + 8, len) : 0;
        return reply(h, rc ? -1 : 0, 0);
      }
      case RTGS_WIRE_WAIT_NS: {
        if (!expect(h, 8)) return false;
        const uint64_t ns = get<uint64_t>(0);
        if (ns > uint64_t(3600) * 1000000000ull) return refuse(h, fmt::format("wait of {} ns (more than an hour)", ns));
        port_->wait_ns(port_->ctx, ns);
        return reply(h, 0, 0);
      }
      case RTGS_WIRE_NOW_NS:
        if (!expect(h, 0)) return false;
        return reply(h, 0, 0);
      case RTGS_WIRE_WAIT_IRQ: {
        if (!expect(h, 8)) return false;
        const uint64_t ns = get<uint64_t>(0);
        if (ns > uint64_t(3600) * 1000000000ull) return refuse(h, fmt::format("interrupt wait of {} ns (more than an hour)", ns));
        return reply(h, 0, uint32_t(port_->wait_irq(port_->ctx, ns)));
      }
      case RTGS_WIRE_TRACE: {
        if (payload_.size() < 4 || payload_.size() > 4 + 64) return fail("TRACE carries no or a too long call name"), false;
        const std::string what(payload_.begin() + 4, payload_.end());
        port_->trace(port_->ctx, names_.insert(what).first->c_str(), get<uint32_t>(0) != 0);  // names outlive the call
        return true;
      }
      case RTGS_WIRE_SM_RUN_FRAME: {
        if (!expect(h, sizeof(rtgs_sm_frame))) return false;
        const auto f = get<rtgs_sm_frame>(0);
        if (const std::string why = check_sm_frame(soc_, f); !why.empty()) return refuse(h, why);
        sm_error_ = std::make_shared<std::string>();
        launch_sm_frame(soc_, f, sm_error_, firmware_);
        return reply(h, 0, 0);
      }
      case RTGS_WIRE_SM_JOIN: {
        if (!expect(h, 0)) return false;
        host_.bus.sync();
        while (!soc_.sm.idle()) sc_core::wait(soc_.sm.idle_event());
        const std::string e = sm_error_ ? *sm_error_ : "";
        if (!e.empty()) log::get("serve")->warn("client {} ({}): the SMs: {}", rec_.index, rec_.name, e);
        return reply(h, 0, 0, e.data(), e.size());
      }
      case RTGS_WIRE_BYE:
        if (!expect(h, 0)) return false;
        bye_ = true;
        return reply(h, 0, 0);
    }
    return false;
  }

  Soc& soc_;
  const rtgs_port* port_;
  platform::HostCpu& host_;
  int fd_;
  ClientRecord& rec_;
  int timeout_ms_;
  bool hello_ = false, bye_ = false;
  std::vector<uint8_t> payload_, data_;
  uint8_t small_[4096 + sizeof(rtgs_wire_header) + sizeof(rtgs_wire_reply)];
  std::set<std::string> names_;
  std::shared_ptr<std::string> sm_error_;
  std::shared_ptr<const FirmwarePlugin> firmware_;
};

const char* device_state(modules::DeviceState s) {
  switch (s) {
    case modules::DeviceState::Idle: return "IDLE";
    case modules::DeviceState::Executing: return "EXECUTING";
    case modules::DeviceState::WaitPruning: return "WAIT_PRUNING";
    case modules::DeviceState::Error: return "ERROR";
  }
  return "?";
}

}  // namespace

int run_serve(const Config& cfg, const ServeOptions& o) {
  sockaddr_un addr{};
  if (o.socket.empty() || o.socket.size() >= sizeof addr.sun_path) {
    std::fprintf(stderr, "rtgs-vp serve: error: --socket '%s': a path of 1 to %zu bytes is needed\n", o.socket.c_str(),
                 sizeof addr.sun_path - 1);
    return 2;
  }
  std::shared_ptr<const FirmwarePlugin> firmware;
  if (!o.firmware.empty()) {
    try {
      firmware = FirmwarePlugin::load(o.firmware);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rtgs-vp serve: error: %s\n", e.what());
      return 2;
    }
  }
  struct stat st{};
  if (::lstat(o.socket.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      std::fprintf(stderr, "rtgs-vp serve: error: --socket %s exists and is not a socket (not replaced)\n", o.socket.c_str());
      return 2;
    }
    ::unlink(o.socket.c_str());  // a stale socket of an earlier server
  }
  const int lfd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, o.socket.c_str());
  if (lfd < 0 || ::bind(lfd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(lfd, 4) != 0) {
    std::fprintf(stderr, "rtgs-vp serve: error: cannot listen on %s: %s\n", o.socket.c_str(), std::strerror(errno));
    if (lfd >= 0) ::close(lfd);
    return 2;
  }
  if (!o.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) {
      std::fprintf(stderr, "rtgs-vp serve: error: --out %s: %s\n", o.out.c_str(), ec.message().c_str());
      ::close(lfd);
      ::unlink(o.socket.c_str());
      return 2;
    }
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;  // no SA_RESTART: accept() and recv() return EINTR
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  Soc soc("soc", cfg);
  std::unique_ptr<Tracer> tracer;
  if (!o.vcd.empty()) tracer = std::make_unique<Tracer>(soc, o.vcd, o.trace);
  std::vector<ClientRecord> clients;
  auto lg = log::get("serve");
  soc.host.app = [&](platform::HostCpu& h) {
    std::printf("rtgs-vp serve: listening on %s (wire protocol %u; SM firmware: %s)\n", o.socket.c_str(), RTGS_WIRE_VERSION,
                firmware ? firmware->describe().c_str() : "built-in");
    std::fflush(stdout);
    for (unsigned n = 1; !g_stop && (o.clients == 0 || n <= o.clients); ++n) {
      const int fd = ::accept(lfd, nullptr, nullptr);  // the simulation waits with the host CPU
      if (fd < 0) {
        if (errno == EINTR) break;
        lg->error("accept: {}", std::strerror(errno));
        break;
      }
      clients.push_back({});
      ClientRecord& rec = clients.back();
      rec.index = n;
      Session(soc, h, fd, rec, o.message_timeout_s, firmware).run();
      ::close(fd);
      // A client gone mid-frame: the SMs' frame program and the device finish (or time out) on
      // their own; then the device is reset for the next client.
      h.bus.sync();
      const auto busy = [&] {
        return !soc.sm.idle() || soc.rtgs.state() == modules::DeviceState::Executing ||
               soc.rtgs.state() == modules::DeviceState::WaitPruning;
      };
      const bool was_busy = busy();
      const std::string at = device_state(soc.rtgs.state());
      const sc_core::sc_time limit = sc_core::sc_time_stamp() + sc_core::sc_time(4 * cfg.sim.flag_timeout_us + 1000, sc_core::SC_US);
      while (busy() && sc_core::sc_time_stamp() < limit) sc_core::wait(sc_core::sc_time(1, sc_core::SC_US));
      if (soc.rtgs.state() != modules::DeviceState::Idle) h.port()->reg_write(h.port()->ctx, RTGS_REG_CONTROL, 1);
      const std::string msg = fmt::format("client {} ({}): {} after {} requests, {} doorbells{}", rec.index,
                                          rec.name.empty() ? "?" : rec.name, rec.ended, rec.requests, rec.doorbells,
                                          was_busy ? fmt::format("; the device was {} and settled to {}", at,
                                                                 device_state(soc.rtgs.state()))
                                                   : "");
      if (rec.ended == "bye") {
        std::printf("rtgs-vp serve: %s\n", msg.c_str());
        std::fflush(stdout);
      } else {
        lg->warn("{}", msg);
      }
    }
  };
  sc_core::sc_start();
  ::close(lfd);
  ::unlink(o.socket.c_str());
  if (!o.out.empty()) {
    nlohmann::json j;
    j["wire_protocol"] = RTGS_WIRE_VERSION;
    j["firmware"] = firmware ? firmware->describe() : "built-in";
    j["sim_seconds"] = sc_core::sc_time_stamp().to_seconds();
    for (const auto& c : clients)
      j["clients"].push_back({{"index", c.index}, {"name", c.name}, {"pid", c.pid}, {"requests", c.requests},
                              {"doorbells", c.doorbells}, {"refused", c.refused}, {"bytes_in", c.bytes_in},
                              {"bytes_out", c.bytes_out}, {"ended", c.ended}});
    j["protocol"]["counts"] = soc.rtgs.finding_counts();
    for (const auto& f : soc.rtgs.findings())
      j["protocol"]["findings"].push_back({{"kind", f.kind}, {"message", f.message}, {"frame", f.frame}, {"time_ns", f.time_ns}});
    j["frames_done"] = soc.rtgs.frames_done();
    std::ofstream(o.out + "/serve.json") << j.dump(2) << "\n";
  }
  std::printf("rtgs-vp serve: %zu client(s) served, %.3f us simulated\n", clients.size(), sc_core::sc_time_stamp().to_seconds() * 1e6);
  return 0;
}

}  // namespace rtgs::soc
