# Benchmarks (Google Benchmark). Figures go to the README; nothing here is asserted in a test.
add_executable(ntrfc-bench bench_1p.cpp)
target_link_libraries(ntrfc-bench PRIVATE ntrfc_sim benchmark::benchmark)
target_compile_definitions(ntrfc-bench PRIVATE NTRFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
