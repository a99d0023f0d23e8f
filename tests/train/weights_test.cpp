// The shipped model, weights/default.safetensors, is what the examples load: it must load into
// Network<DefaultSpec> with the inference loader, carry its provenance, and give sane distances.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <hallucinate/io/load.hpp>
#include <hallucinate/network.hpp>

#include "../support/files.hpp"

TEST_CASE("weights/default.safetensors loads into Network<DefaultSpec> and hallucinates sane ranges") {
  using namespace hallucinate;
  auto net = std::make_unique<Network<DefaultSpec>>();
  const Status s = io::load_safetensors_file(HALLUCINATE_WEIGHTS_FILE, *net);
  REQUIRE_MESSAGE(s.ok(), s.message());
  CHECK(net->loaded());
  CHECK(net->max_range() == doctest::Approx(30.0));

  const auto bytes = test::read_file(HALLUCINATE_WEIGHTS_FILE);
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
