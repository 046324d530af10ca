// libFuzzer target: the --pose / --intrinsics / --size / --depth-scale / --format string parsers.
// See fuzz_checks.hpp for the properties checked; run with scripts/fuzz.sh cli SECONDS.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rtgs::fuzz::check_cli(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
