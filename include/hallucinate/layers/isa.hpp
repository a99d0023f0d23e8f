// Run-time choice of the kernel's instruction set on x86. A build without AVX2 and FMA in its flags
// (a distribution's, say) compiles the network's layers once per instruction set below, each inside
// a function compiled for that set, and a Network runs the widest one its CPU has, chosen once when
// the network is made. A build whose flags already have AVX2 and FMA (-march=native, x86-64-v3), any
// other architecture, and HALLUCINATE_NO_DISPATCH keep the one compile-time path (Isa::native).
// The forced choice: the environment variable HALLUCINATE_ISA (avx512, avx2, sse2), read when a
// network is made, or Network::use_isa.
#pragma once

#include <cstdlib>
#include <cstring>

#include "simd.hpp"

#if HALLUCINATE_DISPATCH
// The instruction sets, widest first: name, vector bytes, vector registers, the compiler's target,
// the CPU's check (which includes the operating system's saving of the registers).
#define HALLUCINATE_X86_ISAS(X)                                                                             \
  X(avx512, 64, 32, "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma",                                          \
    __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&                              \
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&                         \
        __builtin_cpu_supports("fma"))                                                                      \
  X(avx2, 32, 16, "avx2,fma", __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))             \
  X(sse2, 16, 16, "sse2", true)
#endif

namespace hallucinate::simd {

#if HALLUCINATE_DISPATCH
#define HALLUCINATE_ISA_ENUM(name, bytes_, registers_, target_, check_) name,
enum class Isa : unsigned char { HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_ENUM) };
#undef HALLUCINATE_ISA_ENUM
#define HALLUCINATE_ISA_ENUM(name, bytes_, registers_, target_, check_) Isa::name,
inline constexpr Isa all_isas[] = {HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_ENUM)};  // widest first
#undef HALLUCINATE_ISA_ENUM

inline const char* isa_name(Isa isa) noexcept {
  switch (isa) {
#define HALLUCINATE_ISA_NAME(name, bytes_, registers_, target_, check_) \
  case Isa::name:                                                      \
    return #name;
    HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_NAME)
#undef HALLUCINATE_ISA_NAME
  }
  return "?";
}

inline bool cpu_has(Isa isa) noexcept {
  __builtin_cpu_init();  // needed before a static constructor's first check
  switch (isa) {
#define HALLUCINATE_ISA_CHECK(name, bytes_, registers_, target_, check_) \
  case Isa::name:                                                       \
    return check_;
    HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_CHECK)
#undef HALLUCINATE_ISA_CHECK
  }
  return false;
}

namespace detail {
// One function per instruction set, compiled for it; flatten inlines the whole call tree below it
// (the layers' kernels are templates on the width), so every vector instruction is of that set.
#define HALLUCINATE_ISA_RUNNER(name, bytes_, registers_, target_, check_)                        \
  template <class F>                                                                              \
  __attribute__((target(target_), flatten)) inline void run_##name(const F& f) noexcept {        \
    f(Width<bytes_, registers_>{});                                                               \
  }
HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_RUNNER)
#undef HALLUCINATE_ISA_RUNNER
}  // namespace detail

// f(Width<...>{}) compiled for isa, which the caller has checked the CPU has (cpu_has).
template <class F>
inline void run_with(Isa isa, const F& f) noexcept {
  switch (isa) {
#define HALLUCINATE_ISA_CASE(name, bytes_, registers_, target_, check_) \
  case Isa::name:                                                      \
    detail::run_##name(f);                                             \
    return;
    HALLUCINATE_X86_ISAS(HALLUCINATE_ISA_CASE)
#undef HALLUCINATE_ISA_CASE
  }
}
#else
enum class Isa : unsigned char { native };  // the flags' own width (simd.hpp)
inline constexpr Isa all_isas[] = {Isa::native};
inline const char* isa_name(Isa) noexcept { return "native"; }
inline bool cpu_has(Isa) noexcept { return true; }
template <class F>
inline void run_with(Isa, const F& f) noexcept {
  f(native_width{});
}
#endif

// The instruction set a network runs unless told otherwise: the one HALLUCINATE_ISA names if the
// CPU has it, else the widest the CPU has. An unknown or unavailable name is ignored here (making a
// network cannot fail); isa_request_problem() says what is wrong with it, for programs to refuse.
inline Isa chosen_isa() noexcept {
#if HALLUCINATE_DISPATCH
  const char* wanted = std::getenv("HALLUCINATE_ISA");
  if (wanted != nullptr)
    for (Isa isa : all_isas)
      if (std::strcmp(wanted, isa_name(isa)) == 0 && cpu_has(isa)) return isa;
  for (Isa isa : all_isas)
    if (cpu_has(isa)) return isa;
#endif
  return all_isas[0];
}

// nullptr when HALLUCINATE_ISA is unset or names an instruction set this build dispatches and this
// CPU has; otherwise why it would be ignored, in one line. Programs check it once at start and
// refuse to run rather than silently run another instruction set than the one asked for.
inline const char* isa_request_problem() noexcept {
  const char* wanted = std::getenv("HALLUCINATE_ISA");
  if (wanted == nullptr) return nullptr;
#if HALLUCINATE_DISPATCH
  for (Isa isa : all_isas)
    if (std::strcmp(wanted, isa_name(isa)) == 0)
      return cpu_has(isa) ? nullptr : "HALLUCINATE_ISA names an instruction set this CPU does not have";
  return "HALLUCINATE_ISA is none of avx512, avx2, sse2";
#else
  return "HALLUCINATE_ISA is set, but this build runs its compiler flags' one instruction set (no run-time "
         "dispatch): unset it";
#endif
}

}  // namespace hallucinate::simd
