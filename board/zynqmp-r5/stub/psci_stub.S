/* The AArch64 stub that starts the R5s (QEMU's xlnx-zcu102 boots apu-cpu[0] only; the RPU cores
 * start powered off): PSCI CPU_ON through QEMU's built-in PSCI on SMC for rpu-cpu[0] (MPIDR
 * target 4) at R5A_ENTRY and, when R5B_ENTRY is not 0, rpu-cpu[1] (5); then CPU_OFF for itself.
 * Built by board/zynqmp-r5/CMakeLists.txt with aarch64-linux-gnu-gcc, linked at 0x00010000
 * (in the low DDR every zcu102 model has; the R5 images are at 1 MiB and above). */
    .text
    .global _start
_start:
    ldr     x0, =0xC4000003     /* CPU_ON, SMC64 */
    mov     x1, #4              /* rpu-cpu[0] */
    ldr     x2, =R5A_ENTRY
    mov     x3, #0
    smc     #0
    ldr     x2, =R5B_ENTRY
    cbz     x2, 1f
    ldr     x0, =0xC4000003
    mov     x1, #5              /* rpu-cpu[1] */
    mov     x3, #0
    smc     #0
1:  ldr     x0, =0x84000002     /* CPU_OFF */
    smc     #0
2:  wfi
    b       2b
