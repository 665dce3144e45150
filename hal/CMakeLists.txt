# Device interfaces and the control tick (header-only for now; drivers come with the HAL issue).
add_library(ntrfc_hal INTERFACE)
add_library(ntrfc::hal ALIAS ntrfc_hal)
target_include_directories(ntrfc_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ntrfc_hal INTERFACE ntrfc::firmware)

# The tick compiled under the firmware's flags, as a board would build it.
add_library(ntrfc_hal_check STATIC src/control_tick_check.cpp)
target_link_libraries(ntrfc_hal_check PRIVATE ntrfc_hal)
target_compile_options(ntrfc_hal_check PRIVATE ${NTRFC_FIRMWARE_FLAGS})
