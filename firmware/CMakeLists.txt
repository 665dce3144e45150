# The portable controller core: header-only templates on the scalar, plus one translation unit
# that instantiates them under the firmware's strict flags.
add_library(ntrfc_firmware INTERFACE)
add_library(ntrfc::firmware ALIAS ntrfc_firmware)
target_include_directories(ntrfc_firmware INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ntrfc_firmware INTERFACE Eigen3::Eigen)
target_compile_features(ntrfc_firmware INTERFACE cxx_std_17)

# Flags every firmware translation unit is built with (also used by board images).
set(NTRFC_FIRMWARE_FLAGS
    -Wall -Wextra -Wconversion -Wshadow -Werror -fno-exceptions -fno-rtti
    CACHE INTERNAL "compile flags of firmware translation units")

# A compile check (nothing links it): in the plain and the cross builds; the sanitizer and fuzz
# builds would only compile it again (about a minute of CPU each), and so would the cross builds
# that share the Cortex-M4F's compiler and 32-bit ABI (cortex-m3, zynqmp-r5: their toolchain files
# turn NTRFC_COMPILE_CHECKS off; CI time).
option(NTRFC_COMPILE_CHECKS "Compile the firmware's and the HAL's instantiation checks" ON)
if(NTRFC_COMPILE_CHECKS AND NOT NTRFC_SANITIZE AND NOT NTRFC_FUZZ)
  add_library(ntrfc_firmware_instances STATIC src/instantiate.cpp)
  target_link_libraries(ntrfc_firmware_instances PUBLIC ntrfc_firmware)
  target_compile_options(ntrfc_firmware_instances PRIVATE ${NTRFC_FIRMWARE_FLAGS})
endif()
