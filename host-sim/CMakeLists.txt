# The host simulation board: plant models behind the HAL, the scenario runner and the tuner.
add_library(ntrfc_sim STATIC
  src/plant_1p.cpp
  src/stability_1p.cpp
  src/metrics.cpp
  src/scenario_1p.cpp
  src/run_1p.cpp
  src/tune_1p.cpp
  src/report_io.cpp
  src/station_1p.cpp)
target_include_directories(ntrfc_sim PUBLIC include)
target_link_libraries(ntrfc_sim PUBLIC ntrfc::hal ntrfc::firmware ntrfc::board_linux Eigen3::Eigen
                      PRIVATE tomlplusplus::tomlplusplus Threads::Threads)
target_compile_options(ntrfc_sim PRIVATE -Wall -Wextra -Wshadow)

# The desktop's programs; a cross build (the aarch64 board) needs only the library, for its tests.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(ntrfc-1p src/main_1p.cpp)
  target_link_libraries(ntrfc-1p PRIVATE ntrfc_sim)
  target_compile_options(ntrfc-1p PRIVATE -Wall -Wextra -Wshadow)

  # The 1P laboratory on a CAN interface, for ntrfc-board (Linux: SocketCAN).
  add_executable(ntrfc-sim src/main_sim.cpp)
  target_link_libraries(ntrfc-sim PRIVATE ntrfc_sim ntrfc::socketcan)
  target_compile_options(ntrfc-sim PRIVATE -Wall -Wextra -Wshadow)
endif()
