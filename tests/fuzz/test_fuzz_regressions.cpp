// Replays the fuzzing inputs kept in the tree through the same checks as the libFuzzer targets:
// tests/fuzz/regressions/<target>/* (inputs that once crashed or broke a check, now fixed) and
// the seed corpora tests/fuzz/corpus/<target>/*. Runs in the normal build, without libFuzzer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_checks.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputs(const std::string& kind, const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(RTGS_FUZZ_DIR) / kind / target;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void replay(const std::string& target, const std::function<void(const std::string&)>& check) {
  size_t n = 0;
  for (const char* kind : {"regressions", "corpus"})
    for (const fs::path& p : inputs(kind, target)) {
      INFO(p.string());
      CHECK_NOTHROW(check(contents(p)));
      ++n;
    }
  CHECK(n > 0);
}

}  // namespace

TEST_CASE("fuzz inputs: PLY reader", "[fuzz]") { replay("ply", rtgs::fuzz::check_ply); }
TEST_CASE("fuzz inputs: configuration loader and --set", "[fuzz]") { replay("config", rtgs::fuzz::check_config); }
TEST_CASE("fuzz inputs: TUM lists and trajectories", "[fuzz]") { replay("tum", rtgs::fuzz::check_tum); }
TEST_CASE("fuzz inputs: Replica traj.txt", "[fuzz]") { replay("replica", rtgs::fuzz::check_replica); }
TEST_CASE("fuzz inputs: command-line strings", "[fuzz]") { replay("cli", rtgs::fuzz::check_cli); }
