// Catch2 entry point for tests that link SystemC: libsystemc provides main() and calls
// sc_main(), which runs the Catch session. Test cases elaborate and sc_start themselves.
// RTGS_LOG=<spec> (same syntax as rtgs-vp --log) turns on logging while debugging a test.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <cstdlib>
#include <systemc>  // declares sc_main with C linkage

#include "rtgs/common/log.hpp"

int sc_main(int argc, char** argv) {
  if (const char* spec = std::getenv("RTGS_LOG")) rtgs::log::configure(spec);
  return Catch::Session().run(argc, argv);
}
