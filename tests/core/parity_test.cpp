// The fast network and the plain reference against PyTorch's outputs, for every published shape,
// skip mode and gamma (goldens from python/make_goldens.py).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <ratio>
#include <string>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"
#include "../support/reference_network.hpp"

using namespace hallucinate;

namespace {

struct Errors {
  double fast = 0, reference = 0, metres = 0;
};

// isa: the kernel's instruction set (layers/isa.hpp); every one this CPU has is checked below, so a
// broken narrower path fails on a machine whose widest one is fine.
template <class S>
Errors compare_with_pytorch(const std::string& config, simd::Isa isa = simd::chosen_isa()) {
  using Net = Network<S>;
  using T = typename S::scalar;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  REQUIRE(net->use_isa(isa));
  const Status s = io::load_safetensors_file(test::golden(config + ".safetensors").c_str(), *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  REQUIRE(net->loaded());
  CHECK(net->max_range() == T(30));

  const auto weights = test::read_file(test::golden(config + ".safetensors"));
  io::SafetensorsView file;
  REQUIRE(file.open(weights.data(), weights.size()).ok());
  const auto reference = test::ReferenceNetwork::from_file<S>(file);

  const test::GoldenIO golden = test::load_io(config);
  REQUIRE(golden.inputs.cols == S::beams);
  REQUIRE(golden.inputs.rows >= 20);
  Errors e;
  for (int r = 0; r < golden.inputs.rows; ++r) {
    typename Net::Scan in{}, out{}, metres_in{}, metres_out{};
    std::vector<double> x(S::beams);
    for (int t = 0; t < S::beams; ++t) {
      in[static_cast<std::size_t>(t)] = static_cast<T>(golden.inputs.row(r)[t]);
      metres_in[static_cast<std::size_t>(t)] = in[static_cast<std::size_t>(t)] * net->max_range();
      x[static_cast<std::size_t>(t)] = golden.inputs.row(r)[t];
    }
    net->infer(in, out, *ws);
    net->hallucinate(metres_in, metres_out, *ws);
    const std::vector<double> y = reference.forward(x);
    for (int t = 0; t < S::beams; ++t) {
      const double want = golden.outputs.row(r)[t];
      const std::size_t i = static_cast<std::size_t>(t);
      e.fast = std::max(e.fast, std::fabs(static_cast<double>(out[i]) - want));
      e.reference = std::max(e.reference, std::fabs(y[i] - want));
      e.metres = std::max(e.metres, std::fabs(static_cast<double>(metres_out[i]) / net->max_range() - want));
    }
  }
  MESSAGE(config << " (" << std::string(simd::isa_name(isa)) << "): max abs error fast " << e.fast << ", reference " << e.reference << ", metres " << e.metres);
  return e;
}

template <class S>
void check_float(const std::string& config) {
  for (simd::Isa isa : simd::all_isas) {
    if (!simd::cpu_has(isa)) continue;
    const Errors e = compare_with_pytorch<S>(config, isa);
    CHECK(e.fast <= 1e-5);
    CHECK(e.reference <= 1e-5);
    CHECK(e.metres <= 1e-5);
  }
}

using half = std::ratio<1, 2>;
using one = std::ratio<1>;
using two = std::ratio<2>;
using four = std::ratio<4>;

}  // namespace

TEST_CASE("authors' shape (N=126) matches PyTorch within 1e-5") {
  check_float<AuthorsSpec<Skip::none, half>>("authors_none_g1_2");
  check_float<AuthorsSpec<Skip::none, one>>("authors_none_g1");
  check_float<AuthorsSpec<Skip::none, two>>("authors_none_g2");
  check_float<AuthorsSpec<Skip::none, four>>("authors_none_g4");
  check_float<AuthorsSpec<Skip::add, half>>("authors_add_g1_2");
  check_float<AuthorsSpec<Skip::add, one>>("authors_add_g1");
  check_float<AuthorsSpec<Skip::add, two>>("authors_add_g2");
  check_float<AuthorsSpec<Skip::add, four>>("authors_add_g4");
}

TEST_CASE("paper's shape (N=128) matches PyTorch within 1e-5") {
  check_float<PaperSpec<Skip::none, half>>("paper_none_g1_2");
  check_float<PaperSpec<Skip::none, one>>("paper_none_g1");
  check_float<PaperSpec<Skip::none, two>>("paper_none_g2");
  check_float<PaperSpec<Skip::none, four>>("paper_none_g4");
  check_float<PaperSpec<Skip::add, half>>("paper_add_g1_2");
  check_float<PaperSpec<Skip::add, one>>("paper_add_g1");
  check_float<PaperSpec<Skip::add, two>>("paper_add_g2");
  check_float<PaperSpec<Skip::add, four>>("paper_add_g4");
}

TEST_CASE("double precision matches PyTorch float64 within 1e-10") {
  for (simd::Isa isa : simd::all_isas) {
    if (!simd::cpu_has(isa)) continue;
    const Errors e = compare_with_pytorch<PaperSpec<Skip::add, two, double>>("paper_add_g2_f64", isa);
    CHECK(e.fast <= 1e-10);
    CHECK(e.reference <= 1e-10);
    CHECK(e.metres <= 1e-10);
  }
}

TEST_CASE("weights stored as F64 and F16 load, converted, and match PyTorch") {
  check_float<AuthorsSpec<>>("authors_add_g2_wf64");
  check_float<AuthorsSpec<>>("authors_add_g2_wf16");
}

TEST_CASE("a file without metadata loads into the user's spec") {
  check_float<AuthorsSpec<>>("authors_add_g2_nometa");
}

TEST_CASE("a gamma or skip mode other than the golden's gives a different output (the test can fail)") {
  // The same weights read with the wrong head: the error must be far above the tolerance.
  const Errors wrong_gamma = compare_with_pytorch<AuthorsSpec<Skip::add, one>>("authors_add_g2_nometa");
  CHECK(wrong_gamma.fast > 1e-2);
  const Errors wrong_skip = compare_with_pytorch<AuthorsSpec<Skip::none, two>>("authors_add_g2_nometa");
  CHECK(wrong_skip.fast > 1e-2);
}

TEST_CASE("two parts of infer_part give infer's output bit for bit on every instruction set") {
  using S = AuthorsSpec<>;
  using Net = Network<S>;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  auto split = std::make_unique<SplitWorkspace<S, 2>>();
  REQUIRE(io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *net).ok());
  const test::GoldenIO golden = test::load_io("authors_add_g2");
  for (simd::Isa isa : simd::all_isas) {
    if (!net->use_isa(isa)) continue;
    int differing = 0;
    for (int r = 0; r < golden.inputs.rows; ++r) {
      Net::Scan in{}, whole{}, parts{};
      for (int t = 0; t < S::beams; ++t) in[static_cast<std::size_t>(t)] = static_cast<float>(golden.inputs.row(r)[t]);
      net->infer(in, whole, *ws);
      infer_part<0, 2>(*net, in.data(), 1.0f, parts.data(), 1.0f, *split);
      infer_part<1, 2>(*net, in.data(), 1.0f, parts.data(), 1.0f, *split);
      differing += std::memcmp(whole.data(), parts.data(), sizeof whole) != 0;
    }
    MESSAGE(std::string(simd::isa_name(isa)) << ": " << differing << " scans differ");
    CHECK(differing == 0);
  }
}

#if HALLUCINATE_DISPATCH
TEST_CASE("a network runs the widest instruction set the CPU has, or the one HALLUCINATE_ISA names") {
  simd::Isa widest = simd::Isa::sse2;
  for (simd::Isa isa : simd::all_isas)
    if (simd::cpu_has(isa)) {
      widest = isa;
      break;
    }
  unsetenv("HALLUCINATE_ISA");
  CHECK(Network<AuthorsSpec<>>().isa() == widest);
  for (simd::Isa isa : simd::all_isas) {
    if (!simd::cpu_has(isa)) continue;
    setenv("HALLUCINATE_ISA", simd::isa_name(isa), 1);
    CHECK(Network<AuthorsSpec<>>().isa() == isa);
  }
  CHECK(simd::isa_request_problem() == nullptr);  // the last one the CPU has
  setenv("HALLUCINATE_ISA", "avx1024", 1);  // unknown: ignored by the network, reported for programs
  CHECK(Network<AuthorsSpec<>>().isa() == widest);
  REQUIRE(simd::isa_request_problem() != nullptr);
  CHECK(std::string(simd::isa_request_problem()).find("none of avx512, avx2, sse2") != std::string::npos);
  unsetenv("HALLUCINATE_ISA");
  CHECK(simd::isa_request_problem() == nullptr);
  CHECK(simd::cpu_has(simd::Isa::sse2));  // every x86-64 CPU: the path that is always there
}
#else
TEST_CASE("without the dispatch, a set HALLUCINATE_ISA is reported: it would change nothing") {
  unsetenv("HALLUCINATE_ISA");
  CHECK(simd::isa_request_problem() == nullptr);
  setenv("HALLUCINATE_ISA", "sse2", 1);
  REQUIRE(simd::isa_request_problem() != nullptr);
  CHECK(std::string(simd::isa_request_problem()).find("no run-time dispatch") != std::string::npos);
  unsetenv("HALLUCINATE_ISA");
}
#endif
