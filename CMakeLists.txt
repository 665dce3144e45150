cmake_minimum_required(VERSION 3.25)
project(ntrfc VERSION 0.1.0 LANGUAGES CXX)

# The firmware core and the HAL build everywhere; the host-sim, tests and benchmarks only on
# the desktop (cross builds for boards turn them off).
option(NTRFC_BUILD_HOST "Build host-sim, tests and benchmarks" ON)
option(NTRFC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NTRFC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(NTRFC_SANITIZE=1)
endif()

# libFuzzer harnesses of the decoders and loaders (tests/fuzz, preset fuzz): clang only, every
# translation unit instrumented for the fuzzer and under ASan + UBSan.
option(NTRFC_FUZZ "Build the libFuzzer harnesses (clang; with NTRFC_BUILD_HOST off)" OFF)
if(NTRFC_FUZZ)
  if(NTRFC_BUILD_HOST)
    message(FATAL_ERROR "NTRFC_FUZZ builds the harnesses alone: configure it with NTRFC_BUILD_HOST=OFF (preset fuzz)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(board)

if(NTRFC_BUILD_HOST)
  find_package(tomlplusplus REQUIRED)
  find_package(Threads REQUIRED)
  add_subdirectory(host-sim)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  find_package(benchmark REQUIRED)
  add_subdirectory(tools/bench)
endif()

if(NTRFC_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
