#include "rtgs/firmware/formats.hpp"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace rtgs::firmware {

namespace {
using ObsHeader = rtgs_observation_header;  // blocks.yaml
}  // namespace

uint64_t observation_bytes(int w, int h, bool depth, bool edge) {
  return sizeof(ObsHeader) + uint64_t(w) * h * 4 * (3 + (depth ? 1 : 0) + (edge ? 1 : 0));
}

uint64_t observation_bytes(const golden::Observation<float>& o) {
  const int w = o.color.w, h = o.color.h;
  if (o.color.c != 3) throw std::invalid_argument("observation colour must have 3 planes");
  const bool hd = !o.depth.empty(), he = !o.edge.empty();
  if ((hd && (o.depth.w != w || o.depth.h != h)) || (he && (o.edge.w != w || o.edge.h != h)))
    throw std::invalid_argument("observation planes differ in size");
  return observation_bytes(w, h, hd, he);
}

void serialize_observation_into(const golden::Observation<float>& o, uint8_t* dst) {
  observation_bytes(o);  // validates
  const bool hd = !o.depth.empty(), he = !o.edge.empty();
  const ObsHeader hdr{kObsMagic, uint32_t(o.color.w), uint32_t(o.color.h), (hd ? 1u : 0u) | (he ? 2u : 0u)};
  std::memcpy(dst, &hdr, sizeof hdr);
  uint8_t* p = dst + sizeof hdr;
  auto put = [&](const std::vector<float>& v) {
    if (!v.empty()) std::memcpy(p, v.data(), v.size() * 4);
    p += v.size() * 4;
  };
  put(o.color.data);
  if (hd) put(o.depth.data);
  if (he) put(o.edge.data);
}

std::vector<uint8_t> serialize_observation(const golden::Observation<float>& o) {
  std::vector<uint8_t> out(observation_bytes(o));
  serialize_observation_into(o, out.data());
  return out;
}

void read_observation_into(platform::BusMaster& bus, uint64_t addr, uint32_t max_bytes, golden::Observation<float>& o,
                           bool functional) {
  auto rd = [&](uint64_t a, void* dst, size_t len) {
    if (functional) bus.read_functional(a, len, [&](const uint8_t* p) { std::memcpy(dst, p, len); });
    else bus.read(a, dst, len);
  };
  ObsHeader h{};
  rd(addr, &h, sizeof h);
  if (h.magic != kObsMagic || h.w == 0 || h.h == 0 || h.w > 16384 || h.h > 16384)
    throw std::runtime_error(fmt::format("no observation block at 0x{:x} (bad header)", addr));
  const bool hd = h.flags & 1u, he = h.flags & 2u;
  const uint64_t bytes = observation_bytes(int(h.w), int(h.h), hd, he);
  if (max_bytes && bytes > max_bytes)
    throw std::runtime_error(fmt::format("observation at 0x{:x} needs {} bytes but IMAGE_SIZE is {}", addr, bytes,
                                         max_bytes));
  // (every element is overwritten by the reads below: resize only)
  auto shape = [&](golden::Image<float>& im, int channels) {
    im.w = int(h.w);
    im.h = int(h.h);
    im.c = channels;
    im.data.resize(size_t(h.w) * h.h * size_t(channels));
  };
  shape(o.color, 3);
  rd(addr + sizeof h, o.color.data.data(), o.color.data.size() * 4);
  uint64_t off = addr + sizeof h + o.color.data.size() * 4;
  if (hd) {
    shape(o.depth, 1);
    rd(off, o.depth.data.data(), o.depth.data.size() * 4);
    off += o.depth.data.size() * 4;
  } else {
    o.depth = golden::Image<float>();
  }
  if (he) {
    shape(o.edge, 1);
    rd(off, o.edge.data.data(), o.edge.data.size() * 4);
  } else {
    o.edge = golden::Image<float>();
  }
}

golden::Observation<float> read_observation(platform::BusMaster& bus, uint64_t addr, uint32_t max_bytes) {
  golden::Observation<float> o;
  read_observation_into(bus, addr, max_bytes, o);
  return o;
}

}  // namespace rtgs::firmware
