# One folder per board (its main(), config and startup) and toolchains/ for cross builds.
# The host simulation is the first board: it lives in host-sim/, whose drivers are plants.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_subdirectory(merlin-linux)
endif()
