// fp16 and int8 weights (layers/weight_storage.hpp) against PyTorch's model of the same stored numbers
// (python/make_quant_goldens.py: the paper's configuration and the shipped model, quantised by
// python/quantise_weights.py, run in float64 with the dequantised weights). The tolerance is the
// float model's, 1e-5: the stored numbers are exact in float, so what is left is float32 rounding
// in the accumulation (int8 sums x * q and scales once, a reassociation of the same products).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"
#include "../support/reference_network.hpp"

using namespace hallucinate;

namespace {

constexpr double tolerance = 1e-5;

template <class S>
std::unique_ptr<Network<S>> load_net(const std::string& config, simd::Isa isa) {
  auto net = std::make_unique<Network<S>>();
  REQUIRE(net->use_isa(isa));
  const Status s = io::load_safetensors_file(test::golden(config + ".safetensors").c_str(), *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return net;
}

template <class S, std::size_t N>
void copy_row(const test::Matrix& m, int r, std::array<typename S::scalar, N>& out) {
  REQUIRE(m.cols == int(N));
  for (std::size_t t = 0; t < N; ++t) out[t] = static_cast<typename S::scalar>(m.row(r)[t]);
}

template <int... p, class S>
void all_parts(const Network<S>& net, const float* in, float* out, SplitWorkspace<S, 2>& split,
               std::integer_sequence<int, p...>) {
  (infer_part<p, 2>(net, in, 1.0f, out, 1.0f, split), ...);
}

struct PointErrors {
  double fast = 0, reference = 0;
  int split_differs = 0;
};

// A point head: infer's output, and the plain double reference's (tests/support), per beam.
template <class S>
PointErrors point_parity(const std::string& config, simd::Isa isa, const std::string& golden_of = "") {
  using Net = Network<S>;
  auto net = load_net<S>(config, isa);
  auto ws = std::make_unique<typename Net::Workspace>();
  auto split = std::make_unique<SplitWorkspace<S, 2>>();
  const auto bytes = test::read_file(test::golden(config + ".safetensors"));
  io::SafetensorsView file;
  REQUIRE(file.open(bytes.data(), bytes.size()).ok());
  const auto reference = test::ReferenceNetwork::from_file<S>(file);
  const test::GoldenIO golden = test::load_io(golden_of.empty() ? config : golden_of);
  REQUIRE(golden.inputs.rows >= 20);
  PointErrors e;
  for (int r = 0; r < golden.inputs.rows; ++r) {
    typename Net::Scan in{}, out{}, parts{};
    copy_row<S>(golden.inputs, r, in);
    net->infer(in, out, *ws);
    all_parts(*net, in.data(), parts.data(), *split, std::make_integer_sequence<int, 2>{});
    e.split_differs += parts != out;
    const std::vector<double> y = reference.forward(std::vector<double>(in.begin(), in.end()));
    for (int t = 0; t < S::beams; ++t) {
      const double want = golden.outputs.row(r)[t];
      e.fast = std::max(e.fast, std::fabs(double(out[std::size_t(t)]) - want));
      e.reference = std::max(e.reference, std::fabs(y[std::size_t(t)] - want));
    }
  }
  return e;
}

// A mixture head: the belief (each component's location, scale, weight), per beam, relative to
// max(1, |value|): the shipped model's scale channels reach about 50, where float32's own rounding is
// above 1e-5 absolute (PyTorch's float32 run of the float model is 1.4e-5 from its float64 run there).
template <class S>
double belief_parity(const std::string& config, simd::Isa isa) {
  using Net = Network<S>;
  constexpr int K = S::head::components;
  auto net = load_net<S>(config, isa);
  auto ws = std::make_unique<typename Net::Workspace>();
  auto belief = std::make_unique<typename Net::Belief>();
  const auto bytes = test::read_file(test::golden(config + ".io.safetensors"));
  io::SafetensorsView file;
  REQUIRE(file.open(bytes.data(), bytes.size()).ok());
  const test::Matrix inputs = test::tensor(file, "inputs");
  double worst = 0;
  for (int r = 0; r < inputs.rows; ++r) {
    typename Net::Scan in{};
    copy_row<S>(inputs, r, in);
    net->infer_belief(in.data(), *belief, *ws);
    for (int k = 0; k < K; ++k) {
      const std::string n = std::to_string(k);
      const test::Matrix location = test::tensor(file, ("location_" + n).c_str()),
                         scale = test::tensor(file, ("scale_" + n).c_str()),
                         weight = test::tensor(file, ("weight_" + n).c_str());
      for (int t = 0; t < S::beams; ++t) {
        const std::size_t i = std::size_t(t);
        auto relative = [](double got, double want) { return std::fabs(got - want) / std::max(1.0, std::fabs(want)); };
        worst = std::max(worst, relative(belief->location[std::size_t(k)][i], location.row(r)[t]));
        worst = std::max(worst, relative(belief->scale[std::size_t(k)][i], scale.row(r)[t]));
        worst = std::max(worst, relative(belief->weight[std::size_t(k)][i], weight.row(r)[t]));
      }
    }
  }
  return worst;
}

}  // namespace

// Every instruction set this CPU has (layers/isa.hpp), as parity_test.
TEST_CASE("the paper's configuration with fp16 and int8 weights matches PyTorch's dequantised model within 1e-5") {
 for (simd::Isa isa : simd::all_isas) {
  if (!simd::cpu_has(isa)) continue;
  const PointErrors half = point_parity<DefaultSpec::with_weight_storage<Fp16>>("quant_paper_config0_fp16", isa);
  const PointErrors int8 = point_parity<DefaultSpec::with_weight_storage<Int8>>("quant_paper_config0_int8", isa);
  MESSAGE(std::string(simd::isa_name(isa)) << ": fp16: " << half.fast << " (reference " << half.reference << "); int8: "
                              << int8.fast << " (reference " << int8.reference << ")");
  for (const PointErrors& e : {half, int8}) {
    CHECK(e.fast <= tolerance);
    CHECK(e.reference <= tolerance);
    CHECK(e.split_differs == 0);  // infer_part gives infer's bits for every storage
  }
 }
}

TEST_CASE("the goldens tell the storages apart: the float model misses the int8 golden, the int8 model the fp16 one") {
  const simd::Isa isa = simd::chosen_isa();
  const PointErrors float_on_int8 = point_parity<DefaultSpec>("paper_config0_float", isa, "quant_paper_config0_int8");
  const PointErrors int8_on_fp16 = point_parity<DefaultSpec::with_weight_storage<Int8>>(
      "quant_paper_config0_int8", isa, "quant_paper_config0_fp16");
  MESSAGE("float on the int8 golden: " << float_on_int8.fast << "; int8 on the fp16 golden: " << int8_on_fp16.fast);
  CHECK(float_on_int8.fast > 100 * tolerance);
  CHECK(int8_on_fp16.fast > 100 * tolerance);
}

TEST_CASE("the shipped model with fp16 and int8 weights gives PyTorch's belief within 1e-5 (relative above 1)") {
  for (simd::Isa isa : simd::all_isas) {
    if (!simd::cpu_has(isa)) continue;
    const double half = belief_parity<DeepMixtureSpec::with_weight_storage<Fp16>>("quant_default_fp16", isa);
    const double int8 = belief_parity<DeepMixtureSpec::with_weight_storage<Int8>>("quant_default_int8", isa);
    MESSAGE(std::string(simd::isa_name(isa)) << ": fp16: " << half << "; int8: " << int8);
    CHECK(half <= tolerance);
    CHECK(int8 <= tolerance);
  }
}
