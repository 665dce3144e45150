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
# builds would only compile it again (about a minute of CPU each).
if(NOT NTRFC_SANITIZE AND NOT NTRFC_FUZZ)
  add_library(ntrfc_firmware_instances STATIC src/instantiate.cpp)
  target_link_libraries(ntrfc_firmware_instances PUBLIC ntrfc_firmware)
  target_compile_options(ntrfc_firmware_instances PRIVATE ${NTRFC_FIRMWARE_FLAGS})
endif()
