// Catch2 entry point for tests that link SystemC: libsystemc provides main() and calls
// sc_main(), which runs the Catch session. Test cases elaborate and sc_start themselves.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <systemc>  // declares sc_main with C linkage

int sc_main(int argc, char** argv) { return Catch::Session().run(argc, argv); }
