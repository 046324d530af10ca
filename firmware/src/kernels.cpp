#include "rtgs/firmware/kernels.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "rtgs/common/host_profile.hpp"
#include "rtgs/golden/parallel.hpp"

namespace rtgs::firmware {
namespace {

// The headers as blocks.yaml defines them (rtgs_blocks.h).
using StoreHeader = rtgs_store_header;
using ProjHeader = rtgs_projected_header;

// Copies between a block image and the arrays: collected, then made at once (split over the
// host threads when large: golden::parallel_copy).
class Copier {
 public:
  explicit Copier(int threads) : threads_(threads) {}
  template <class T>
  void take(const uint8_t*& p, std::vector<T>& v, size_t count) {
    v.resize(count);
    spans_.push_back({v.data(), p, count * sizeof(T)});
    p += count * sizeof(T);
  }
  template <class T>
  void emit(uint8_t*& p, const std::vector<T>& v) {
    spans_.push_back({p, v.data(), v.size() * sizeof(T)});
    p += v.size() * sizeof(T);
  }
  void run() {
    golden::parallel_copy(spans_, threads_);
    spans_.clear();
  }

 private:
  int threads_;
  std::vector<golden::CopySpan> spans_;
};

// The block images are written and read in place (BusMaster::write_direct / read_direct: the
// same transactions as a write()/read() of the whole image, without the staging copy).
bool store_header_ok(const StoreHeader& h) { return h.magic == kStoreMagic && h.sh_degree <= 3 && h.isotropic <= 1; }

// The store's arrays (after the header) into m, for n Gaussians of m's layout.
void take_store_body(const uint8_t* p, size_t n, golden::GaussianMap<float>& m, int threads = 1) {
  Copier c(threads);
  for (auto g : golden::kAllGroups) c.take(p, m.group(g), n * size_t(m.stride(g)));
  c.run();
}

void put_store_image(uint8_t* p, const golden::GaussianMap<float>& m, int threads = 1) {
  const StoreHeader h{kStoreMagic, uint32_t(m.size()), uint32_t(m.sh_degree), m.isotropic ? 1u : 0u};
  std::memcpy(p, &h, sizeof h);
  p += sizeof h;
  Copier c(threads);
  for (auto g : golden::kAllGroups) c.emit(p, m.group(g));
  c.run();
}

}  // namespace

uint64_t store_bytes(size_t n, int sh_degree, bool isotropic) {
  const uint64_t floats = 3 + 3 + 3 * uint64_t(golden::sh_rest_count(sh_degree)) + 1 + (isotropic ? 1 : 3) + 4;
  return sizeof(StoreHeader) + floats * 4 * n;
}

std::vector<uint8_t> serialize_store(const golden::GaussianMap<float>& m) {
  m.check();
  std::vector<uint8_t> out(store_bytes(m.size(), m.sh_degree, m.isotropic));
  put_store_image(out.data(), m);
  return out;
}

void serialize_store_into(const golden::GaussianMap<float>& m, uint8_t* dst, int threads) {
  m.check();
  put_store_image(dst, m, threads);
}

golden::GaussianMap<float> load_store(platform::BusMaster& bus, uint64_t addr) {
  golden::GaussianMap<float> m;
  load_store_into(bus, addr, m);
  return m;
}

void load_store_into(platform::BusMaster& bus, uint64_t addr, golden::GaussianMap<float>& m, int threads,
                     bool functional) {
  StoreHeader h{};
  if (functional) bus.read_functional(addr, sizeof h, [&](const uint8_t* p) { std::memcpy(&h, p, sizeof h); });
  else bus.read(addr, &h, sizeof h);
  if (!store_header_ok(h)) throw std::runtime_error(fmt::format("no Gaussian store at 0x{:x} (bad header)", addr));
  const uint64_t body = store_bytes(h.n, int(h.sh_degree), h.isotropic != 0) - sizeof h;
  m.sh_degree = int(h.sh_degree);
  m.isotropic = h.isotropic != 0;
  auto take = [&](const uint8_t* p) { take_store_body(p, h.n, m, threads); };
  if (body == 0) take_store_body(reinterpret_cast<const uint8_t*>(&h), 0, m);  // empty: every array to size 0 (nothing read)
  else if (functional) bus.read_functional(addr + sizeof h, body, take);
  else bus.read_direct(addr + sizeof h, body, take);
}

StoreLayout store_layout(size_t n, int sh_degree, bool isotropic) {
  golden::GaussianMap<float> shape;
  shape.sh_degree = sh_degree;
  shape.isotropic = isotropic;
  StoreLayout l;
  uint64_t off = sizeof(StoreHeader);
  for (auto g : golden::kAllGroups) {
    const uint32_t elem = uint32_t(shape.stride(g)) * 4;
    l.arrays.push_back(off);
    l.elem_bytes.push_back(elem);
    off += uint64_t(elem) * n;
  }
  l.bytes = off;
  return l;
}

void write_store_functional(platform::BusMaster& bus, uint64_t addr, const golden::GaussianMap<float>& map, int threads) {
  map.check();
  bus.write_functional(addr, store_bytes(map.size(), map.sh_degree, map.isotropic),
                       [&](uint8_t* p) { put_store_image(p, map, threads); });
}

void parse_store_into(const uint8_t* img, golden::GaussianMap<float>& m, int64_t expect_n, int threads) {
  StoreHeader h{};
  std::memcpy(&h, img, sizeof h);
  if (!store_header_ok(h)) throw std::runtime_error("no Gaussian store (bad header)");
  if (expect_n >= 0 && (int64_t(h.n) != expect_n || int(h.sh_degree) != m.sh_degree || (h.isotropic != 0) != m.isotropic))
    throw std::runtime_error(fmt::format("the store holds {} Gaussians (SH degree {}, isotropic {}), expected {} (SH degree {}, isotropic {})",
                                         h.n, h.sh_degree, h.isotropic, expect_n, m.sh_degree, m.isotropic ? 1 : 0));
  m.sh_degree = int(h.sh_degree);
  m.isotropic = h.isotropic != 0;
  take_store_body(img + sizeof h, h.n, m, threads);
}

void write_store(platform::BusMaster& bus, uint64_t addr, const golden::GaussianMap<float>& map, int threads) {
  map.check();
  bus.write_direct(addr, store_bytes(map.size(), map.sh_degree, map.isotropic),
                   [&](uint8_t* p) { put_store_image(p, map, threads); });
}

ProjectedLayout projected_layout(size_t n, size_t keys, size_t tiles, size_t sub_ranges, size_t sub_keys) {
  ProjectedLayout l;
  l.records = sizeof(ProjHeader);
  l.list = l.records + uint64_t(n) * kProjRecordBytes;
  l.ranges = l.list + 4 * uint64_t(keys);
  l.sub_ranges = l.ranges + 8 * uint64_t(tiles);
  l.sub_list = l.sub_ranges + 4 * uint64_t(sub_ranges);
  l.end = l.sub_list + 4 * uint64_t(sub_keys);
  return l;
}

uint64_t projected_bytes(const ProjectedBlock& b) {
  return projected_layout(b.proj.radius.size(), b.bins.gaussian.size(), b.bins.range.size() / 2, b.sub.range.size(),
                          b.sub.gaussian.size())
      .end;
}

namespace {
// One 2D Gaussian as the block stores it (kProjRecordBytes): the attributes a Rendering Engine
// needs, in one place, so that its fetch is one record per Gaussian.
using ProjRecord = rtgs_projected_record;
constexpr size_t kRecordChunk = 4096;
}  // namespace

void write_projected(platform::BusMaster& bus, uint64_t addr, const ProjectedBlock& b, int threads) {
  const auto& p = b.proj;
  ProjHeader h{kProjectedMagic, uint32_t(p.radius.size()), uint32_t(b.bins.gaussian.size()), uint32_t(b.bins.grid_x),
               uint32_t(b.bins.grid_y), uint32_t(b.bins.tile), uint32_t(p.width), uint32_t(p.height),
               b.cam.fx, b.cam.fy, b.cam.cx, b.cam.cy, {}, b.store_addr, b.dilation,
               uint32_t(b.sub.gaussian.size()), b.sub.empty() ? 0u : uint32_t(b.sub.per_tile), 0};
  const auto T = b.cam.T_cw();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) h.T_cw[r * 4 + c] = T(r, c);
  const size_t n = p.radius.size();
  bus.write_direct(addr, projected_bytes(b), [&](uint8_t* o) {
    std::memcpy(o, &h, sizeof h);
    auto* rec = reinterpret_cast<ProjRecord*>(o + sizeof h);
    golden::parallel_for(threads, (n + kRecordChunk - 1) / kRecordChunk, [&](size_t c, int) {
      for (size_t i = c * kRecordChunk, e = std::min(n, i + kRecordChunk); i < e; ++i) {
        ProjRecord& r = rec[i];
        r.mean2d[0] = p.mean2d[2 * i];
        r.mean2d[1] = p.mean2d[2 * i + 1];
        for (int k = 0; k < 3; ++k) {
          r.conic[k] = p.conic[3 * i + size_t(k)];
          r.rgb[k] = p.rgb[3 * i + size_t(k)];
        }
        r.opacity = p.opacity[i];
        r.depth = p.depth[i];
        r.radius = p.radius[i];
        r.pad = 0;
      }
    });
    uint8_t* q = o + sizeof h + n * kProjRecordBytes;
    Copier c(threads);
    c.emit(q, b.bins.gaussian);
    c.emit(q, b.bins.range);
    if (!b.sub.empty()) {
      c.emit(q, b.sub.range);
      c.emit(q, b.sub.gaussian);
    }
    c.run();
  });
}

ProjectedBlock read_projected(platform::BusMaster& bus, uint64_t addr) {
  ProjectedBlock b;
  read_projected_into(bus, addr, b);
  return b;
}

void read_projected_into(platform::BusMaster& bus, uint64_t addr, ProjectedBlock& b, int threads, bool functional) {
  ProjHeader h{};
  if (functional) bus.read_functional(addr, sizeof h, [&](const uint8_t* p) { std::memcpy(&h, p, sizeof h); });
  else bus.read(addr, &h, sizeof h);
  if (h.magic != kProjectedMagic)
    throw std::runtime_error(fmt::format("no projected-Gaussian block at 0x{:x} (bad header)", addr));
  // What the block does not carry stays as in a fresh ProjectedBlock.
  b.proj.sh_degree = 0;
  b.proj.clamped.clear();
  b.proj.cov3d.clear();
  b.proj.rect.clear();
  b.proj.tiles_touched.clear();
  b.bins.grid_x = int(h.grid_x);
  b.bins.grid_y = int(h.grid_y);
  b.bins.tile = int(h.tile);
  b.proj.width = int(h.width);
  b.proj.height = int(h.height);
  b.proj.tile = int(h.tile);
  b.proj.grid_x = int(h.grid_x);
  b.proj.grid_y = int(h.grid_y);
  b.cam.width = int(h.width);
  b.cam.height = int(h.height);
  b.cam.fx = h.fx;
  b.cam.fy = h.fy;
  b.cam.cx = h.cx;
  b.cam.cy = h.cy;
  golden::Mat4<float> T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = h.T_cw[r * 4 + c];
  b.cam.set_T_cw(T);
  b.store_addr = h.store_addr;
  b.dilation = h.dilation;
  const size_t n = h.n, tiles = size_t(h.grid_x) * h.grid_y;
  const size_t sub_ranges = h.sub_per_tile ? tiles * h.sub_per_tile + 1 : 0;
  const size_t body = n * kProjRecordBytes + 4 * (size_t(h.keys) + 2 * tiles + sub_ranges + size_t(h.sub_keys));
  auto consume = [&](const uint8_t* p) {
    auto& pr = b.proj;
    pr.radius.resize(n);
    pr.mean2d.resize(2 * n);
    pr.conic.resize(3 * n);
    pr.opacity.resize(n);
    pr.depth.resize(n);
    pr.rgb.resize(3 * n);
    const auto* rec = reinterpret_cast<const ProjRecord*>(p);
    golden::parallel_for(threads, (n + kRecordChunk - 1) / kRecordChunk, [&](size_t c, int) {
      for (size_t i = c * kRecordChunk, e = std::min(n, i + kRecordChunk); i < e; ++i) {
        ProjRecord r;
        std::memcpy(&r, rec + i, sizeof r);
        pr.mean2d[2 * i] = r.mean2d[0];
        pr.mean2d[2 * i + 1] = r.mean2d[1];
        for (int k = 0; k < 3; ++k) {
          pr.conic[3 * i + size_t(k)] = r.conic[k];
          pr.rgb[3 * i + size_t(k)] = r.rgb[k];
        }
        pr.opacity[i] = r.opacity;
        pr.depth[i] = r.depth;
        pr.radius[i] = r.radius;
      }
    });
    p += n * kProjRecordBytes;
    Copier c(threads);
    c.take(p, b.bins.gaussian, h.keys);
    c.take(p, b.bins.range, 2 * tiles);
    b.sub.per_tile = h.sub_per_tile ? int(h.sub_per_tile) : 16;
    c.take(p, b.sub.range, sub_ranges);
    c.take(p, b.sub.gaussian, h.sub_keys);
    c.run();
  };
  if (functional) {
    if (body > 0) bus.read_functional(addr + sizeof h, body, consume);
    else consume(reinterpret_cast<const uint8_t*>(&h));
    return;
  }
  if (body > 0) bus.read_direct(addr + sizeof h, body, consume);
  else consume(reinterpret_cast<const uint8_t*>(&h));  // empty: every array to size 0 (nothing read)
}

PreprocessStats kernel_preprocess(platform::SmCluster& sm, uint64_t store_addr, const golden::Camera<float>& cam,
                                  const golden::RasterSettings& rs, const uint8_t* active_mask, bool resort,
                                  ProjectedBlock& prev, uint64_t out_addr,
                                  const std::function<void(golden::Projected<float>&)>& on_projected,
                                  golden::Lookahead* ahead) {
  RTGS_HOST_SCOPE("sm.firmware");
  const auto& c = sm.config().sm;
  PreprocessStats st;
  sm.compute("launch", c.launch_us * 1e3);
  thread_local golden::GaussianMap<float> map;  // its buffers are reused call to call
  load_store_into(sm.bus, store_addr, map, rs.threads);
  st.gaussians = map.size();
  ProjectedBlock b;
  b.cam = cam;
  b.store_addr = store_addr;
  b.dilation = float(rs.dilation);
  const bool subtiles = sm.config().re.fragment_rule != "tile_list";
  // Computed ahead only for a plain iteration (no mask, no observer, a fresh sort).
  const bool taken = ahead != nullptr && active_mask == nullptr && !on_projected && resort &&
                     ahead->take_projection(map, cam, rs, subtiles, b.proj, b.bins, b.sub);
  if (!taken) b.proj = golden::preprocess(map, cam, rs, active_mask);
  if (on_projected) on_projected(b.proj);
  for (int32_t r : b.proj.radius) st.visible += r > 0;
  st.preprocess_ns = c.preprocess_ns_per_gaussian * double(map.size());
  sm.compute("preprocess", st.preprocess_ns);
  const bool reuse = !resort && !prev.bins.range.empty() && prev.proj.radius.size() == map.size() &&
                     prev.bins.grid_x == (cam.width + rs.tile - 1) / rs.tile &&
                     prev.bins.grid_y == (cam.height + rs.tile - 1) / rs.tile;
  if (reuse) {
    b.bins = prev.bins;
  } else {
    if (!taken) b.bins = golden::bin(b.proj, cam, rs);
    st.sorted = true;
    st.sort_ns = c.sort_ns_per_key * double(b.bins.num_intersections());
    sm.compute("sort", st.sort_ns);
  }
  // With a subtile-level fragment rule (re.fragment_rule; docs/units.md) the SMs also intersect
  // the tile lists at subtile granularity, every iteration: a list kept from the last re-sort
  // would miss the Gaussians that moved into a subtile since, which a reused tile list (a
  // tile's Gaussians, a superset) does not.
  if (subtiles) {
    if (!taken) b.sub = golden::bin_subtiles(b.proj, b.bins, rs);
    st.subtile_tests = b.sub.tests;
    st.subtile_keys = b.sub.gaussian.size();
    st.subtile_ns = c.subtile_ns_per_entry * double(b.sub.tests);
    sm.compute("subtile_lists", st.subtile_ns);
  }
  st.keys = b.bins.num_intersections();
  write_projected(sm.bus, out_addr, b, rs.threads);
  prev = std::move(b);
  return st;
}

size_t kernel_prune(platform::SmCluster& sm, uint64_t score_addr, size_t n, size_t count, std::vector<uint8_t>& mask) {
  RTGS_HOST_SCOPE("sm.firmware");
  if (mask.size() != n) throw std::invalid_argument("kernel_prune: mask size differs from the Gaussian count");
  std::vector<float> score(n);
  if (n) sm.bus.read(score_addr, score.data(), n * 4);
  std::vector<uint32_t> idx;
  idx.reserve(n);
  for (uint32_t i = 0; i < n; ++i)
    if (mask[i]) idx.push_back(i);
  count = std::min(count, idx.size());
  // Lowest scores first; ties by index so the result is deterministic.
  std::partial_sort(idx.begin(), idx.begin() + long(count), idx.end(), [&](uint32_t a, uint32_t b) {
    return score[a] < score[b] || (score[a] == score[b] && a < b);
  });
  for (size_t k = 0; k < count; ++k) mask[idx[k]] = 0;
  sm.compute("prune", sm.config().sm.prune_ns_per_gaussian * double(n));
  return count;
}

}  // namespace rtgs::firmware
