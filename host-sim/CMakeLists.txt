# The host simulation board: plant models behind the HAL, the scenario runner and the tuner.
add_library(ntrfc_sim STATIC
  src/plant_1p.cpp
  src/stability_1p.cpp
  src/metrics.cpp
  src/scenario_1p.cpp
  src/run_1p.cpp
  src/tune_1p.cpp
  src/envsweep_1p.cpp
  src/report_io.cpp)
target_include_directories(ntrfc_sim PUBLIC include)
ntrfc_sanitizer_o0(${CMAKE_CURRENT_SOURCE_DIR}/src/stability_1p.cpp)
target_link_libraries(ntrfc_sim PUBLIC ntrfc::hal ntrfc::firmware ntrfc::config Eigen3::Eigen
                      PRIVATE Threads::Threads)
target_compile_options(ntrfc_sim PRIVATE -Wall -Wextra -Wshadow)

# The 1P laboratory behind CAN (the station: drive, F/T sensor, operator's station), for ntrfc-sim
# and the board's tests.
add_library(ntrfc_station STATIC src/station_1p.cpp)
target_link_libraries(ntrfc_station PUBLIC ntrfc_sim ntrfc::udp)  # UDP: the Net F/T emulator's socket
if(TARGET ntrfc::master_udp)  # the stations speak the master link over UDP too (host builds with libsodium)
  target_link_libraries(ntrfc_station PUBLIC ntrfc::master_udp)
  target_compile_definitions(ntrfc_station PUBLIC NTRFC_HAVE_MASTER_UDP=1)
endif()
target_compile_options(ntrfc_station PRIVATE -Wall -Wextra -Wshadow)

# The desktop's programs; a cross build (the aarch64 board) needs only the library, for its tests.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(ntrfc-1p src/main_1p.cpp)
  target_link_libraries(ntrfc-1p PRIVATE ntrfc_sim)
  target_compile_options(ntrfc-1p PRIVATE -Wall -Wextra -Wshadow)
endif()

# The 6-dof laboratory on MuJoCo (Debian's libmujoco-dev; desktop builds only).
if(NOT CMAKE_CROSSCOMPILING)
  # Debian's mujocoConfig.cmake names /usr/include/libqhull_r (a package MuJoCo's users do not
  # need): the library and its header are found directly instead.
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  find_library(MUJOCO_LIBRARY mujoco REQUIRED)
  add_library(ntrfc_sim6 STATIC
    src/arm_plant_6dof.cpp
    src/run_6dof.cpp
    src/scenario_6dof.cpp)
  target_include_directories(ntrfc_sim6 PUBLIC include)
  ntrfc_sanitizer_o0(${CMAKE_CURRENT_SOURCE_DIR}/src/run_6dof.cpp)
  target_include_directories(ntrfc_sim6 SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(ntrfc_sim6 PUBLIC ntrfc_sim ntrfc::urdf ${MUJOCO_LIBRARY})
  target_compile_options(ntrfc_sim6 PRIVATE -Wall -Wextra -Wshadow)

  # The 6-dof laboratory behind CAN (Station6) and ntrfc-board's BoardArm against it (CanLab6).
  add_library(ntrfc_station6 STATIC
    src/station_6dof.cpp
    src/can_lab_6dof.cpp
    src/run_6dof_can.cpp)
  target_link_libraries(ntrfc_station6 PUBLIC ntrfc_sim6 ntrfc_station ntrfc::can_board ntrfc::udp ntrfc::telemetry)
  target_compile_options(ntrfc_station6 PRIVATE -Wall -Wextra -Wshadow)

  # The laboratories (1P, or an arm) on CAN interfaces, for ntrfc-board (Linux: SocketCAN).
  if(NOT NTRFC_SANITIZE)  # run on bad input and in the VM by the plain build only
    add_executable(ntrfc-sim src/main_sim.cpp)
    target_link_libraries(ntrfc-sim PRIVATE ntrfc_station6 ntrfc::socketcan)
    target_compile_options(ntrfc-sim PRIVATE -Wall -Wextra -Wshadow)
  endif()

  # The board and the 1P laboratory in one process on the wall clock (the station, telemetry, the dashboard).
  if(NOT NTRFC_SANITIZE)  # run as a program by the plain build's tests
    add_executable(ntrfc-lab src/main_lab.cpp)
    target_link_libraries(ntrfc-lab PRIVATE ntrfc_station ntrfc::can_board ntrfc::telemetry)
    target_compile_options(ntrfc-lab PRIVATE -Wall -Wextra -Wshadow)
  endif()

  add_executable(ntrfc-6dof src/main_6dof.cpp)
  target_link_libraries(ntrfc-6dof PRIVATE ntrfc_station6)
  target_compile_options(ntrfc-6dof PRIVATE -Wall -Wextra -Wshadow)
endif()
