# Cortex-M7, double-precision FPU (fpv5-d16), hard-float ABI (runs on qemu's mps2-an500).
set(NTRFC_CM_CPU m7)
set(NTRFC_CM_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard")
set(NTRFC_CM_QEMU_MACHINE mps2-an500)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
