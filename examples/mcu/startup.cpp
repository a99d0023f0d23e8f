// Reset and fault handling for the Cortex-M7 (qemu's mps2-an500): the vector table, the FPU turned
// on, .data copied from flash, .bss zeroed, static constructors run, then firmware_main()'s result as the exit code.
#include "semihosting.hpp"

int firmware_main();  // main.cpp

extern "C" {
// From mps2_an500.ld.
extern unsigned long __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[], __stack_top[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

[[noreturn]] void reset_handler() {
  // CP10 and CP11 (the FPU) full access before any floating-point instruction.
  *reinterpret_cast<volatile unsigned long*>(0xE000ED88) |= 0xFul << 20;
  asm volatile("dsb\n\tisb" ::: "memory");
  for (unsigned long *from = __data_load, *to = __data_start; to < __data_end;) *to++ = *from++;
  for (unsigned long* p = __bss_start; p < __bss_end;) *p++ = 0;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  mcu::semihosting::exit(firmware_main());
}

// Nothing here enables an interrupt: any other exception is a fault, and a fault ends the run as a failure.
[[noreturn]] void fault_handler() {
  mcu::semihosting::write("hallucinate-m7: fault\n");
  mcu::semihosting::exit(3);
}

__attribute__((section(".vectors"), used)) void (*const vector_table[16])() = {
    reinterpret_cast<void (*)()>(__stack_top), reset_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler, nullptr, nullptr, nullptr, nullptr,
    fault_handler, fault_handler, nullptr, fault_handler, fault_handler};
}
