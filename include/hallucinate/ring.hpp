// Ring<Base, Beams>: the network of Base (the same layers and weights) run round a whole 360 degree
// scan of Beams beams as one circle. Every convolution is circular: where Base pads with zeros at the
// window's two ends, the ring reads the beams on the other side of the seam, so there are no window
// borders, no overlap and no blending. Away from a window's borders Base computes the same function
// (a beam's output depends on the 60 beams either side of it for the default shape), so the ring's
// output is what Base gives in the middle of an unbounded window: the unrolled-ring parity test
// checks it against PyTorch run on the ring unrolled into one long window.
#pragma once

#include "spec.hpp"

namespace hallucinate {

namespace spec_check {
template <int ring_beams, int total_stride>
struct ring_beams_must_be_a_multiple_of_the_total_stride {
  static_assert(ring_beams % total_stride == 0,
                "hallucinate spec: a ring's beam count must divide by the product of the encoder strides "
                "(16 for the default shape: 720 beams at 0.5 deg do); <ring_beams, total_stride>");
  static constexpr bool ok = true;
};
}  // namespace spec_check

template <class Base, int Beams>
struct Ring : Base {
  using base = Base;
  static constexpr int beams = Beams;
  static constexpr int trained_beams = Base::trained_beams;  // weights files still state the window N
  static constexpr bool ring = true;

  static constexpr int total_stride() {
    int s = 1;
    for (int l = 0; l < Base::depth; ++l) s *= Base::stride;
    return s;
  }
  static_assert(spec_check::ring_beams_must_be_a_multiple_of_the_total_stride<Beams, total_stride()>::ok, "");

  // Each encoder layer halves the circle (for stride 2), each decoder layer doubles it back.
  static constexpr int length_in(int l) { return l == 0 ? Beams : length_out(l - 1); }
  static constexpr int length_out(int l) {
    return l < Base::depth ? length_in(l) / Base::stride : length_in(l) * Base::stride;
  }
  static constexpr long long multiply_adds() {
    long long total = 0;
    for (int l = 0; l < Base::layers; ++l) {
      const long long positions = l < Base::depth ? length_out(l) : length_in(l);
      total += positions * Base::in_channels(l) * Base::out_channels(l) * Base::kernel;
    }
    return total;
  }
};

// The ring of 720 beams at 0.5 deg (three lasers merged into 360 degrees) for the shipped model.
using DefaultRingSpec = Ring<DefaultSpec, 720>;

}  // namespace hallucinate
