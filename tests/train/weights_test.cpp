// The trained models in weights/: the shipped mixture (default.safetensors) must load into
// Network<DeepMixtureSpec>, the point model (point.safetensors, what the examples load) into
// Network<DefaultSpec>, with the inference loader; each carries its provenance and gives sane distances.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <hallucinate/io/load.hpp>
#include <hallucinate/network.hpp>

#include "../support/files.hpp"

TEST_CASE("weights/point.safetensors loads into Network<DefaultSpec> and hallucinates sane ranges") {
  using namespace hallucinate;
  auto net = std::make_unique<Network<DefaultSpec>>();
  const Status s = io::load_safetensors_file(HALLUCINATE_POINT_WEIGHTS_FILE, *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  CHECK(net->loaded());
  CHECK(net->max_range() == doctest::Approx(30.0));

  const auto bytes = test::read_file(HALLUCINATE_POINT_WEIGHTS_FILE);
  io::SafetensorsView view;
  REQUIRE(view.open(bytes.data(), bytes.size()).ok());
  for (const char* key : {"beams", "skip", "gamma", "max_range", "bn_eps", "dataset", "seed", "epochs", "test_rmsle",
                          "test_baseline_rmsle"}) {
    char value[256];
    std::size_t n = 0;
    CAPTURE(key);
    CHECK(view.metadata(key, value, sizeof value, n));
  }

  // A corridor 2 m wide seen end-on: walls near, the far end open. Outputs are metres in [0, 30]
  // and, the network having learnt y <= x, not beyond the laser's own reading by more than noise.
  auto ws = std::make_unique<Network<DefaultSpec>::Workspace>();
  std::array<float, DefaultSpec::beams> scan{}, out{};
  for (int i = 0; i < DefaultSpec::beams; ++i) {
    const double angle = (i - (DefaultSpec::beams - 1) / 2.0) * 0.5 * 3.14159265358979 / 180.0;
    const double side = std::fabs(std::sin(angle)) > 1e-6 ? 1.0 / std::fabs(std::sin(angle)) : 1e9;
    scan[static_cast<std::size_t>(i)] = static_cast<float>(std::min(side, 30.0));
  }
  net->hallucinate(scan, out, *ws);
  for (int i = 0; i < DefaultSpec::beams; ++i) {
    CAPTURE(i);
    CHECK(std::isfinite(out[static_cast<std::size_t>(i)]));
    CHECK(out[static_cast<std::size_t>(i)] >= 0.0f);
    CHECK(out[static_cast<std::size_t>(i)] <= 30.0f);
  }
}

TEST_CASE("weights/default.safetensors, the shipped mixture, loads into Network<DeepMixtureSpec>; r_a grows with a") {
  using namespace hallucinate;
  using S = DeepMixtureSpec;
  auto net = std::make_unique<Network<S>>();
  const Status s = io::load_safetensors_file(HALLUCINATE_SHIPPED_WEIGHTS_FILE, *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  // Not into the paper's network: its metadata (five levels, a mixture head) names what it is.
  const Status wrong = io::load_safetensors_file(HALLUCINATE_SHIPPED_WEIGHTS_FILE, *std::make_unique<Network<DefaultSpec>>());
  CHECK_FALSE(wrong.ok());
  CHECK(wrong.code() == StatusCode::metadata_mismatch);

  const auto bytes = test::read_file(HALLUCINATE_SHIPPED_WEIGHTS_FILE);
  io::SafetensorsView view;
  REQUIRE(view.open(bytes.data(), bytes.size()).ok());
  for (const char* key : {"beams", "channels", "skip", "gamma", "head", "components", "max_range", "loss", "default_risk",
                          "default_far", "risk_calibration", "risk_calibration_fitted_on"}) {
    char value[1024];
    std::size_t n = 0;
    CAPTURE(key);
    CHECK(view.metadata(key, value, sizeof value, n));
  }

  // The card's risk calibration (weights/MODEL_CARD.md): loaded, and more cautious than the belief
  // at the default level (the validation truths were nearer than the belief's r_0.2 more often).
  CHECK(net->risk_calibration().knots() >= 10);
  CHECK(net->risk_calibration().belief_level(0.2f) < 0.2f);

  // The corridor of the point model's test: every r_a a distance in [0, 30] m, nearer for a lower a.
  auto ws = std::make_unique<Network<S>::Workspace>();
  std::array<float, S::beams> scan{}, low{}, median{};
  for (int i = 0; i < S::beams; ++i) {
    const double angle = (i - (S::beams - 1) / 2.0) * 0.5 * 3.14159265358979 / 180.0;
    const double side = std::fabs(std::sin(angle)) > 1e-6 ? 1.0 / std::fabs(std::sin(angle)) : 1e9;
    scan[static_cast<std::size_t>(i)] = static_cast<float>(std::min(side, 30.0));
  }
  net->hallucinate_at_risk(scan.data(), 0.05f, low.data(), *ws);
  net->hallucinate(scan, median, *ws);
  int nearer = 0;
  for (std::size_t i = 0; i < low.size(); ++i) {
    CAPTURE(i);
    CHECK(low[i] >= 0.0f);
    CHECK(median[i] <= 30.0f);
    CHECK(low[i] <= median[i]);
    nearer += low[i] < median[i];
  }
  CHECK(nearer > S::beams / 2);
}
