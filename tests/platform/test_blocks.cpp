// The shared-memory block layouts: the C structs of rtgs_blocks.h (compiled as C99 in
// blocks_c.c) and the firmware's C++ structs put every field at the same offset and size.
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstring>
#include <map>
#include <string>
#include <utility>

#include "blocks_c.h"
#include "rtgs/firmware/device_blocks.hpp"
#include "rtgs/firmware/formats.hpp"
#include "rtgs/firmware/kernels.hpp"
#include "rtgs/platform/flags.hpp"

using namespace rtgs;

namespace {
using Key = std::pair<std::string, std::string>;
std::map<Key, std::pair<size_t, size_t>> cxx_fields() {
  std::map<Key, std::pair<size_t, size_t>> m;
#define ROW(B, T, f, cf) m[{B, #cf}] = {offsetof(T, f), sizeof(T::f)};
  ROW("rtgs_flag", platform::Flag, seq, seq)
  ROW("rtgs_flag", platform::Flag, frame, frame_id)
  ROW("rtgs_flag", platform::Flag, iter, iteration)
  ROW("rtgs_flag", platform::Flag, value, value)
#define POSE(f, off, bytes) ROW("rtgs_pose_block", firmware::PoseBlock, f, f)
#define STATS(f, off, bytes) ROW("rtgs_stats_header", firmware::StatsHeader, f, f)
#define ITER(f, off, bytes) ROW("rtgs_iteration_stats", firmware::IterationStats, f, f)
#define OPT(f, off, bytes) ROW("rtgs_optimizer_header", firmware::OptimizerHeader, f, f)
  RTGS_POSE_BLOCK_FIELDS(POSE)
  RTGS_STATS_HEADER_FIELDS(STATS)
  RTGS_ITERATION_STATS_FIELDS(ITER)
  RTGS_OPTIMIZER_HEADER_FIELDS(OPT)
#undef ROW
  return m;
}
}  // namespace

TEST_CASE("C and C++ lay out every shared-memory block alike", "[blocks]") {
  CHECK(c_standard() == 199901L);  // blocks_c.c is compiled as C99, like the driver
  const auto cxx = cxx_fields();
  size_t compared = 0, rows = 0;
  for (const c_field* f = c_fields; f->block; ++f, ++rows) {
    auto it = cxx.find({f->block, f->field});
    if (it == cxx.end()) continue;  // a block whose C++ side is the C struct itself
    INFO(f->block << "." << f->field);
    CHECK(it->second.first == f->offset);
    CHECK(it->second.second == f->bytes);
    ++compared;
  }
  CHECK(compared == cxx.size());  // every C++ field has its C counterpart
  CHECK(rows > compared);        // and the blocks the C++ side takes as C structs are listed too
  const std::map<std::string, size_t> cxx_size = {{"rtgs_flag", sizeof(platform::Flag)},
                                                  {"rtgs_pose_block", sizeof(firmware::PoseBlock)},
                                                  {"rtgs_stats_header", sizeof(firmware::StatsHeader)},
                                                  {"rtgs_iteration_stats", sizeof(firmware::IterationStats)},
                                                  {"rtgs_optimizer_header", sizeof(firmware::OptimizerHeader)},
                                                  {"rtgs_projected_record", size_t(firmware::kProjRecordBytes)}};
  for (const c_field* s = c_sizes; s->block; ++s) {
    INFO(s->block);
    if (auto it = cxx_size.find(s->block); it != cxx_size.end()) CHECK(it->second == s->offset);
  }
}

TEST_CASE("the block headers' magics are the firmware's", "[blocks]") {
  CHECK(firmware::kPoseMagic == 0x53505452u);
  CHECK(firmware::kObsMagic == 0x424F5452u);
  CHECK(firmware::kStatsMagic == 0x54535452u);
  CHECK(firmware::kOptMagic == 0x504F5452u);
  // A pose block written by C++ reads back through the C struct.
  firmware::PoseBlock p;
  p.T_cw[3] = 1.5f;
  p.grad_b = -2.0f;
  rtgs_pose_block c;
  static_assert(sizeof c == sizeof p);
  std::memcpy(&c, &p, sizeof c);
  CHECK(c.magic == RTGS_POSE_BLOCK_MAGIC);
  CHECK(c.T_cw[3] == 1.5f);
  CHECK(c.grad_b == -2.0f);
}
