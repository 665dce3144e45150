# Cortex-M4F, single-precision FPU, hard-float ABI (runs on qemu's mps2-an386).
set(NTRFC_CM_CPU m4f)
set(NTRFC_CM_CPU_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(NTRFC_CM_QEMU_MACHINE mps2-an386)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
