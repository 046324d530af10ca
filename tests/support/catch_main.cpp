// Catch2 main shared by every test executable. SystemC tests build their modules inside a
// test case and call sc_start themselves; CTest runs each test case in its own process.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
