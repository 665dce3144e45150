# Common part of the bare-metal Arm toolchain files (Debian's gcc-arm-none-eabi with newlib-nano).
# Not used on its own: cortex-m4f.cmake, cortex-m7.cmake and cortex-m3.cmake set
#   NTRFC_CM_CPU          m4f | m7 | m3  (board/cortex-m builds its images for it)
#   NTRFC_CM_CPU_FLAGS    -mcpu/-mfpu/-mfloat-abi
#   NTRFC_CM_QEMU_MACHINE the qemu-system-arm board that runs the image (mps2-*)
# and include this file. Bare metal: no host-sim, tests or benchmarks (NTRFC_BUILD_HOST=OFF).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")
# No C library start-up files: try_compile links nothing.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(NTRFC_CM_CPU ${NTRFC_CM_CPU} CACHE STRING "Cortex-M variant (m4f, m7, m3)")
set(NTRFC_CM_QEMU_MACHINE ${NTRFC_CM_QEMU_MACHINE} CACHE STRING "qemu-system-arm machine for the image")

# No exceptions, no RTTI, no thread-safe statics (no guard calls into the C library), no errno
# from libm (sqrtf becomes vsqrt.f32 on the FPU builds), one section per function and object so
# the linker drops what is unused.
set(_ntrfc_cm_common "${NTRFC_CM_CPU_FLAGS} -mthumb -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-math-errno -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${_ntrfc_cm_common}")
set(CMAKE_C_FLAGS_INIT "${NTRFC_CM_CPU_FLAGS} -mthumb -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${NTRFC_CM_CPU_FLAGS} -mthumb")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${NTRFC_CM_CPU_FLAGS} -mthumb --specs=nano.specs -nostartfiles -Wl,--gc-sections")

# Programs from the build machine; libraries and headers from the cross toolchain, except
# header-only packages (Eigen), whose CMake configuration is found where Debian puts it.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
