// Helpers shared by the reliability tests: which weights file is "the default", and a bitwise
// comparison of two loaded networks (the only honest meaning of "the same network").
#pragma once

#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"

namespace hallucinate::reliability {

using Net = Network<DefaultSpec>;

// The trained point model (weights/point.safetensors, the shape these tests run), else the PyTorch
// golden of the same shape and format.
inline std::string default_weights_path() {
  const std::string shipped = std::string(HALLUCINATE_SOURCE_DIR) + "/weights/point.safetensors";
  if (std::FILE* f = std::fopen(shipped.c_str(), "rb")) {
    std::fclose(f);
    return shipped;
  }
  return test::golden("authors_add_g2.safetensors");
}

namespace detail {
template <class S, int... l>
bool same_layers(const Network<S>& a, const Network<S>& b, std::integer_sequence<int, l...>) {
  auto same = [](const auto& x, const auto& y) {
    return std::memcmp(x.weight.data(), y.weight.data(), sizeof x.weight) == 0 &&
           std::memcmp(x.bias.data(), y.bias.data(), sizeof x.bias) == 0;
  };
  return (same(a.template layer<l>(), b.template layer<l>()) && ...);
}
}  // namespace detail

// Every folded weight and bias, max_range, the risk calibration's knots and the loaded flag,
// compared bit for bit.
template <class S>
bool same_network(const Network<S>& a, const Network<S>& b) {
  const auto ra = a.max_range(), rb = b.max_range();
  const auto &ca = a.risk_calibration(), &cb = b.risk_calibration();
  bool same_calibration = ca.knots() == cb.knots();
  for (int j = 0; same_calibration && j < ca.knots(); ++j)
    same_calibration = ca.asked_knot(j) == cb.asked_knot(j) && ca.belief_knot(j) == cb.belief_knot(j);
  return a.loaded() == b.loaded() && std::memcmp(&ra, &rb, sizeof ra) == 0 && same_calibration &&
         detail::same_layers(a, b, std::make_integer_sequence<int, S::layers>{});
}

// A status a caller can act on: not ok, and a non-empty single line.
inline bool clean_error(const Status& s) {
  const char* m = s.message();
  return !s.ok() && m[0] != '\0' && std::strchr(m, '\n') == nullptr && std::strlen(m) < Status::capacity;
}

}  // namespace hallucinate::reliability
