// hallucinate-embed --network: the network made at compile time from the int8 and fp16 files equals
// the one the loader makes from them, bit for bit, and needs no load.
#include <doctest/doctest.h>

#include <memory>
#include <type_traits>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"
#include "embedded_fp16_network.hpp"
#include "embedded_calibrated_network.hpp"
#include "embedded_int8_network.hpp"

using namespace hallucinate;

namespace {
template <class S>
int scans_differing(const Network<S>& embedded, const std::string& config) {
  auto loaded = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors_file(test::golden(config + ".safetensors").c_str(), *loaded);
  REQUIRE_MESSAGE(s.ok(), s.message());
  CHECK(embedded.loaded());
  CHECK(embedded.max_range() == loaded->max_range());
  const test::GoldenIO golden = test::load_io(config);
  auto ws = std::make_unique<typename Network<S>::Workspace>();
  int differing = 0;
  for (int r = 0; r < golden.inputs.rows; ++r) {
    typename Network<S>::Scan in{}, a{}, b{};
    for (int t = 0; t < S::beams; ++t) in[std::size_t(t)] = static_cast<float>(golden.inputs.row(r)[t]);
    embedded.infer(in, a, *ws);
    loaded->infer(in, b, *ws);
    differing += a != b;
  }
  return differing;
}
}  // namespace

TEST_CASE("an embedded int8 and fp16 network equals the loaded one, bit for bit") {
  static_assert(std::is_same<embedded_int8_network_spec, DefaultSpec::with_weight_storage<Int8>>::value,
                "the header spells the spec the library's alias names");
  static_assert(std::is_same<embedded_fp16_network_spec, DefaultSpec::with_weight_storage<Fp16>>::value, "");
  CHECK(scans_differing(embedded_int8_network, "quant_paper_config0_int8") == 0);
  CHECK(scans_differing(embedded_fp16_network, "quant_paper_config0_fp16") == 0);
}

TEST_CASE("an embedded network carries its file's risk calibration, and reads risk levels through it") {
  using S = embedded_calibrated_network_spec;
  static_assert(std::is_same<S, MixtureSpec>::value, "the header spells the spec the library's alias names");
  auto loaded = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors_file(test::golden("head_mixture2_calibrated.safetensors").c_str(), *loaded);
  REQUIRE_MESSAGE(s.ok(), s.message());
  const auto &e = embedded_calibrated_network.risk_calibration(), &l = loaded->risk_calibration();
  REQUIRE(l.knots() == 5);
  REQUIRE(e.knots() == l.knots());
  for (int j = 0; j < l.knots(); ++j) {
    CHECK(e.asked_knot(j) == l.asked_knot(j));
    CHECK(e.belief_knot(j) == l.belief_knot(j));
  }
  const test::GoldenIO golden = test::load_io("head_mixture2_authors_add_g2");
  auto ws = std::make_unique<Network<S>::Workspace>();
  int differing = 0;
  for (int r = 0; r < golden.inputs.rows; ++r) {
    std::array<float, S::beams> in{}, a{}, b{};
    for (int t = 0; t < S::beams; ++t) in[std::size_t(t)] = 30.0f * static_cast<float>(golden.inputs.row(r)[t]);
    for (const float risk : {0.05f, 0.3f}) {
      embedded_calibrated_network.hallucinate_at_risk(in.data(), risk, a.data(), *ws);
      loaded->hallucinate_at_risk(in.data(), risk, b.data(), *ws);
      differing += a != b;
    }
  }
  CHECK(differing == 0);
}
