# Google Benchmark programs (only configured when the benchmark package is found).
# rtgs_golden_bench: golden rasterizer Steps 1-5 at 640x480 (see golden_bench.cpp).
add_executable(rtgs_golden_bench golden_bench.cpp)
target_link_libraries(rtgs_golden_bench PRIVATE rtgs_golden benchmark::benchmark)
rtgs_target_defaults(rtgs_golden_bench)
target_compile_options(rtgs_golden_bench PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
