/* The R5's start: ARM state, interrupts off, a stack per exception mode, the VFP on (CPACR
 * cp10/cp11 full access, FPEXC.EN), the exception vectors copied to the high vectors at
 * 0xFFFF0000 (the top of the OCM) and SCTLR.V set (the R5 has no VBAR; its low vectors at 0x0
 * are in the TCM, which QEMU does not model: writes there vanish), .bss zeroed, then
 * ntrfc_r5_start (constructors, main, the exit status). The image is linked and entered at its first byte (_reset), which
 * the AArch64 stub hands to PSCI CPU_ON (board/zynqmp-r5/stub). */
    .syntax unified
    .arm

    .section .text.reset, "ax"
    .global _reset
    .type _reset, %function
_reset:
    cpsid   if
    cps     #0x17               /* abort mode */
    ldr     sp, =__abort_stack_top
    cps     #0x1B               /* undefined mode */
    ldr     sp, =__abort_stack_top
    cps     #0x13               /* supervisor mode: the image runs here */
    ldr     sp, =__stack_top
    mrc     p15, 0, r0, c1, c0, 2
    orr     r0, r0, #(0xF << 20)
    mcr     p15, 0, r0, c1, c0, 2
    isb
    mov     r0, #0x40000000
    vmsr    fpexc, r0
    /* The vector table and its literal pool (16 words) to 0xFFFF0000, then SCTLR.V (bit 13). */
    ldr     r0, =__vectors_start
    ldr     r1, =0xFFFF0000
    mov     r2, #16
1:  ldr     r3, [r0], #4
    str     r3, [r1], #4
    subs    r2, r2, #1
    bne     1b
    dsb
    mrc     p15, 0, r0, c1, c0, 0
    orr     r0, r0, #(1 << 13)
    mcr     p15, 0, r0, c1, c0, 0
    isb
    /* .bss to zero, the stack painted (the peak is measured from it). */
    ldr     r0, =__bss_start
    ldr     r1, =__bss_end
    mov     r2, #0
2:  cmp     r0, r1
    strlo   r2, [r0], #4
    blo     2b
    ldr     r0, =__stack_bottom
    ldr     r1, =__stack_top
    ldr     r2, =0xC0FFEE00
3:  cmp     r0, r1
    strlo   r2, [r0], #4
    blo     3b
    bl      ntrfc_r5_start
4:  b       4b
    .ltorg

    .section .vectors, "ax"
    .global __vectors_start
__vectors_start:
    ldr     pc, 10f
    ldr     pc, 11f
    ldr     pc, 12f
    ldr     pc, 13f
    ldr     pc, 14f
    nop
    ldr     pc, 15f
    ldr     pc, 16f
10: .word   _reset
11: .word   r5_undefined
12: .word   r5_svc
13: .word   r5_prefetch_abort
14: .word   r5_data_abort
    .word   0
15: .word   r5_irq
16: .word   r5_fiq

    .section .text.faults, "ax"
    .macro trap name, text, adjust
r5_\name:
    sub     r1, lr, #\adjust
    cps     #0x13
    ldr     sp, =__abort_stack_top
    ldr     r0, =str_\name
    b       ntrfc_r5_fault
    .endm
    trap undefined, "undefined instruction", 4
    trap svc, "svc", 4
    trap prefetch_abort, "prefetch abort", 4
    trap data_abort, "data abort", 8
    trap irq, "irq", 4
    trap fiq, "fiq", 4
    .ltorg

    .section .rodata.faults, "a"
str_undefined:      .asciz "undefined instruction"
str_svc:            .asciz "svc"
str_prefetch_abort: .asciz "prefetch abort"
str_data_abort:     .asciz "data abort"
str_irq:            .asciz "irq"
str_fiq:            .asciz "fiq"
