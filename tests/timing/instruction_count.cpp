// Runs infer once on one kind of input, inside run_once(), for callgrind to count instructions.
// Built for x86-64-v3 (valgrind 3.19 cannot decode AVX-512).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include <hallucinate/hallucinate.hpp>

using Net = hallucinate::Network<hallucinate::DefaultSpec>;

__attribute__((noinline)) void run_once(const Net& net, const Net::Scan& in, Net::Scan& out, Net::Workspace& ws) {
  net.infer(in, out, ws);
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: instruction_count WEIGHTS KIND\n");
    return 2;
  }
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  if (!hallucinate::io::load_safetensors_file(argv[1], *net)) return 1;
  const char* kind = argv[2];
  Net::Scan in{}, out{};
  for (std::size_t i = 0; i < in.size(); ++i) {
    float v = 0.5f + 0.4f * std::sin(0.3f * static_cast<float>(i));
    if (!std::strcmp(kind, "zeros")) v = 0.0f;
    if (!std::strcmp(kind, "ones")) v = 1.0f;
    if (!std::strcmp(kind, "nan")) v = std::numeric_limits<float>::quiet_NaN();
    if (!std::strcmp(kind, "inf")) v = i % 2 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
    if (!std::strcmp(kind, "denormal")) v = std::numeric_limits<float>::denorm_min() * static_cast<float>(i + 1);
    if (!std::strcmp(kind, "huge")) v = i % 2 ? 3e38f : -3e38f;
    in[i] = v;
  }
  run_once(*net, in, out, *ws);
  for (float v : out)
    if (!(v >= 0.0f && v <= 1.0f)) return 3;  // the output contract, checked on every kind as well
  return 0;
}
