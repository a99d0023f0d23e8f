// What the spec computes at compile time, against the numbers of method-facts and the issue.
#include <doctest/doctest.h>

#include <hallucinate/hallucinate.hpp>

using namespace hallucinate;

// The lengths of method-facts: 64 -> 32 -> 16 -> 8, 16 -> 32 -> 64 -> N, for both published shapes.
template <class S>
constexpr bool has_published_lengths() {
  constexpr int expected[8] = {64, 32, 16, 8, 16, 32, 64, S::beams};
  for (int l = 0; l < 8; ++l)
    if (S::length_out(l) != expected[l]) return false;
  return true;
}
static_assert(has_published_lengths<AuthorsSpec<>>());
static_assert(has_published_lengths<PaperSpec<>>());
static_assert(AuthorsSpec<>::multiply_adds() == 1157120, "the issue's 1,157,120 multiply-adds");
static_assert(PaperSpec<>::multiply_adds() == 1157120);
static_assert(Network<DefaultSpec>::layer_type<0>::in_channels == 1);
static_assert(Network<DefaultSpec>::layer_type<7>::out_channels == 1);
static_assert(Network<DefaultSpec>::layer_type<3>::length_out == 8);
static_assert(DefaultSpec::skip_source(4) == 2 && DefaultSpec::skip_source(6) == 0 && DefaultSpec::skip_source(7) == -1);
static_assert(AuthorsSpec<Skip::none>::skip_source(4) == -1);

TEST_CASE("gamma powers without std::pow agree with std::pow") {
  for (double x : {0.0, 1e-7, 0.25, 0.5, 0.9999, 1.0}) {
    CHECK(gamma_power<std::ratio<2>>(x) == doctest::Approx(std::pow(x, 2.0)).epsilon(1e-15));
    CHECK(gamma_power<std::ratio<4>>(x) == doctest::Approx(std::pow(x, 4.0)).epsilon(1e-15));
    CHECK(gamma_power<std::ratio<1, 2>>(x) == doctest::Approx(std::pow(x, 0.5)).epsilon(1e-15));
    CHECK(gamma_power<std::ratio<3, 2>>(x) == doctest::Approx(std::pow(x, 1.5)).epsilon(1e-15));
    CHECK(gamma_power<std::ratio<1, 3>>(x) == doctest::Approx(std::pow(x, 1.0 / 3.0)).epsilon(1e-15));
    CHECK(gamma_power<std::ratio<1>>(x) == x);
  }
}

TEST_CASE("the weights object and the workspace are no bigger than the network needs") {
  using S = DefaultSpec;
  constexpr std::size_t parameters = static_cast<std::size_t>(S::parameters()) * sizeof(float);
  std::size_t activations = S::beams;  // the input scan
  for (int l = 0; l < S::layers - 1; ++l)
    activations += static_cast<std::size_t>(S::length_out(l)) * static_cast<std::size_t>(S::out_channels(l));
  activations *= sizeof(float);
  const std::size_t ours = sizeof(Network<S>) + sizeof(Network<S>::Workspace);
  MESSAGE("weights " << sizeof(Network<S>) << " B (parameters " << parameters << " B), workspace "
                     << sizeof(Network<S>::Workspace) << " B (activations " << activations << " B)");
  CHECK(static_cast<double>(ours) <= 1.05 * static_cast<double>(parameters + activations));
}
