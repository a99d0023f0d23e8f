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

// The same spec over a circle: the boundary is circular, so the layer table's lengths are the ring's
// (each encoder layer divides the circle by the stride, each decoder layer multiplies it back).
template <class Base, int Beams>
struct Ring : Base::template with_boundary<Beams, Boundary::circular> {
  static_assert(!Base::ring, "hallucinate: Ring's Base is a window spec, not a ring");
  using base = Base;
  static_assert(spec_check::ring_beams_must_be_a_multiple_of_the_total_stride<Beams, Base::total_stride()>::ok, "");
};

// The ring of 720 beams at 0.5 deg (three lasers merged into 360 degrees) for the shipped model.
using DefaultRingSpec = Ring<DefaultSpec, 720>;

}  // namespace hallucinate
