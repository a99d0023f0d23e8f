// A distributional head's outputs stay in range for any last-layer values and any risk level: the
// belief (locations in [0, upper], scales at least min_scale, weights summing to 1), quantiles in
// [0, upper], probabilities in [0, 1], the spread never NaN nor negative. And through the network
// for any input bits. (head.hpp; the point head's contract is hostile_input_test's.)
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"

using namespace hallucinate;

namespace {

constexpr float infinity = std::numeric_limits<float>::infinity();
constexpr float not_a_number = std::numeric_limits<float>::quiet_NaN();

// The contract on one belief and everything derived from it; counts the violations.
template <class B>
int violations(const B& b, float upper) {
  constexpr int K = B::components, N = B::beams;
  int bad = 0;
  for (int i = 0; i < N; ++i) {
    float total = 0;
    for (int k = 0; k < K; ++k) {
      const float mu = b.location[std::size_t(k)][std::size_t(i)], s = b.scale[std::size_t(k)][std::size_t(i)],
                  w = b.weight[std::size_t(k)][std::size_t(i)];
      bad += !(mu >= 0 && mu <= upper);
      bad += !(s >= float(min_scale) * upper);  // +infinity only if the last layer overflowed
      bad += !(w >= 0 && w <= 1);
      total += w;
    }
    bad += !(std::fabs(total - 1) <= 1e-5f);
  }
  std::array<float, std::size_t(N)> out{};
  for (const float a : {0.0f, 1e-9f, 0.01f, 0.05f, 0.5f, 0.9f, 1.0f, -1.0f, 2.0f, not_a_number, infinity, -infinity}) {
    quantile(b, a, out.data());
    for (const float v : out) bad += !(v >= 0 && v <= upper);
  }
  for (const float d : {0.0f, 0.05f * upper, upper, -1.0f, 1e30f, not_a_number, infinity, -infinity}) {
    probability_within(b, d, out.data());
    for (const float v : out) bad += !(v >= 0 && v <= 1);
  }
  spread(b, out.data());
  for (const float v : out) bad += !(v >= 0);  // never NaN: NaN fails every comparison
  return bad;
}

float from_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

template <class H>
void check_decoded_values() {
  constexpr int N = 126, C = H::channels;
  using B = Belief<float, H::components, N>;
  auto b = std::make_unique<B>();
  std::vector<float> raw(std::size_t(N) * C);
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 100.0f, -100.0f, 3e38f, -3e38f, infinity, -infinity, not_a_number,
                           std::numeric_limits<float>::denorm_min(), 1e-30f, 88.0f, -88.0f, 1e4f, -1e4f};
  std::mt19937 gen(16);
  for (int round = 0; round < 200; ++round) {
    for (std::size_t i = 0; i < raw.size(); ++i)
      raw[i] = round % 2 ? special[gen() % (sizeof special / sizeof special[0])] : from_bits(std::uint32_t(gen()));
    for (const float unit : {1.0f, 30.0f}) {
      decode_belief<H, float, N>(raw.data(), unit, *b);
      CHECK(violations(*b, unit) == 0);
    }
  }
}

}  // namespace

TEST_CASE("a Laplace head's belief and what is derived from it stay in range for any last-layer values") {
  check_decoded_values<LaplaceHead<std::ratio<2>>>();
  check_decoded_values<LaplaceHead<std::ratio<1, 2>>>();
}

TEST_CASE("a mixture head's belief and what is derived from it stay in range for any last-layer values") {
  check_decoded_values<LaplaceMixtureHead<2, std::ratio<2>>>();
  check_decoded_values<LaplaceMixtureHead<3, std::ratio<1>>>();
}

TEST_CASE("the range checks see a broken belief (the test can fail)") {
  auto b = std::make_unique<Belief<float, 2, 126>>();
  b->location[0].fill(0.5f);
  b->location[1].fill(0.5f);
  b->scale[0].fill(0.01f);
  b->scale[1].fill(0.01f);
  b->weight[0].fill(0.5f);
  b->weight[1].fill(0.5f);
  CHECK(violations(*b, 1.0f) == 0);
  b->weight[1][7] = not_a_number;
  CHECK(violations(*b, 1.0f) > 0);
}

TEST_CASE("through the network, any input bits give a median and risk ranges in range") {
  using Net = Network<MixtureSpec>;
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors_file(test::golden("head_mixture2_authors_add_g2.safetensors").c_str(), *net).ok());
  auto ws = std::make_unique<Net::Workspace>();
  auto b = std::make_unique<Net::Belief>();
  std::mt19937 gen(17);
  int bad = 0;
  for (int round = 0; round < 50; ++round) {
    Net::Scan in{}, out{};
    for (float& v : in) v = from_bits(std::uint32_t(gen()));
    net->hallucinate(in, out, *ws);
    for (const float v : out) bad += !(v >= 0 && v <= net->max_range());
    net->hallucinate_at_risk(in.data(), 0.05f, out.data(), *ws);
    for (const float v : out) bad += !(v >= 0 && v <= net->max_range());
    net->hallucinate_belief(in.data(), *b, *ws);
    bad += violations(*b, net->max_range());
  }
  CHECK(bad == 0);
}

TEST_CASE("the scale's fixed-step log1p is within 1 ulp of log1p on [0, 1] (float; 3 ulp in double)") {
  double worst = 0, worst_double = 0;
  for (std::uint32_t bits = 0; bits <= 0x3f800000u; bits += 97) {  // every 97th float in [0, 1]
    const float e = from_bits(bits);
    const double exact = std::log1p(static_cast<double>(e));
    const float ulp = std::nextafter(static_cast<float>(exact), 2.0f) - static_cast<float>(exact);
    if (ulp > 0) worst = std::max(worst, std::fabs(detail::log1p_unit(e) - exact) / ulp);
  }
  for (int i = 0; i <= 100000; ++i) {
    const double e = std::pow(2.0, -60.0 * i / 100000.0);
    const long double exact = std::log1p(static_cast<long double>(e));
    const double ulp = std::nextafter(static_cast<double>(exact), 2.0) - static_cast<double>(exact);
    worst_double = std::max(worst_double, static_cast<double>(std::fabs(detail::log1p_unit(e) - exact) / ulp));
  }
  MESSAGE("log1p_unit: " << worst << " ulp (float), " << worst_double << " ulp (double)");
  CHECK(worst <= 1.0);
  CHECK(worst_double <= 3.0);
  CHECK(detail::log1p_unit(0.0f) == 0.0f);
  CHECK(detail::log1p_unit(1.0f) == static_cast<float>(std::log(2.0)));
}

// The belief is the mixture conditioned on [0, upper] (head.hpp): a wide hypothesis near the robot
// (the beams beside a run of no-return beams) gives the truncated Laplace's quantile, not 0 m, and a
// belief with (almost) no mass in [0, upper] is uniform there. The closed forms here are computed in
// long double, apart from head.hpp's bisection.
TEST_CASE("a wide hypothesis is conditioned on [0, upper]: its low quantiles are not 0 m") {
  constexpr int N = 4;
  Belief<float, 1, N> b;
  b.upper = 30.0f;
  const float mu[N] = {2.91f, 0.0f, 29.0f, 1.0f}, sd[N] = {25.46f, 3.0f, 40.0f, 1e30f};
  for (int i = 0; i < N; ++i) {
    b.location[0][std::size_t(i)] = mu[i];
    b.scale[0][std::size_t(i)] = sd[i];
    b.weight[0][std::size_t(i)] = 1.0f;
  }
  auto cdf = [](long double r, long double m, long double s) {
    const long double z = (r - m) / s;
    return z < 0 ? 0.5L * std::exp(z) : 1 - 0.5L * std::exp(-z);
  };
  auto inverse = [](long double p, long double m, long double s) {
    return p < 0.5L ? m + s * std::log(2 * p) : m - s * std::log(2 * (1 - p));
  };
  for (const float a : {0.05f, 0.3f, 0.5f, 0.9f}) {
    CAPTURE(a);
    std::array<float, N> r{}, p{};
    quantile(b, a, r.data());
    for (int i = 0; i < 3; ++i) {
      CAPTURE(i);
      const long double f0 = cdf(0, mu[i], sd[i]), f1 = cdf(30, mu[i], sd[i]);
      const long double want = inverse(f0 + a * (f1 - f0), mu[i], sd[i]);
      CHECK(std::fabs(r[std::size_t(i)] - want) <= 1e-4L * 30);
      CHECK(r[std::size_t(i)] > 0.0f);
    }
    CHECK(std::fabs(r[3] - a * 30.0f) <= 1e-5f * 30);  // no mass within 30 m: uniform
    // And P(true range < r_a) is a again.
    for (int i = 0; i < N; ++i) p[std::size_t(i)] = cumulative(b, i, r[std::size_t(i)]);
    for (int i = 0; i < N; ++i) CHECK(std::fabs(p[std::size_t(i)] - a) <= 1e-4f);
  }
  // The motivating beam: r_0.3 of a Laplace at 2.91 m with a 25.46 m scale was -9.9 m, clamped to 0.
  std::array<float, N> r{};
  quantile(b, 0.3f, r.data());
  CHECK(r[0] > 5.0f);
  // Probabilities: nothing below 0 m, all of it below upper.
  std::array<float, N> w{};
  probability_within(b, 0.0f, w.data());
  for (const float v : w) CHECK(v == 0.0f);
  probability_within(b, 30.0f, w.data());
  for (const float v : w) CHECK(v == doctest::Approx(1.0f));
}
