// Built without -march (bench/CMakeLists.txt): the layers run through the run-time dispatch.
#include "default_build.hpp"

#include <cstring>
#include <memory>

#include <hallucinate/hallucinate.hpp>

#include "peak.hpp"

namespace hallucinate::bench::default_build {

using Net = Network<DefaultSpec>;

#if !HALLUCINATE_DISPATCH
#error "default_build.cpp must be compiled without AVX2 in its flags, to time the dispatch"
#endif

struct Scanner {
  Net net;
  Net::Workspace ws;
};

namespace {
bool isa_named(const char* name, simd::Isa& isa) {
  for (simd::Isa i : simd::all_isas)
    if (std::strcmp(name, simd::isa_name(i)) == 0) {
      isa = i;
      return true;
    }
  return false;
}
}  // namespace

Scanner* make_scanner(const char* weights_path, const char* isa) {
  auto s = std::make_unique<Scanner>();
  if (!io::load_safetensors_file(weights_path, s->net).ok()) return nullptr;
  if (isa != nullptr) {
    simd::Isa wanted{};
    if (!isa_named(isa, wanted) || !s->net.use_isa(wanted)) return nullptr;
  }
  return s.release();
}

void destroy(Scanner* scanner) { delete scanner; }

void infer(Scanner& scanner, const float* scan, float* out) noexcept { scanner.net.infer(scan, out, scanner.ws); }

const char* isa_name(const Scanner& scanner) { return simd::isa_name(scanner.net.isa()); }

double peak_gflops(const char* isa) {
  simd::Isa wanted{};
  if (!isa_named(isa, wanted) || !simd::cpu_has(wanted)) return 0;
  double best = 0;
  for (int i = 0; i < 20; ++i) {
    double g = 0;
    simd::run_with(wanted, [&](auto width) { g = fma_gflops<decltype(width)>(1 << 20); });
    if (g > best) best = g;
  }
  return best;
}

}  // namespace hallucinate::bench::default_build
