# Cortex-M3, no FPU: float in software (libgcc's soft-float routines), soft-float ABI
# (runs on qemu's mps2-an385).
set(NTRFC_CM_CPU m3)
set(NTRFC_CM_CPU_FLAGS "-mcpu=cortex-m3 -mfloat-abi=soft")
set(NTRFC_CM_QEMU_MACHINE mps2-an385)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
