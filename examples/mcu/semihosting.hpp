// Arm semihosting (the debugger's or qemu's console and exit): the firmware's only output.
#pragma once

namespace mcu::semihosting {

inline int call(int operation, const void* argument) noexcept {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

inline void write(const char* text) noexcept { call(0x04, text); }  // SYS_WRITE0

// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: qemu exits with `code`, so CI sees a failure.
[[noreturn]] inline void exit(int code) noexcept {
  const unsigned block[2] = {0x20026u, static_cast<unsigned>(code)};
  call(0x20, block);
  for (;;) {
  }
}

}  // namespace mcu::semihosting
