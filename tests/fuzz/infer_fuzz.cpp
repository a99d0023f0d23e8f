// libFuzzer harness: Network::infer and hallucinate on arbitrary float bit patterns.
// Input byte 0 picks the weights (ordinary / extreme, +-1e37, where sums overflow to inf and NaN /
// the file named by HALLUCINATE_FUZZ_WEIGHTS if set) and the interface (bit 7: metres); the rest are
// the beams' float bits, little-endian, repeated from the start when shorter than a scan.
// Properties: outputs finite and in [0, 1] or [0, max_range]; equal, bit for bit, to the output of the
// documented sanitised input; the same in a fresh workspace as in a reused one.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

#include <hallucinate/hallucinate.hpp>

#include "../reliability/scan_checks.hpp"
#include "fuzz_check.hpp"

using namespace hallucinate;
using Net = Network<DefaultSpec>;
constexpr std::size_t beams = static_cast<std::size_t>(Net::beams);

namespace {

// Fills every folded weight and bias with bits.uniform() mapped to [-scale, scale].
template <int... l>
void fill_weights(Net& net, reliability::Bits& bits, float scale, std::integer_sequence<int, l...>) {
  auto fill = [&](auto& layer) {
    for (auto& w : layer.weight) w = scale * (2 * bits.uniform() - 1);
    for (auto& b : layer.bias) b = scale * (2 * bits.uniform() - 1);
  };
  (fill(hallucinate::NetworkWriter::layer<l>(net)), ...);
}

Net* make_network(float scale, std::uint64_t seed) {
  Net* net = new Net();
  reliability::Bits bits(seed);
  fill_weights(*net, bits, scale, std::make_integer_sequence<int, Net::layer_count>{});
  hallucinate::NetworkWriter::set_loaded(*net, true);
  return net;
}

const Net& network(unsigned choice) {
  static Net* const ordinary = make_network(0.3f, 11);  // like trained weights: activations stay O(1)
  static Net* const extreme = make_network(1e37f, 12);
  static Net* const from_file = [] {
    const char* path = std::getenv("HALLUCINATE_FUZZ_WEIGHTS");
    if (!path) return static_cast<Net*>(nullptr);
    Net* net = new Net();
    const Status s = io::load_safetensors_file(path, *net);
    if (!s) {
      std::fprintf(stderr, "HALLUCINATE_FUZZ_WEIGHTS: %s\n", s.message());
      std::abort();
    }
    return net;
  }();
  if (choice == 2 && from_file) return *from_file;
  return choice == 1 ? *extreme : *ordinary;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* input, std::size_t size) {
  if (size < 2) return 0;
  static Net::Workspace* const ws = new Net::Workspace();
  const Net& net = network((input[0] & 0x7F) % 3);
  const bool metres = input[0] & 0x80;
  const unsigned char* bytes = input + 1;
  const std::size_t n = size - 1;
  Net::Scan in, out, again, clean, clean_out;
  for (std::size_t i = 0; i < beams; ++i) {
    std::uint32_t bits = 0;
    for (std::size_t b = 0; b < 4; ++b) bits |= static_cast<std::uint32_t>(bytes[(4 * i + b) % n]) << (8 * b);
    std::memcpy(&in[i], &bits, 4);
  }
  const float scale = metres ? 1.0f / net.max_range() : 1.0f;
  const float limit = metres ? net.max_range() : 1.0f;
  if (metres) net.hallucinate(in, out, *ws);
  else net.infer(in, out, *ws);
  HL_FUZZ_CHECK(reliability::outputs_in_range(out.data(), beams, limit));

  // The documented input rule: the output is that of the sanitised scaled scan.
  for (std::size_t i = 0; i < beams; ++i) clean[i] = reliability::documented_sanitise(in[i] * scale);
  net.infer(clean, clean_out, *ws);
  if (metres)
    for (auto& v : clean_out) v *= net.max_range();
  HL_FUZZ_CHECK(reliability::same_bits(out.data(), clean_out.data(), beams));

  // No state carried from one call to the next: a fresh workspace gives the same bits.
  auto fresh = std::make_unique<Net::Workspace>();
  if (metres) net.hallucinate(in, again, *fresh);
  else net.infer(in, again, *fresh);
  HL_FUZZ_CHECK(reliability::same_bits(out.data(), again.data(), beams));
  return 0;
}
