# GoogleTest as GTest::gtest and GTest::gtest_main. Natively from Debian's libgtest-dev; in a
# cross build compiled from the sources Debian's googletest package ships in /usr/src/googletest
# (the packaged libraries are for the build machine only).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(GTest REQUIRED)
  return()
endif()
set(NTRFC_GTEST_SOURCE /usr/src/googletest CACHE PATH "GoogleTest sources for cross builds")
if(NOT EXISTS ${NTRFC_GTEST_SOURCE}/CMakeLists.txt)
  message(FATAL_ERROR "no GoogleTest sources in ${NTRFC_GTEST_SOURCE} (tools/setup installs googletest)")
endif()
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
add_subdirectory(${NTRFC_GTEST_SOURCE} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
# googletest's own build names them GTest::gtest and GTest::gtest_main already (1.12).
if(NOT TARGET GTest::gtest)
  add_library(GTest::gtest ALIAS gtest)
  add_library(GTest::gtest_main ALIAS gtest_main)
endif()
