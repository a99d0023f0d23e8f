// Integer and half-integer gammas never call pow: this binary replaces the C library's pow/powf with
// counting versions and checks the count, on the scalar head and on the whole network.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <memory>

#include <hallucinate/hallucinate.hpp>

namespace {
std::atomic<int> pow_calls{0};
volatile float opaque = 0.37f;  // keeps the compiler from folding the calls away
}

extern "C" float powf(float x, float y) {
  ++pow_calls;
  return std::exp(y * std::log(x));
}
extern "C" double pow(double x, double y) {
  ++pow_calls;
  return std::exp(y * std::log(x));
}

using namespace hallucinate;

TEST_CASE("the counter sees a real pow call (so the test can fail)") {
  pow_calls = 0;
  const float x = opaque;
  CHECK(gamma_power<std::ratio<1, 3>>(x) == doctest::Approx(std::cbrt(x)).epsilon(1e-5));
  CHECK(pow_calls.load() > 0);
}

TEST_CASE("gamma 1/2, 1, 2, 4 and 3/2 are computed without pow") {
  pow_calls = 0;
  const float x = opaque;
  float sink = gamma_power<std::ratio<1, 2>>(x) + gamma_power<std::ratio<1>>(x) + gamma_power<std::ratio<2>>(x) +
               gamma_power<std::ratio<4>>(x) + gamma_power<std::ratio<3, 2>>(x);
  CHECK(sink > 0);
  Network<AuthorsSpec<Skip::add, std::ratio<1, 2>>>::Scan in{}, out{};
  in.fill(x);
  auto half = std::make_unique<Network<AuthorsSpec<Skip::add, std::ratio<1, 2>>>>();
  auto ws = std::make_unique<Network<AuthorsSpec<Skip::add, std::ratio<1, 2>>>::Workspace>();
  half->infer(in, out, *ws);
  auto four = std::make_unique<Network<PaperSpec<Skip::none, std::ratio<4>>>>();
  auto ws4 = std::make_unique<Network<PaperSpec<Skip::none, std::ratio<4>>>::Workspace>();
  Network<PaperSpec<Skip::none, std::ratio<4>>>::Scan in4{}, out4{};
  in4.fill(x);
  four->infer(in4, out4, *ws4);
  CHECK(pow_calls.load() == 0);
}
