// infer() takes the same time whatever the scan holds. The code has no data-dependent branch, but a
// CPU can still be slower on some values (subnormal arithmetic), so this measures: the fastest of many
// runs per input class, classes interleaved so that other load on the machine hits all alike, and
// the slowest class may take at most 1.3 times the fastest.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "scan_checks.hpp"
#include "support.hpp"

using namespace hallucinate;
using namespace hallucinate::reliability;

namespace {

constexpr double allowed_spread = 1.3;

struct Class {
  std::string name;
  std::function<void()> run;
  double best = 1e300;
};

// The fastest of `rounds` timings of each class, round-robin.
void measure(std::vector<Class>& classes, int rounds) {
  for (int r = 0; r < rounds; ++r)
    for (auto& c : classes) {
      const auto t0 = std::chrono::steady_clock::now();
      c.run();
      const auto t1 = std::chrono::steady_clock::now();
      c.best = std::min(c.best, std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
}

double spread(const std::vector<Class>& classes) {
  double lo = 1e300, hi = 0;
  for (const auto& c : classes) {
    lo = std::min(lo, c.best);
    hi = std::max(hi, c.best);
    MESSAGE(c.name << ": " << c.best << " us");
  }
  return hi / lo;
}

}  // namespace

TEST_CASE("infer time does not depend on the scan") {
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  REQUIRE(io::load_safetensors_file(default_weights_path().c_str(), *net).ok());
  using lim = std::numeric_limits<float>;
  Bits bits(9);
  Net::Scan out;
  std::vector<std::pair<std::string, Net::Scan>> scans;
  auto filled = [](float v) { Net::Scan s; s.fill(v); return s; };
  Net::Scan random_valid, random_bits;
  for (auto& x : random_valid) x = bits.uniform();
  for (auto& x : random_bits) x = bits.any_float();
  scans = {{"typical 0.3", filled(0.3f)},        {"zeros", filled(0.0f)},
           {"ones (no return)", filled(1.0f)},   {"NaN", filled(lim::quiet_NaN())},
           {"+inf", filled(lim::infinity())},    {"negative", filled(-5.0f)},
           {"smallest normal", filled(lim::min())}, {"denormal", filled(lim::denorm_min())},
           {"random valid", random_valid},        {"random bit patterns", random_bits}};
  std::vector<Class> classes;
  for (auto& s : scans) classes.push_back({s.first, [&, in = s.second] { net->infer(in, out, *ws); }});
  measure(classes, 300);
  const double ratio = spread(classes);
  MESSAGE("slowest / fastest = " << ratio);
  CHECK(ratio <= allowed_spread);
}

// The measurement can fail: a function that does twice the work on NaN input is caught.
TEST_CASE("the timing check sees a data-dependent function") {
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  REQUIRE(io::load_safetensors_file(default_weights_path().c_str(), *net).ok());
  Net::Scan ordinary, nan, out;
  ordinary.fill(0.3f);
  nan.fill(std::numeric_limits<float>::quiet_NaN());
  auto data_dependent = [&](const Net::Scan& in) {
    net->infer(in, out, *ws);
    if (in[0] != in[0]) net->infer(in, out, *ws);  // a second pass only for NaN
  };
  std::vector<Class> classes = {{"ordinary", [&] { data_dependent(ordinary); }},
                                {"NaN", [&] { data_dependent(nan); }}};
  measure(classes, 100);
  CHECK(spread(classes) > allowed_spread);
}
