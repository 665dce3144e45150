# Cortex-R5F of the Zynq UltraScale+ RPU (qemu-system-aarch64 -M xlnx-zcu102; a ZCU102 by JTAG):
# ARM state, double-precision VFPv3-D16, hard-float ABI; Debian's gcc-arm-none-eabi with
# newlib-nano, no start-up files (board/zynqmp-r5 has its own). Bare metal: no host-sim, tests or
# benchmarks (NTRFC_BUILD_HOST=OFF); board/zynqmp-r5 builds its images and their qemu tests.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(NTRFC_R5 ON CACHE BOOL "the Zynq UltraScale+ Cortex-R5F board (board/zynqmp-r5)")

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(_ntrfc_r5_cpu "-mcpu=cortex-r5 -mfpu=vfpv3-d16 -mfloat-abi=hard -marm")
set(CMAKE_CXX_FLAGS_INIT "${_ntrfc_r5_cpu} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-math-errno -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${_ntrfc_r5_cpu} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${_ntrfc_r5_cpu}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_ntrfc_r5_cpu} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# The firmware's and the HAL's compile checks are the Cortex-M4F build's (the same compiler and
# 32-bit ABI): not compiled again here (CI time).
set(NTRFC_COMPILE_CHECKS OFF CACHE BOOL "Compile the firmware's and the HAL's instantiation checks")
