// Logging: per-module levels resolved from the --log spec.
#include <catch2/catch.hpp>

#include "rtgs/common/log.hpp"

using namespace rtgs::log;

TEST_CASE("log spec resolves levels by name, prefix and component", "[log]") {
  configure("re=debug,gmu=info,top.l2=error");
  CHECK(level_for("top.rtgs.re3") == spdlog::level::debug);
  CHECK(level_for("re") == spdlog::level::debug);
  CHECK(level_for("top.rtgs.gmu0") == spdlog::level::info);
  CHECK(level_for("top.l2") == spdlog::level::err);
  CHECK(level_for("top.l2.tags") == spdlog::level::err);
  CHECK(level_for("top.regs") == spdlog::level::warn);  // "re" must not match "regs"
  configure("info");
  CHECK(level_for("anything") == spdlog::level::info);
  configure("");
  CHECK(level_for("anything") == spdlog::level::warn);
  CHECK_THROWS_AS(configure("re=loud"), LogSpecError);
  CHECK_THROWS_AS(configure("=debug"), LogSpecError);
}

TEST_CASE("loggers created before configure pick up new levels", "[log]") {
  configure("");
  auto l = get("top.pe7");
  CHECK(l->level() == spdlog::level::warn);
  configure("pe=trace");
  CHECK(l->level() == spdlog::level::trace);
  configure("");
}
