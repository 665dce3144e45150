# toml++ (scenario and board files) as tomlplusplus::tomlplusplus. Debian's libtomlplusplus-dev
# ships the headers and the library compiled for the build machine only; a cross build uses the
# headers in header-only mode, from a directory that holds nothing but toml++ (adding all of
# /usr/include would put the build machine's C library headers before the cross compiler's).
if(TARGET tomlplusplus::tomlplusplus)
  return()
endif()
if(NOT CMAKE_CROSSCOMPILING)
  find_package(tomlplusplus REQUIRED)
  return()
endif()
find_path(NTRFC_TOMLPLUSPLUS_INCLUDE toml++/toml.h PATHS /usr/include NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
if(NOT NTRFC_TOMLPLUSPLUS_INCLUDE)
  message(FATAL_ERROR "toml++ headers not found in /usr/include (tools/setup installs libtomlplusplus-dev)")
endif()
set(_ntrfc_toml_dir ${CMAKE_BINARY_DIR}/tomlplusplus-include)
file(MAKE_DIRECTORY ${_ntrfc_toml_dir})
file(CREATE_LINK ${NTRFC_TOMLPLUSPLUS_INCLUDE}/toml++ ${_ntrfc_toml_dir}/toml++ SYMBOLIC)
add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED GLOBAL)
set_target_properties(tomlplusplus::tomlplusplus PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES ${_ntrfc_toml_dir}
  INTERFACE_COMPILE_DEFINITIONS TOML_HEADER_ONLY=1)
