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

TEST_CASE("infer and hallucinate are noexcept") {
  using Net = Network<DefaultSpec>;
  Net::Scan a{}, b{};
  const Net* net = nullptr;
  Net::Workspace* ws = nullptr;
  static_assert(noexcept(net->infer(a, b, *ws)), "infer must be noexcept");
  static_assert(noexcept(net->hallucinate(a, b, *ws)), "hallucinate must be noexcept");
  CHECK(true);
}
