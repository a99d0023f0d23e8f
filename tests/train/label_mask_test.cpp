// Label masks (train/dataset.hpp): a beam without ground truth (the depth camera that labelled the
// recording never saw it) must teach nothing and count in no figure. The gradient arithmetic is checked
// against PyTorch's masked mean in train_head_parity_test; here: the file's errors, and that whatever
// an unlabelled beam's target says changes no trained bit and no score, while without the mask it does.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <hallucinate/train/trainer.hpp>

#include "../support/npy.hpp"

namespace {
using namespace hallucinate;
using Net = AuthorsSpec<Skip::add, std::ratio<2>, float>;

std::string temp_path(const std::string& name) { return std::string(HALLUCINATE_GOLDEN_DIR) + "/label_mask_test_" + name; }

void write_npy(const std::string& path, const std::vector<float>& v, std::size_t rows, std::size_t cols) {
  test::write_npy(path, "<f4", "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")", v.data(), v.size() * sizeof(float));
}

constexpr int pairs = 64, beams = Net::beams;

// Rooms in metres: walls at a few distances; the truth shortens some beams (hidden obstacles).
struct Recording {
  std::vector<float> x, y, mask;
};
Recording recording() {
  Recording r;
  train::Random rng(7);
  for (int p = 0; p < pairs; ++p) {
    const double wall = 1.0 + 6.0 * rng.uniform();
    const int first = static_cast<int>(rng.below(beams / 2)), width = beams / 3;  // the camera's view
    for (int b = 0; b < beams; ++b) {
      const float x = static_cast<float>(wall + 0.3 * std::sin(0.1 * b + p));
      r.x.push_back(x);
      r.y.push_back(b % 7 < 3 ? static_cast<float>(0.6 * x) : x);
      r.mask.push_back(b >= first && b < first + width ? 1.f : 0.f);
    }
  }
  return r;
}

train::Dataset<float> load(const Recording& r, const std::string& tag, bool with_mask) {
  write_npy(temp_path(tag + "_x.npy"), r.x, pairs, beams);
  write_npy(temp_path(tag + "_y.npy"), r.y, pairs, beams);
  write_npy(temp_path(tag + "_mask.npy"), r.mask, pairs, beams);
  train::Dataset<float> d;
  Status s = train::load_dataset(temp_path(tag + "_x.npy"), temp_path(tag + "_y.npy"), 30.0, d);
  if (s && with_mask) s = train::apply_label_mask(temp_path(tag + "_mask.npy"), d);
  REQUIRE_MESSAGE(s.ok(), s.message());
  return d;
}

// Two epochs from the same start; the parameters afterwards.
std::vector<float> trained(const train::Dataset<float>& d) {
  train::Parameters<Net> p;
  train::init_like_pytorch(p, 3);
  train::TrainOptions o;
  o.threads = 2;
  o.seed = 5;
  train::Trainer<Net> t(p, o);
  for (int e = 1; e <= 2; ++e) REQUIRE(std::isfinite(t.epoch(d, e)));
  return p.values;
}
}  // namespace

TEST_CASE("a label mask marks the beams it zeroes; a wrong shape or value is a one-line error") {
  const Recording r = recording();
  const auto d = load(r, "marks", true);
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    CHECK(std::isnan(d.y[i]) == (r.mask[i] == 0.f));
    labelled += r.mask[i] == 1.f;
  }
  CHECK(train::labelled_beams(d) == labelled);
  CHECK(labelled > 0);
  CHECK(labelled < d.y.size());

  auto bad = load(r, "bad", false);
  write_npy(temp_path("short_mask.npy"), std::vector<float>(static_cast<std::size_t>(beams), 1.f), 1, beams);
  Status s = train::apply_label_mask(temp_path("short_mask.npy"), bad);
  CHECK(s.code() == StatusCode::shape_mismatch);
  CHECK(std::string(s.message()).find("1 x 126") != std::string::npos);
  std::vector<float> two(static_cast<std::size_t>(pairs) * beams, 1.f);
  two[beams + 4] = 0.5f;
  write_npy(temp_path("half_mask.npy"), two, pairs, beams);
  s = train::apply_label_mask(temp_path("half_mask.npy"), bad);
  CHECK(s.code() == StatusCode::shape_mismatch);
  CHECK(std::string(s.message()).find("scan 1, beam 4") != std::string::npos);
  CHECK(train::labelled_beams(bad) == bad.y.size());  // a refused mask changes nothing
}

TEST_CASE("what an unlabelled beam's target says changes no trained bit; without the mask it does") {
  Recording a = recording(), b = a;
  for (std::size_t i = 0; i < b.y.size(); ++i)
    if (b.mask[i] == 0.f) b.y[i] = 0.35f;  // a phantom obstacle right by the robot, on every unlabelled beam
  const auto with_a = trained(load(a, "a", true)), with_b = trained(load(b, "b", true));
  CHECK(with_a == with_b);
  const auto plain_a = trained(load(a, "a", false)), plain_b = trained(load(b, "b", false));
  CHECK(plain_a != plain_b);
  CHECK(with_a != plain_a);  // the mask did take beams out
}

TEST_CASE("scores count labelled beams only; a split without one scores NaN") {
  Recording a = recording(), b = a;
  for (std::size_t i = 0; i < b.y.size(); ++i)
    if (b.mask[i] == 0.f) b.y[i] = 0.35f;
  auto net = std::make_unique<Network<Net>>();
  train::Parameters<Net> p;
  train::init_like_pytorch(p, 3);
  train::TrainOptions o;
  train::Trainer<Net> t(p, o);
  REQUIRE(t.deployed(*net, 30.0).ok());
  const auto sa = train::evaluate(*net, load(a, "ea", true)), sb = train::evaluate(*net, load(b, "eb", true));
  CHECK(sa.rmsle == sb.rmsle);
  CHECK(sa.baseline == sb.baseline);
  const auto pa = train::evaluate(*net, load(a, "ea", false)), pb = train::evaluate(*net, load(b, "eb", false));
  CHECK(pa.rmsle != pb.rmsle);
  Recording none = a;
  for (float& m : none.mask) m = 0.f;
  const auto sn = train::evaluate(*net, load(none, "none", true));
  CHECK(std::isnan(sn.rmsle));
  CHECK(std::isnan(sn.baseline));
}
