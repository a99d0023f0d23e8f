// infer() and hallucinate() on hostile scans: NaN, infinities, negative, huge, denormal and arbitrary
// bit patterns. Outputs must be finite and in [0, 1] (scaled) or [0, max_range] (metres), and the
// result must equal that of the documented sanitised input, bit for bit.
#include <doctest/doctest.h>

#include <array>
#include <limits>
#include <memory>
#include <ratio>
#include <vector>

#include "scan_checks.hpp"
#include "support.hpp"

using namespace hallucinate;
using namespace hallucinate::reliability;

namespace {

constexpr std::size_t beams = static_cast<std::size_t>(Net::beams);
using lim = std::numeric_limits<float>;

const std::vector<float>& special_values() {
  static const std::vector<float> v = {
      lim::quiet_NaN(), -lim::quiet_NaN(), lim::signaling_NaN(), lim::infinity(), -lim::infinity(), 0.0f, -0.0f,
      lim::min(), -lim::min(), lim::denorm_min(), -lim::denorm_min(), lim::min() / 2, lim::max(), -lim::max(),
      1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(1.0f, 0.0f), 0.5f, 1e-30f, 1e30f, -1e-30f, -1.0f, 30.0f};
  return v;
}

struct Loaded {
  std::unique_ptr<Net> net = std::make_unique<Net>();
  std::unique_ptr<Net::Workspace> ws = std::make_unique<Net::Workspace>();
  Loaded() { REQUIRE(io::load_safetensors_file(default_weights_path().c_str(), *net).ok()); }
};

// Checks one scan through both interfaces; returns false (and says why) on the first broken promise.
bool check_scan(Loaded& l, const Net::Scan& in) {
  Net::Scan out{}, clean{}, clean_out{}, metres{};
  l.net->infer(in, out, *l.ws);
  if (!outputs_in_range(out.data(), beams, 1.0f)) return false;
  for (std::size_t i = 0; i < beams; ++i) clean[i] = documented_sanitise(in[i]);
  l.net->infer(clean, clean_out, *l.ws);
  if (!same_bits(out.data(), clean_out.data(), beams)) return false;
  l.net->hallucinate(in, metres, *l.ws);
  return outputs_in_range(metres.data(), beams, l.net->max_range());
}

}  // namespace

TEST_CASE("special values, each filling a whole scan and mixed into ordinary scans") {
  Loaded l;
  Bits bits(1);
  long scans = 0, bad = 0;
  for (float v : special_values()) {
    Net::Scan in;
    in.fill(v);
    bad += !check_scan(l, in);
    for (int repeat = 0; repeat < 20; ++repeat) {
      for (auto& x : in) x = bits.next() % 4 == 0 ? v : bits.uniform();
      bad += !check_scan(l, in);
      scans += 1;
    }
    scans += 1;
  }
  MESSAGE(scans << " scans with special values");
  CHECK(bad == 0);
}

// Under emulation (the aarch64 suite runs in qemu, tests/arm/tests.cmake) fewer random scans: the
// same checks, an eighth of the samples, so the suite keeps to its CI time.
#ifndef HALLUCINATE_TEST_EMULATED
#define HALLUCINATE_TEST_EMULATED 0
#endif

TEST_CASE("arbitrary float bit patterns") {
  Loaded l;
  Bits bits(2);
  long bad = 0;
  constexpr int scans = HALLUCINATE_TEST_EMULATED ? 500 : 4000;
  for (int s = 0; s < scans; ++s) {
    Net::Scan in;
    for (auto& x : in) x = bits.any_float();
    bad += !check_scan(l, in);
  }
  CHECK(bad == 0);
}

TEST_CASE("hallucinate is max_range times infer of the scaled input") {
  Loaded l;
  Bits bits(3);
  for (int s = 0; s < 200; ++s) {
    Net::Scan metres, scaled, a, b;
    for (std::size_t i = 0; i < beams; ++i) {
      metres[i] = s % 2 ? bits.any_float() : 40.0f * bits.uniform() - 5.0f;
      scaled[i] = metres[i] * (1.0f / l.net->max_range());
    }
    l.net->hallucinate(metres, a, *l.ws);
    l.net->infer(scaled, b, *l.ws);
    for (auto& x : b) x *= l.net->max_range();
    REQUIRE(same_bits(a.data(), b.data(), beams));
  }
}

TEST_CASE("an unloaded network outputs zeros, in range") {
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  Net::Scan in, out;
  in.fill(lim::quiet_NaN());
  out.fill(7.0f);
  net->infer(in, out, *ws);
  for (float v : out) CHECK(v == 0.0f);
}

// A network narrower than a SIMD vector takes the guard's and the head's scalar path: the same
// promises there. Weights are arbitrary (no file has this shape); gamma 1/2 uses the sqrt head.
template <class Gamma>
void check_narrow_network() {
  using Narrow = Spec<2, Channels<3>, EncoderPaddings<1>, DecoderPaddings<1>, OutputPaddings<0>, 3, 1, Skip::add, Gamma, float>;
  using N2 = Network<Narrow>;
  auto net = std::make_unique<N2>();
  auto ws = std::make_unique<typename N2::Workspace>();
  Bits bits(7);
  for (auto& w : NetworkWriter::layer<0>(*net).weight) w = 2 * bits.uniform() - 1;
  for (auto& w : NetworkWriter::layer<1>(*net).weight) w = 2 * bits.uniform() - 1;
  NetworkWriter::layer<1>(*net).bias[0] = 0.3f;
  NetworkWriter::set_loaded(*net, true);
  long bad = 0;
  for (int s = 0; s < 2000; ++s) {
    typename N2::Scan in, out, clean, clean_out;
    for (auto& x : in) x = s % 2 ? bits.any_float() : special_values()[bits.next() % special_values().size()];
    net->infer(in, out, *ws);
    for (std::size_t i = 0; i < in.size(); ++i) clean[i] = documented_sanitise(in[i]);
    net->infer(clean, clean_out, *ws);
    bad += !outputs_in_range(out.data(), out.size(), 1.0f) || !same_bits(out.data(), clean_out.data(), out.size());
  }
  CHECK(bad == 0);
}

TEST_CASE("a network with fewer beams than SIMD lanes keeps the promises (scalar path)") {
  check_narrow_network<std::ratio<2>>();
  check_narrow_network<std::ratio<1, 2>>();
}

// The checks can fail: each helper rejects what it must.
TEST_CASE("the output and sanitising checks reject broken results") {
  std::array<float, 3> out = {0.0f, 0.5f, 1.0f};
  CHECK(outputs_in_range(out.data(), 3, 1.0f));
  for (float wrong : {lim::quiet_NaN(), lim::infinity(), -lim::denorm_min(), std::nextafter(1.0f, 2.0f)}) {
    out[1] = wrong;
    CHECK_FALSE(outputs_in_range(out.data(), 3, 1.0f));
  }
  // A network that did not sanitise (e.g. kept a negative beam) gives a different output.
  Loaded l;
  Net::Scan in, raw_out, clean_out;
  in.fill(0.4f);
  in[60] = -0.3f;
  l.net->infer(in, raw_out, *l.ws);
  in[60] = 0.0f;  // what documented_sanitise gives
  l.net->infer(in, clean_out, *l.ws);
  CHECK(same_bits(raw_out.data(), clean_out.data(), beams));
  in[60] = 0.3f;  // had the negative sign been dropped instead
  l.net->infer(in, clean_out, *l.ws);
  CHECK_FALSE(same_bits(raw_out.data(), clean_out.data(), beams));
}

TEST_CASE("infer and hallucinate are noexcept on every scan type") {
  const Net* net = nullptr;
  Net::Workspace* ws = nullptr;
  Net::Scan a{}, b{};
  Eigen::Matrix<float, Net::beams, 1> e, f;
  static_assert(noexcept(net->infer(a, b, *ws)) && noexcept(net->hallucinate(a, b, *ws)), "");
  static_assert(noexcept(net->infer(e, f, *ws)) && noexcept(net->hallucinate(e, f, *ws)), "");
  static_assert(noexcept(net->infer(a.data(), b.data(), *ws)) && noexcept(net->hallucinate(a.data(), b.data(), *ws)), "");
  CHECK(true);
}
