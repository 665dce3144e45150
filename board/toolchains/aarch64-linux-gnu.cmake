# The Linux controller board (64-bit Arm): Debian's g++-aarch64-linux-gnu against the
# cross glibc in /usr/aarch64-linux-gnu. Programs built here run on the build machine under
# qemu-user (Debian's qemu-user-static), which ctest uses as the emulator of every test.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Header-only packages (Eigen) are found where Debian installs them for every architecture;
# packages with architecture-specific parts are looked up under lib/aarch64-linux-gnu only,
# so the build machine's x86-64 libraries are never picked up.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# Every add_test and gtest_discover_tests runs its program through this.
set(CMAKE_CROSSCOMPILING_EMULATOR /usr/bin/qemu-aarch64-static -L /usr/aarch64-linux-gnu)
