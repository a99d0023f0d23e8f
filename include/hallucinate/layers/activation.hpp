// A layer's input or output, position-major: row t holds the C channels of beam position t.
// Zero margin rows on both sides stand for the convolution's zero padding, so kernels never branch.
#pragma once

#include <array>

namespace hallucinate {

template <class T, int Length, int Channels, int MarginLeft, int MarginRight>
struct Activation {
  static constexpr int length = Length;
  static constexpr int channels = Channels;
  static constexpr int margin_left = MarginLeft;
  static constexpr int margin_right = MarginRight;
  static constexpr int rows = MarginLeft + Length + MarginRight;

  // Value-initialised: the margins are zero and nothing ever writes them.
  std::array<T, static_cast<std::size_t>(rows) * Channels> values{};

  T* row(int t) noexcept { return values.data() + (t + MarginLeft) * Channels; }
  const T* row(int t) const noexcept { return values.data() + (t + MarginLeft) * Channels; }
};

}  // namespace hallucinate
