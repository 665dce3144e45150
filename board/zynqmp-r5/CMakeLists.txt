# The Zynq UltraScale+ Cortex-R5F board (configured only by board/toolchains/cortex-r5f.cmake):
#   ntrfc-r5-can-selftest   the ZynqMP CAN driver on both controllers of the SoC, on one QEMU bus
# Each image links the runtime (start-up, UART0, TTC0, semihosting exit, fault handlers, heap
# traps) and the linker script, and runs under qemu-system-aarch64 -M xlnx-zcu102 (qemu-run)
# started by the AArch64 PSCI stub, which this build makes with Debian's aarch64-linux-gnu-gcc.
enable_language(ASM)
find_program(AARCH64_GCC aarch64-linux-gnu-gcc REQUIRED)
set(qemu_run ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run)
set(check_no_heap ${PROJECT_SOURCE_DIR}/board/cortex-m/check-no-heap)
set(NTRFC_R5A_ORIGIN 0x00100000)

# The stub: starts rpu-cpu[0] at the first R5 image's origin (one image a test, so far).
set(stub ${CMAKE_CURRENT_BINARY_DIR}/r5_stub.elf)
add_custom_command(OUTPUT ${stub}
  COMMAND ${AARCH64_GCC} -nostdlib -static -Wl,-Ttext=0x00010000 -Wl,--build-id=none
          -Wl,--defsym=R5A_ENTRY=${NTRFC_R5A_ORIGIN} -Wl,--defsym=R5B_ENTRY=0
          -o ${stub} ${CMAKE_CURRENT_SOURCE_DIR}/stub/psci_stub.S
  DEPENDS stub/psci_stub.S
  COMMENT "Building the AArch64 stub that starts the R5 (PSCI CPU_ON)" VERBATIM)
add_custom_target(ntrfc-r5-stub ALL DEPENDS ${stub})

add_library(ntrfc_r5_runtime OBJECT src/startup.S src/start.cpp src/runtime.cpp)
target_include_directories(ntrfc_r5_runtime PUBLIC include)
target_link_libraries(ntrfc_r5_runtime PUBLIC ntrfc::hal)
target_compile_options(ntrfc_r5_runtime PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${NTRFC_FIRMWARE_FLAGS}>)

function(ntrfc_r5_image name origin)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX .elf)
  target_link_libraries(${name} PRIVATE ntrfc_r5_runtime ntrfc::hal)
  target_compile_options(${name} PRIVATE ${NTRFC_FIRMWARE_FLAGS})
  target_link_options(${name} PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/zynqmp_r5.ld -Wl,--defsym=NTRFC_R5_ORIGIN=${origin}
                      -Wl,-Map=$<TARGET_FILE:${name}>.map -Wl,--print-memory-usage)
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/zynqmp_r5.ld)
  add_custom_command(TARGET ${name} POST_BUILD COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}> VERBATIM)
  add_test(NAME ${name}_no_heap COMMAND ${check_no_heap} ${CMAKE_NM} $<TARGET_FILE:${name}>)
endfunction()

ntrfc_r5_image(ntrfc-r5-can-selftest ${NTRFC_R5A_ORIGIN} src/can_selftest.cpp)
add_test(NAME r5_can_selftest COMMAND ${qemu_run} --timeout 60 ${stub} $<TARGET_FILE:ntrfc-r5-can-selftest>)
set_tests_properties(r5_can_selftest PROPERTIES TIMEOUT 90)

# The fault trap: an undefined instruction reaches the runtime's handler (exit status 3, a line
# naming it and the address).
ntrfc_r5_image(ntrfc-r5-fault-probe ${NTRFC_R5A_ORIGIN} src/fault_probe.cpp)
add_test(NAME r5_fault_trap COMMAND ${qemu_run} --timeout 30 ${stub} $<TARGET_FILE:ntrfc-r5-fault-probe>)
set_tests_properties(r5_fault_trap PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "ntrfc-r5: FAULT undefined instruction at 0x001[0-9A-F]+"
  FAIL_REGULAR_EXPRESSION "returned")
