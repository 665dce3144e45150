# Benchmarks (Google Benchmark), one binary. Figures go to the README; nothing here is
# asserted in a test. KDL is linked only here and in the tests, as the reference to beat.
find_package(orocos_kdl REQUIRED)
# Built on demand (tools/ntrfc bench), not by the default build that the tests need.
add_executable(ntrfc-bench EXCLUDE_FROM_ALL bench_1p.cpp bench_6dof.cpp)
target_link_libraries(ntrfc-bench PRIVATE ntrfc_sim benchmark::benchmark ${orocos_kdl_LIBRARIES})
target_include_directories(ntrfc-bench PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/board/cortex-m/vectors)
target_compile_definitions(ntrfc-bench PRIVATE NTRFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The instruction counter's driver (run under callgrind by tools/bench/icount).
add_executable(ntrfc-icount EXCLUDE_FROM_ALL icount_6dof.cpp)
target_link_libraries(ntrfc-icount PRIVATE ntrfc::firmware ${orocos_kdl_LIBRARIES})
target_include_directories(ntrfc-icount PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/board/cortex-m/vectors)

# The board's real-time loop on the 6-dof board against Station6 in-process, beside cyclictest
# (tools/bench/rt-latency).
if(TARGET ntrfc_station6)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(ntrfc-rt-latency EXCLUDE_FROM_ALL rt_latency.cpp)
  target_link_libraries(ntrfc-rt-latency PRIVATE ntrfc_station6 ntrfc::board_linux ntrfc::config nlohmann_json::nlohmann_json)
  target_compile_definitions(ntrfc-rt-latency PRIVATE NTRFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(ntrfc-rt-latency PRIVATE -Wall -Wextra -Wshadow)
endif()
