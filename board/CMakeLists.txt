# One folder per board (its main(), config and startup) and toolchains/ for cross builds.
# The host simulation is the first board: it lives in host-sim/, whose drivers are plants.
# merlin-linux needs an operating system (toml++, SocketCAN); cortex-m is built only by the
# bare-metal toolchain files, which name the CPU.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_subdirectory(merlin-linux)
endif()
if(NTRFC_BARE_METAL AND NTRFC_CM_CPU)
  add_subdirectory(cortex-m)
endif()
if(NTRFC_BARE_METAL AND NTRFC_R5)
  add_subdirectory(zynqmp-r5)
endif()
