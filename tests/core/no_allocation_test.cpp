// infer() and hallucinate() allocate nothing: a counting global operator new in this binary, and
// Eigen's EIGEN_RUNTIME_NO_MALLOC guard (Eigen asserts if it would allocate while disallowed).
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"

#include "../support/counting_new.hpp"

using hallucinate::test::allocations;

using namespace hallucinate;

TEST_CASE("the counter sees allocations (so it can fail)") {
  const long before = allocations.load();
  auto p = std::make_unique<int>(3);
  CHECK(allocations.load() == before + 1);
}

TEST_CASE("no heap allocation inside infer and hallucinate, on std::array and Eigen scans") {
  using Net = Network<DefaultSpec>;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  REQUIRE(io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *net).ok());
  Net::Scan in{}, out{};
  Eigen::Matrix<float, 126, 1> ein, eout;
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = ein[static_cast<Eigen::Index>(i)] = 0.01f * static_cast<float>(i);

  const long before = allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int repeat = 0; repeat < 3; ++repeat) {
    net->infer(in, out, *ws);
    net->hallucinate(in, out, *ws);
    net->infer(ein, eout, *ws);
    net->hallucinate(ein, eout, *ws);
    net->infer(in.data(), out.data(), *ws);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(allocations.load() == before);
  net->infer(in, out, *ws);
  net->infer(ein, eout, *ws);
  for (std::size_t i = 0; i < out.size(); ++i) CHECK(eout[static_cast<Eigen::Index>(i)] == out[i]);  // same scan
}

namespace {
template <class S>
long allocations_in_infer(const char* golden) {
  using Net = Network<S>;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  REQUIRE(io::load_safetensors_file(test::golden(golden).c_str(), *net).ok());
  typename Net::Scan in{}, out{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.01f * static_cast<float>(i);
  static_assert(noexcept(net->infer(in, out, *ws)), "infer must be noexcept");
  const long before = allocations.load();
  for (int repeat = 0; repeat < 3; ++repeat) {
    net->infer(in, out, *ws);
    net->hallucinate(in, out, *ws);
  }
  return allocations.load() - before;
}
}  // namespace

TEST_CASE("no heap allocation inside infer and hallucinate with fp16 and int8 weights") {
  CHECK(allocations_in_infer<DefaultSpec::with_weight_storage<Fp16>>("quant_paper_config0_fp16.safetensors") == 0);
  CHECK(allocations_in_infer<DefaultSpec::with_weight_storage<Int8>>("quant_paper_config0_int8.safetensors") == 0);
}

TEST_CASE("infer and hallucinate are noexcept") {
  using Net = Network<DefaultSpec>;
  Net::Scan a{}, b{};
  const Net* net = nullptr;
  Net::Workspace* ws = nullptr;
  static_assert(noexcept(net->infer(a, b, *ws)), "infer must be noexcept");
  static_assert(noexcept(net->hallucinate(a, b, *ws)), "hallucinate must be noexcept");
  CHECK(true);
}

namespace {
// Every call a distributional head adds, three times, with the counter and Eigen's guard watching.
template <class S>
void check_head_allocates_nothing(const char* weights) {
  using Net = Network<S>;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  auto split = std::make_unique<SplitWorkspace<S, 2>>();
  auto belief = std::make_unique<typename Net::Belief>();
  REQUIRE(io::load_safetensors_file(test::golden(weights).c_str(), *net).ok());
  typename Net::Scan in{}, out{}, other{};
  Eigen::Matrix<float, Net::beams, 1> ein, eout;
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = ein[static_cast<Eigen::Index>(i)] = 0.01f * static_cast<float>(i);

  const long before = allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int repeat = 0; repeat < 3; ++repeat) {
    net->infer(in, out, *ws);
    net->hallucinate(ein, eout, *ws);
    net->infer_belief(in.data(), *belief, *ws);
    net->hallucinate_belief(in.data(), *belief, *ws);
    net->hallucinate_at_risk(in.data(), 0.05f, out.data(), *ws);
    quantile(*belief, 0.1f, out.data());
    probability_within(*belief, 1.5f, out.data());
    spread(*belief, out.data());
    infer_part<0, 2>(*net, in.data(), 1.0f, other.data(), 1.0f, *split);
    infer_part<1, 2>(*net, in.data(), 1.0f, other.data(), 1.0f, *split);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(allocations.load() == before);
  net->infer(in, out, *ws);
  CHECK(other == out);  // the split ran: its two parts are infer's median
}
}  // namespace

TEST_CASE("no heap allocation in a Laplace or mixture head's calls: belief, median, risk, quantile, probability, spread, parts") {
  check_head_allocates_nothing<LaplaceSpec>("head_laplace_authors_add_g2.safetensors");
  check_head_allocates_nothing<MixtureSpec>("head_mixture2_authors_add_g2.safetensors");
}

TEST_CASE("a distributional head's calls are noexcept") {
  using Net = Network<MixtureSpec>;
  const Net* net = nullptr;
  Net::Workspace* ws = nullptr;
  Net::Belief* b = nullptr;
  const float* in = nullptr;
  float* out = nullptr;
  static_assert(noexcept(net->infer_belief(in, *b, *ws)), "infer_belief must be noexcept");
  static_assert(noexcept(net->hallucinate_belief(in, *b, *ws)), "hallucinate_belief must be noexcept");
  static_assert(noexcept(net->hallucinate_at_risk(in, 0.05f, out, *ws)), "hallucinate_at_risk must be noexcept");
  static_assert(noexcept(quantile(*b, 0.05f, out)), "quantile must be noexcept");
  static_assert(noexcept(probability_within(*b, 1.0f, out)), "probability_within must be noexcept");
  static_assert(noexcept(spread(*b, out)), "spread must be noexcept");
  CHECK(true);
}
