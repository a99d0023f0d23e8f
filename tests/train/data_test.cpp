// Training data: .npy reading and its errors, the front end's preprocessing (NaN / +inf -> max
// range, scale, clamp, y = min(x, y)), the epoch order, and the augmentations' statistics.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <hallucinate/train/augment.hpp>
#include <hallucinate/train/dataset.hpp>

#include "../support/npy.hpp"

namespace {
using namespace hallucinate;
using test::write_npy;

std::string temp_path(const std::string& name) { return std::string(HALLUCINATE_GOLDEN_DIR) + "/train_data_test_" + name; }

}  // namespace

TEST_CASE("preprocessing is the run-time front end's: NaN and +inf are max range, then scale and clamp") {
  const float inf = INFINITY, nan = NAN;
  // One scan of 8 beams: metres as a sensor reports them.
  const float x[8] = {nan, inf, -inf, 45.f, 15.f, -1.f, 3.f, 30.f};
  const float y[8] = {2.f, nan, 1.f, 20.f, 20.f, 0.f, 1.5f, 60.f};
  write_npy(temp_path("x.npy"), "<f4", "(1, 8)", x, sizeof x);
  write_npy(temp_path("y.npy"), "<f4", "(1, 8)", y, sizeof y);
  train::Dataset<float> d;
  const Status s = train::load_dataset(temp_path("x.npy"), temp_path("y.npy"), 30.0, d);
  REQUIRE_MESSAGE(s.ok(), s.message());
  REQUIRE(d.count == 1);
  REQUIRE(d.beams == 8);
  const float want_x[8] = {1.f, 1.f, 0.f, 1.f, 0.5f, 0.f, 0.1f, 1.f};
  // y = min(x, y) after the same scaling: an unseen obstacle is never farther than the laser says.
  const float want_y[8] = {2.f / 30.f, 1.f, 0.f, 2.f / 3.f, 0.5f, 0.f, 0.05f, 1.f};
  for (int i = 0; i < 8; ++i) {
    CAPTURE(i);
    CHECK(d.x[i] == doctest::Approx(want_x[i]).epsilon(1e-6));
    CHECK(d.y[i] == doctest::Approx(want_y[i]).epsilon(1e-6));
  }
}

TEST_CASE("float64 .npy files are read too") {
  const double x[2] = {6.0, 12.0}, y[2] = {3.0, 30.0};
  write_npy(temp_path("x8.npy"), "<f8", "(2, 1)", x, sizeof x);
  write_npy(temp_path("y8.npy"), "<f8", "(2, 1)", y, sizeof y);
  train::Dataset<float> d;
  REQUIRE(train::load_dataset(temp_path("x8.npy"), temp_path("y8.npy"), 30.0, d).ok());
  CHECK(d.count == 2);
  CHECK(d.x[1] == doctest::Approx(0.4));
  CHECK(d.y[0] == doctest::Approx(0.1));
}

TEST_CASE("bad .npy input is refused with a message naming the file") {
  const float v[4] = {1, 2, 3, 4};
  train::NpyArray a;
  auto refused = [&](const std::string& name, const char* needle) {
    const Status s = train::read_npy(temp_path(name), a);
    CAPTURE(s.message());
    CHECK_FALSE(s.ok());
    CHECK(std::string(s.message()).find(temp_path(name)) != std::string::npos);
    CHECK(std::string(s.message()).find(needle) != std::string::npos);
  };
  write_npy(temp_path("trunc.npy"), "<f4", "(2, 2)", v, sizeof v, 3);
  refused("trunc.npy", "fewer values");
  write_npy(temp_path("int.npy"), "<i4", "(2, 2)", v, sizeof v);
  refused("int.npy", "dtype");
  write_npy(temp_path("flat.npy"), "<f4", "(4,)", v, sizeof v);
  refused("flat.npy", "shape");
  write_npy(temp_path("big.npy"), ">f4", "(2, 2)", v, sizeof v);
  refused("big.npy", "dtype");
  {
    std::FILE* f = std::fopen(temp_path("text.npy").c_str(), "wb");
    std::fputs("0.5 0.7 1.0\n", f);
    std::fclose(f);
  }
  refused("text.npy", "not a .npy");
  refused("missing.npy", "cannot open");

  write_npy(temp_path("x22.npy"), "<f4", "(2, 2)", v, sizeof v);
  write_npy(temp_path("y41.npy"), "<f4", "(4, 1)", v, sizeof v);
  train::Dataset<float> d;
  const Status s = train::load_dataset(temp_path("x22.npy"), temp_path("y41.npy"), 30.0, d);
  CHECK_FALSE(s.ok());
  CHECK(std::string(s.message()).find("not a pair") != std::string::npos);
}

TEST_CASE("each epoch visits every pair once, in an order that depends on seed and epoch") {
  const auto a = train::epoch_order(1000, 5, 1), b = train::epoch_order(1000, 5, 2), c = train::epoch_order(1000, 6, 1);
  CHECK(std::set<int>(a.begin(), a.end()).size() == 1000);
  CHECK(*std::min_element(a.begin(), a.end()) == 0);
  CHECK(*std::max_element(a.begin(), a.end()) == 999);
  CHECK(a != b);
  CHECK(a != c);
  CHECK(a == train::epoch_order(1000, 5, 1));
}

TEST_CASE("augmentation: flips half the pairs, input noise has sigma 0.02 m in scaled units, target untouched") {
  constexpr int beams = 64, pairs = 4000;
  std::vector<float> x(beams), y(beams), xo(beams), yo(beams);
  for (int i = 0; i < beams; ++i) {
    x[i] = 0.2f + 0.01f * i;  // a ramp: mirrored or not is visible
    y[i] = x[i] * 0.5f;
  }
  train::Augmentation aug;  // defaults: flip, 0.02 m, 30 m
  int flipped = 0;
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int p = 0; p < pairs; ++p) {
    train::augment(x.data(), y.data(), beams, aug, 11, 3, p, xo.data(), yo.data());
    const bool mirror = yo[0] == y[beams - 1];
    CHECK((mirror || yo[0] == y[0]));
    flipped += mirror;
    for (int i = 0; i < beams; ++i) {
      const double d = xo[i] - x[mirror ? beams - 1 - i : i];
      sum += d;
      sum2 += d * d;
      ++n;
    }
  }
  const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  CHECK(std::fabs(flipped / double(pairs) - 0.5) < 0.03);  // 4000 fair coins: 0.03 is 3.8 sigma
  CHECK(sigma == doctest::Approx(0.02 / 30.0).epsilon(0.01));
  CHECK(std::fabs(sum / n) < 1e-5);

  aug.noise_metres = 0;
  aug.flip = false;
  train::augment(x.data(), y.data(), beams, aug, 11, 3, 0, xo.data(), yo.data());
  CHECK(xo == x);
  CHECK(yo == y);
}
