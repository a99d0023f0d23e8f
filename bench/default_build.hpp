// The default network as a distribution's build makes it (no -march: the run-time dispatch of
// layers/isa.hpp), in a shared library of its own beside the -march=native benchmark binary, so that
// one run times both. Only these functions cross: the library's inline code, compiled without
// -march, and the binary's never stand in for each other (its other symbols are hidden).
#pragma once

namespace hallucinate::bench::default_build {

struct Scanner;  // a Network<DefaultSpec> and its workspace

#define HALLUCINATE_DEFAULT_BUILD_API __attribute__((visibility("default")))

// The golden weights loaded, running `isa` (avx512, avx2, sse2) or, for nullptr, the one the network
// chose itself; nullptr if the weights do not load or the CPU lacks that instruction set.
HALLUCINATE_DEFAULT_BUILD_API Scanner* make_scanner(const char* weights_path, const char* isa);
HALLUCINATE_DEFAULT_BUILD_API void destroy(Scanner* scanner);
// Network::infer on one scan of DefaultSpec::beams values.
HALLUCINATE_DEFAULT_BUILD_API void infer(Scanner& scanner, const float* scan, float* out) noexcept;
HALLUCINATE_DEFAULT_BUILD_API const char* isa_name(const Scanner& scanner);
// bench/peak.hpp's FMA peak, compiled for `isa` in this library: best of several short runs, GFLOP/s.
HALLUCINATE_DEFAULT_BUILD_API double peak_gflops(const char* isa);

}  // namespace hallucinate::bench::default_build
