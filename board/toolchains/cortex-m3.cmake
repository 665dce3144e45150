# Cortex-M3, no FPU: float in software (libgcc's soft-float routines), soft-float ABI
# (runs on qemu's mps2-an385).
set(NTRFC_CM_CPU m3)
set(NTRFC_CM_CPU_FLAGS "-mcpu=cortex-m3 -mfloat-abi=soft")
set(NTRFC_CM_QEMU_MACHINE mps2-an385)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
# The firmware's and the HAL's compile checks are the Cortex-M4F build's (the same compiler and
# 32-bit ABI): not compiled again here (CI time).
set(NTRFC_COMPILE_CHECKS OFF CACHE BOOL "Compile the firmware's and the HAL's instantiation checks")
