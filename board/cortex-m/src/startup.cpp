// Start-up of the Cortex-M images: the vector table, the reset handler (FPU on, .data copied,
// .bss zeroed, the stack painted, constructors run, main), and the fault handlers, which report
// on the semihosting console and exit with kFault.
#include <cstdint>

#include "ntrfc/cm/runtime.hpp"

extern "C" {
// From the linker script (cortex_m.ld.in).
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int main();
void Reset_Handler();
void HardFault_Handler();
void Default_Handler();
void SysTick_Handler();
}

namespace {

volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }

}  // namespace

extern "C" {

// Only what the reset handler needs runs before .data and .bss are set up: no globals read, no
// floating point before the FPU is on.
__attribute__((used)) void Reset_Handler() {
#if defined(__ARM_FP)
  // CP10 and CP11 full access (CPACR), then the barriers before the first FP instruction.
  reg(0xE000ED88u) |= (0xFu << 20);
  __asm volatile("dsb\n isb" ::: "memory");
#endif
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  // Paint the stack from the end of .bss up to 64 bytes below the current stack pointer.
  std::uint32_t* sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_ebss; p < sp - 16;) *p++ = ntrfc::cm::kStackPaint;
  for (auto** f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto** f = __init_array_start; f < __init_array_end; ++f) (*f)();
  ntrfc::cm::exit(main());
}

// Reports the stacked frame of the faulting context (MSP or PSP, from EXC_RETURN bit 2).
__attribute__((used)) void ntrfc_cm_fault_report(const std::uint32_t* frame, std::uint32_t exc_return) {
  std::uint32_t ipsr;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  ntrfc::cm::Line line;
  line.s(ipsr == 3 ? "HardFault" : "unexpected exception").s(" (exception ").u(ipsr).s(")").end();
  line.s("  pc=").hex(frame[6]).s(" lr=").hex(frame[5]).s(" xpsr=").hex(frame[7]).s(" exc_return=").hex(exc_return).end();
  line.s("  r0=").hex(frame[0]).s(" r1=").hex(frame[1]).s(" r2=").hex(frame[2]).s(" r3=").hex(frame[3])
      .s(" r12=").hex(frame[4]).end();
  line.s("  CFSR=").hex(reg(0xE000ED28u)).s(" HFSR=").hex(reg(0xE000ED2Cu)).s(" MMFAR=").hex(reg(0xE000ED34u))
      .s(" BFAR=").hex(reg(0xE000ED38u)).end();
  ntrfc::cm::exit(ntrfc::cm::kFault);
}

__attribute__((naked)) void HardFault_Handler() {
  __asm volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "mov r1, lr\n"
      "b ntrfc_cm_fault_report\n");
}

// Every other exception: the same report (the IPSR names it); a branch keeps EXC_RETURN in lr.
__attribute__((naked)) void Default_Handler() { __asm volatile("b HardFault_Handler\n"); }

void (*ntrfc_cm_systick_hook)() = nullptr;

void SysTick_Handler() {
  if (ntrfc_cm_systick_hook) ntrfc_cm_systick_hook();
}

// The Armv7-M vector table: the initial stack pointer, 15 system exceptions, 32 interrupts
// (every mps2 board has at least 32; the images enable none).
using Vector = void (*)();
__attribute__((section(".isr_vector"), used)) const Vector ntrfc_cm_vectors[16 + 32] = {
    reinterpret_cast<Vector>(&_estack),
    Reset_Handler,
    Default_Handler,    // NMI
    HardFault_Handler,
    Default_Handler,    // MemManage
    Default_Handler,    // BusFault
    Default_Handler,    // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,    // SVCall
    Default_Handler,    // DebugMonitor
    nullptr,
    Default_Handler,    // PendSV
    SysTick_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler,
};

}  // extern "C"
