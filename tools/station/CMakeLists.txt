# ntrfc-station: the operator's program on the UDP master link (needs libsodium: ntrfc::master_udp,
# and libspnav for the SpaceMouse: Debian's libspnav-dev).
find_library(SPNAV_LIBRARY spnav)
find_path(SPNAV_INCLUDE_DIR spnav.h)
if(NOT TARGET ntrfc::master_udp OR NOT SPNAV_LIBRARY OR NOT SPNAV_INCLUDE_DIR)
  message(STATUS "ntrfc-station: not built (needs libsodium-dev and libspnav-dev: tools/setup)")
  return()
endif()
add_library(ntrfc_station_inputs STATIC src/devices.cpp)
target_include_directories(ntrfc_station_inputs PUBLIC include)
target_include_directories(ntrfc_station_inputs SYSTEM PRIVATE ${SPNAV_INCLUDE_DIR})
target_link_libraries(ntrfc_station_inputs PUBLIC ${SPNAV_LIBRARY} PRIVATE tomlplusplus::tomlplusplus)
target_compile_options(ntrfc_station_inputs PRIVATE -Wall -Wextra -Wshadow)

add_executable(ntrfc-station src/main.cpp)
target_link_libraries(ntrfc-station PRIVATE ntrfc_station_inputs ntrfc::master_udp ntrfc::udp ntrfc::config)
target_compile_options(ntrfc-station PRIVATE -Wall -Wextra -Wshadow)
