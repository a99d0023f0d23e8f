// Ray / footprint intersections against hand-computed distances.
#include <doctest/doctest.h>

#include "hallucinate_sim/geometry.hpp"

using namespace hallucinate::sim;

TEST_CASE("a ray along +x enters an axis-aligned box at its near face") {
  const Footprint box = Footprint::box({5, 0}, 0, 1, 2);  // x in [4, 6], y in [-2, 2]
  CHECK(ray_hit(box, {0, 0}, {1, 0}) == doctest::Approx(4.0));
  CHECK(ray_hit(box, {0, 1.5}, {1, 0}) == doctest::Approx(4.0));
  CHECK(ray_hit(box, {0, 2.5}, {1, 0}) == inf);   // passes beside it
  CHECK(ray_hit(box, {0, 0}, {-1, 0}) == inf);    // points away
  // A 45-degree ray from (0,-3) meets the face x = 4 at y = 1: distance 4 * sqrt(2).
  const double s = std::sqrt(0.5);
  CHECK(ray_hit(box, {0, -3}, {s, s}) == doctest::Approx(4 * std::sqrt(2.0)));
}

TEST_CASE("a rotated box is hit at its corner-free face") {
  // Square of half size 1 turned 45 degrees at (5, 0): its nearest corner is at x = 5 - sqrt(2).
  const Footprint d = Footprint::box({5, 0}, pi / 4, 1, 1);
  CHECK(ray_hit(d, {0, 0}, {1, 0}) == doctest::Approx(5 - std::sqrt(2.0)));
}

TEST_CASE("a circle is hit at centre distance minus radius, and off-centre by Pythagoras") {
  const Footprint c = Footprint::circle({3, 0}, 0.5);
  CHECK(ray_hit(c, {0, 0}, {1, 0}) == doctest::Approx(2.5));
  // Ray along y = 0.3: chord half length sqrt(0.25 - 0.09) = 0.4, entry at x = 3 - 0.4.
  CHECK(ray_hit(c, {0, 0.3}, {1, 0}) == doctest::Approx(2.6));
  CHECK(ray_hit(c, {0, 0.6}, {1, 0}) == inf);
}

TEST_CASE("distance from a point to footprints") {
  const Footprint box = Footprint::box({0, 0}, 0, 1, 1);
  CHECK(distance_to(box, {0.5, 0.5}) == 0);
  CHECK(distance_to(box, {3, 0}) == doctest::Approx(2));
  CHECK(distance_to(box, {4, 5}) == doctest::Approx(5));  // from corner (1,1): 3-4-5
  CHECK(distance_to(Footprint::circle({0, 0}, 1), {0, 3}) == doctest::Approx(2));
}

TEST_CASE("oriented boxes overlap only when they touch") {
  const Obb a{{0, 0}, 0, 1, 1};
  CHECK(overlaps(a, Obb{{1.9, 0}, 0, 1, 1}));
  CHECK_FALSE(overlaps(a, Obb{{2.1, 0}, 0, 1, 1}));
  // Turned 45 degrees its corner reaches sqrt(2): at x = 2.3 it clears a's face at x = 1.
  CHECK_FALSE(overlaps(a, Obb{{2.5, 0}, pi / 4, 1, 1}));
  CHECK(overlaps(a, Obb{{2.3, 0}, pi / 4, 1, 1}));
}
