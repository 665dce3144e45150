# libFuzzer harnesses, one per decoder family (docs/fuzzing.md), built by the preset fuzz. Each
# is also a ctest: a short run from its committed seed corpus (corpus/NAME), under ASan + UBSan.
set(NTRFC_FUZZ_SECONDS 5 CACHE STRING "length of each harness's ctest run, in seconds")
find_package(tomlplusplus REQUIRED)

# The loaders and what they call, without the rest of host-sim and the board (keeps the
# sanitized clang build short). Routh-Hurwitz code is plain arithmetic: -O0 compiles its
# Eigen-heavy neighbours fast.
add_library(ntrfc_fuzz_loaders STATIC
  ${PROJECT_SOURCE_DIR}/host-sim/src/scenario_1p.cpp
  ${PROJECT_SOURCE_DIR}/host-sim/src/scenario_6dof.cpp
  ${PROJECT_SOURCE_DIR}/host-sim/src/stability_1p.cpp)
target_include_directories(ntrfc_fuzz_loaders PUBLIC ${PROJECT_SOURCE_DIR}/host-sim/include)
target_link_libraries(ntrfc_fuzz_loaders PUBLIC ntrfc::hal ntrfc::config Eigen3::Eigen)
set_source_files_properties(${PROJECT_SOURCE_DIR}/host-sim/src/stability_1p.cpp PROPERTIES COMPILE_OPTIONS -O0)

add_custom_target(fuzzers)

function(ntrfc_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/host-sim/include)  # the emulators
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra -Wshadow)
  add_dependencies(fuzzers fuzz_${name})
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:fuzz_${name}> ${name}
                   -max_total_time=${NTRFC_FUZZ_SECONDS})
  set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 120)
endfunction()

ntrfc_fuzzer(canopen ntrfc::hal)
ntrfc_fuzzer(ati ntrfc::hal)
ntrfc_fuzzer(netft ntrfc::hal)
ntrfc_fuzzer(master_udp ntrfc::master_udp)
ntrfc_fuzzer(master_link ntrfc::hal)
ntrfc_fuzzer(candump ntrfc::can_log)
ntrfc_fuzzer(pcap ntrfc::can_log)
ntrfc_fuzzer(scenario ntrfc_fuzz_loaders)
ntrfc_fuzzer(scenario_6dof ntrfc_fuzz_loaders)
ntrfc_fuzzer(board_config ntrfc_fuzz_loaders)

# Writes the binary seeds of corpus/ (not part of the test run; see write_seeds.cpp).
add_executable(fuzz_write_seeds EXCLUDE_FROM_ALL write_seeds.cpp)
target_link_libraries(fuzz_write_seeds PRIVATE ntrfc::can_log)
