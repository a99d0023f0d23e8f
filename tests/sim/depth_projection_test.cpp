// The depth-image ground-truth pipeline (include/hallucinate/groundtruth): hand-made images with
// known answers, status codes, the fusion rule, and agreement with the analytic ground truth.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hallucinate/groundtruth/groundtruth.hpp"
#include "hallucinate_sim/sim.hpp"

namespace gt = hallucinate::groundtruth;
using namespace hallucinate::sim;

namespace {

constexpr float nan_f = std::numeric_limits<float>::quiet_NaN();
constexpr float inf_f = std::numeric_limits<float>::infinity();

gt::DepthCamera flat_camera(std::size_t w, std::size_t h, double height) {
  gt::DepthCamera c;
  c.intrinsics = {100.0, 100.0, 0.5 * w - 0.5, 0.5 * h - 0.5};
  c.mount.height = height;
  return c;
}

gt::ScanGeometry scan128() { return gt::scan_geometry(-63.5 * deg(0.5), deg(0.5), 128); }
std::size_t beams(const gt::ScanGeometry& g) { return static_cast<std::size_t>(g.count); }

// The code of a failed call, and its one-line message (the codes a null buffer and a short output
// share, bad_argument, are told apart by it).
hallucinate::StatusCode code_of(const hallucinate::Status& s) { return s.code(); }
std::string message_of(const hallucinate::Status& s) { return s.message(); }

}  // namespace

TEST_CASE("a wall facing a level camera projects to 2 / cos(bearing), closest column per beam") {
  const std::size_t w = 80, h = 60;
  std::vector<float> img(w * h, 2.0f);  // every pixel 2 m deep: a wall at x = 2
  const auto cam = flat_camera(w, h, 0.8);
  const auto geo = scan128();
  std::vector<float> out(beams(geo));
  std::vector<std::uint32_t> counts(beams(geo));
  REQUIRE(gt::project_depth_to_scan({img.data(), w, h, 0}, cam, geo, {}, out.data(), out.size(), counts.data(),
                                    counts.size()).ok());
  // Hand answer: column u looks along bearing atan(-(u - cx) / fx) and meets the wall at
  // 2 * sqrt(1 + ((u - cx) / fx)^2); each beam keeps its closest column.
  std::vector<double> expect(beams(geo), -1);
  for (std::size_t u = 0; u < w; ++u) {
    const double right = (u - cam.intrinsics.cx) / cam.intrinsics.fx;
    const double b = std::atan(-right);
    const auto i = static_cast<std::size_t>(std::floor((b - geo.angle_min) / geo.angle_increment + 0.5));
    const double r = 2.0 * std::sqrt(1 + right * right);
    if (expect[i] < 0 || r < expect[i]) expect[i] = r;
  }
  std::size_t seen = 0;
  for (std::size_t i = 0; i < beams(geo); ++i) {
    if (expect[i] < 0) {
      CHECK(std::isnan(out[i]));
      CHECK(counts[i] == 0);
    } else {
      CHECK(out[i] == doctest::Approx(expect[i]).epsilon(1e-6));
      CHECK(counts[i] > 0);
      ++seen;
    }
  }
  CHECK(seen > 20);
}

TEST_CASE("points outside [eps, H] and invalid depths are dropped") {
  const std::size_t w = 40, h = 41;
  const auto cam = flat_camera(w, h, 1.0);  // centre row v = 20 is level at 1.0 m
  std::vector<float> img(w * h);
  for (std::size_t v = 0; v < h; ++v)
    for (std::size_t u = 0; u < w; ++u) {
      // Rows above the centre look up: at depth 1 m they see heights 1 + (20 - v) / 100 m.
      // Give the rows above 1.5 m a near depth that would win if kept.
      const double z_at_1m = 1.0 + (20.0 - v) / 100.0;
      img[v * w + u] = z_at_1m > 1.5 ? 0.6f : 1.0f;
    }
  img[20 * w + 20] = 0.0f;    // invalid readings
  img[20 * w + 19] = nan_f;
  img[20 * w + 21] = inf_f;
  const auto geo = scan128();
  std::vector<float> out(beams(geo));
  REQUIRE(gt::project_depth_to_scan({img.data(), w, h, 0}, cam, geo, {0.05, 1.5}, out.data(), out.size()).ok());
  for (float r : out)
    if (!std::isnan(r)) CHECK(r >= 1.0f);  // the 0.6 m points are above H
  // Lower the robot height under the camera: now every point is above H and nothing is kept.
  REQUIRE(gt::project_depth_to_scan({img.data(), w, h, 0}, cam, geo, {0.05, 0.5}, out.data(), out.size()).ok());
  for (float r : out) CHECK(std::isnan(r));
}

TEST_CASE("camera yaw and a 360-degree ring: a camera looking back fills the beams around the seam") {
  const std::size_t w = 40, h = 30;
  std::vector<float> img(w * h, 3.0f);
  auto cam = flat_camera(w, h, 0.8);
  cam.mount.yaw = pi;
  const gt::ScanGeometry ring = gt::scan_geometry(-359.5 * deg(0.5), deg(0.5), 720);
  std::vector<float> out(720);
  REQUIRE(gt::project_depth_to_scan({img.data(), w, h, 0}, cam, ring, {}, out.data(), out.size()).ok());
  CHECK(std::isfinite(out[0]));
  CHECK(std::isfinite(out[719]));
  CHECK(out[0] == doctest::Approx(3.0).epsilon(0.01));
  CHECK(std::isnan(out[360]));  // straight ahead: not in the camera's view
}

TEST_CASE("status codes instead of exceptions") {
  std::vector<float> img(4, 1.0f), out(128);
  const auto cam = flat_camera(2, 2, 1.0);
  const auto geo = scan128();
  using hallucinate::StatusCode;
  const auto null_buffer = gt::project_depth_to_scan({nullptr, 2, 2, 0}, cam, geo, {}, out.data(), 128);
  CHECK(code_of(null_buffer) == StatusCode::bad_argument);
  CHECK(message_of(null_buffer) == "null buffer pointer");
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 0, 2, 0}, cam, geo, {}, out.data(), 128)) ==
        StatusCode::bad_image_size);
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 2, 2, 1}, cam, geo, {}, out.data(), 128)) ==
        StatusCode::bad_image_size);
  auto bad = cam;
  bad.intrinsics.fx = 0;
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 2, 2, 0}, bad, geo, {}, out.data(), 128)) ==
        StatusCode::bad_intrinsics);
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 2, 2, 0}, cam, gt::scan_geometry(0, 0, 128), {}, out.data(),
                                          128)) == StatusCode::bad_scan_geometry);
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 2, 2, 0}, cam, gt::scan_geometry(0, deg(1), 400), {},
                                          out.data(), 128)) == StatusCode::bad_scan_geometry);
  CHECK(code_of(gt::project_depth_to_scan({img.data(), 2, 2, 0}, cam, geo, {1.0, 0.5}, out.data(), 128)) ==
        StatusCode::bad_height_band);
  const auto short_output = gt::project_depth_to_scan({img.data(), 2, 2, 0}, cam, geo, {}, out.data(), 127);
  CHECK(code_of(short_output) == StatusCode::bad_argument);
  CHECK(message_of(short_output) == "output buffer smaller than the beam count");
  std::vector<float> laser(127);
  CHECK(code_of(gt::ground_truth_from_depth({img.data(), 2, 2, 0}, cam, geo, {}, laser.data(), 127, out.data(), 128,
                                            out.data(), 128)) == StatusCode::bad_scan_geometry);
}

TEST_CASE("fusion is min(laser, camera), with the special values of a real scan") {
  CHECK(gt::fuse_beam(2.0f, 1.0f) == 1.0f);
  CHECK(gt::fuse_beam(1.0f, 2.0f) == 1.0f);
  CHECK(gt::fuse_beam(nan_f, 1.5f) == 1.5f);    // dropout: the camera's point
  CHECK(gt::fuse_beam(inf_f, 1.5f) == 1.5f);    // no laser return: the camera's point
  CHECK(gt::fuse_beam(2.0f, nan_f) == 2.0f);    // no camera point: the laser as it is
  CHECK(std::isinf(gt::fuse_beam(inf_f, nan_f)));
  CHECK(std::isnan(gt::fuse_beam(nan_f, nan_f)));
  CHECK(gt::fuse_beam(-inf_f, 1.0f) == -inf_f);  // too close stays too close
}

namespace {

// Hand geometry of the comparison scene: a wall face at x = 3, a table top over
// x in [1.5, 2.3], |y| <= 0.5 (legs inside it), and a box pillar 0.3 x 0.3 centred at (2.0, -0.9).
double hand_truth(double th) {
  const double c = std::cos(th), s = std::sin(th);
  double best = 3.0 / c;
  auto rect = [&](double xa, double xb, double ya, double yb) {
    // Entry through the near x face, or through a y face when the ray comes in from the side.
    const double tx = xa / c, yx = tx * s;
    if (yx >= ya && yx <= yb) return tx;
    const double yface = s > 0 ? ya : yb;
    if (s == 0) return inf;
    const double ty = yface / s, xy = ty * c;
    if (ty > 0 && xy >= xa && xy <= xb) return ty;
    return inf;
  };
  best = std::min(best, rect(1.5, 2.3, -0.5, 0.5));
  best = std::min(best, rect(1.85, 2.15, -1.05, -0.75));
  return best;
}

// Inverse of the standard normal upper tail (bisection): P(Z > t) = p.
double upper_quantile(double p) {
  double lo = 0, hi = 40;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

TEST_CASE("depth-camera pipeline agrees with the analytic ground truth within camera noise") {
  Scene s;
  s.begin_object(Family::wall, "test", {3, 0, 0});
  s.add(Footprint::box({3.1, 0}, 0, 0.1, 6), 0, 2.6);
  TableSize t;
  t.length = 0.8;
  t.width = 1.0;
  t.top_height = 0.75;
  add_table(s, {1.9, 0, 0}, t, "test");
  s.begin_object(Family::pillar, "test", {2.0, -0.9, 0});
  s.add(Footprint::box({2.0, -0.9}, 0, 0.15, 0.15), 0, 2.6);

  DepthCameraSpec cam;  // Xtion-like: 58 x 45 deg, 0.5..4 m, 1.0 m high, 15 deg down
  cam.width = 640;
  cam.height = 480;
  const auto model = cam.model();
  const auto& k = model.intrinsics;
  const LaserSpec laser = LaserSpec::s300(128);
  const gt::ScanGeometry geo = gt::scan_geometry(laser.angle_min(), laser.angle_increment, laser.beams);

  // Geometry of the camera needed for the tolerance, from its model by hand:
  // horizontal reach of a pixel ray per metre of depth (range = depth * reach), and the
  // narrowest bearing the image edge columns reach over all rows (beams inside are in view).
  double reach_min = inf, reach_max = 0, edge = inf;
  for (std::size_t v = 0; v < cam.height; ++v)
    for (std::size_t u : {std::size_t{0}, cam.width / 2, cam.width - 1}) {
      const double right = (u - k.cx) / k.fx, down = (v - k.cy) / k.fy;
      const double fwd = std::cos(cam.pitch) - down * std::sin(cam.pitch);
      const double reach = std::hypot(fwd, right);
      reach_min = std::min(reach_min, reach);
      reach_max = std::max(reach_max, reach);
      if (u == 0) edge = std::min(edge, std::atan2(std::abs(right), fwd));
    }
  const double pixel = std::atan(1.0 / k.fx) * 1.5;  // bearing step between neighbouring pixels, with slack for pitch

  for (bool noisy : {false, true}) {
    CAPTURE(noisy);
    std::vector<float> img;
    Rng rng(42);
    render_depth(s, cam, {0, 0, 0}, noisy ? &rng : nullptr, img);
    std::vector<float> yc(laser.beams);
    std::vector<std::uint32_t> counts(laser.beams);
    REQUIRE(gt::project_depth_to_scan({img.data(), cam.width, cam.height, 0}, model, geo, {0.05, 1.5}, yc.data(),
                                      yc.size(), counts.data(), counts.size()).ok());
    std::size_t in_view = 0, agree = 0;
    for (std::size_t i = 0; i < laser.beams; ++i) {
      const double th = laser.angle(i), half = 0.5 * laser.angle_increment;
      if (std::abs(th) + half > edge) continue;
      ++in_view;
      // The closest point in the beam lies between the truth's minimum over the whole bin and its
      // minimum over the bin shrunk by one pixel step (a pixel lands there for sure).
      double lo = inf, hi = inf;
      for (int j = 0; j <= 400; ++j) {
        const double a = th - half + 2 * half * j / 400.0;
        const double r = hand_truth(a);
        lo = std::min(lo, r);
        if (std::abs(a - th) <= half - pixel) hi = std::min(hi, r);
      }
      double below = 1e-4, above = 1e-4;  // float rounding of the image
      if (noisy) {
        // Range noise = depth noise * reach. The minimum of n noisy points sits up to t(n) sigma
        // low, where P(min < -t sigma) = 0.1 %; one point sits above by at most 3.3 sigma (0.1 %).
        const double n = std::max<double>(counts[i], 1);
        const double t_n = upper_quantile(1 - std::pow(0.999, 1.0 / n));
        const double sigma_hi = cam.sigma(hi / reach_min) * reach_max;
        below += t_n * sigma_hi;
        above += 3.3 * sigma_hi;
      }
      const bool ok = yc[i] >= lo - below && yc[i] <= hi + above;
      if (!ok) MESSAGE("beam " << i << " th " << th << " camera " << yc[i] << " truth [" << lo << ", " << hi << "]");
      agree += ok;
    }
    CHECK(in_view > 100);
    CHECK(agree >= 0.99 * in_view);
  }
}

TEST_CASE("fused ground truth equals min(laser, camera) beam by beam on a simulated scan") {
  Scene s;
  s.begin_object(Family::wall, "test", {3, 0, 0});
  s.add(Footprint::box({3.1, 0}, 0, 0.1, 6), 0, 2.6);
  TableSize t;
  add_table(s, {2.0, 0, pi / 2}, t, "test");
  DepthCameraSpec cam;
  const LaserSpec laser = LaserSpec::s300(128).noiseless();
  PairSimulator sim(s, laser, TruthSpec{}, &cam);
  Rng rng(5);
  const ScanPair p = sim.simulate({0, 0, 0}, rng);
  // Straight ahead: the laser passes between the legs to the wall at x = 3; the table (turned
  // so its 1.2 m side faces the robot, 0.8 m deep) has its near edge at x = 2 - 0.4 = 1.6.
  // The camera's closest point may sit a few noise sigmas (sigma(1.6 m) ~ 4 mm) low.
  const std::size_t mid = 64;
  const double c = std::cos(laser.angle(mid));
  CHECK(p.x[mid] == doctest::Approx(3.0 / c).epsilon(1e-6));
  CHECK(p.y[mid] >= 1.6 / c - 0.03);
  CHECK(p.y[mid] <= 1.6 / c + 0.005);
  for (std::size_t i = 0; i < laser.beams; ++i)
    if (std::isfinite(p.x[i])) CHECK(p.y[i] <= p.x[i]);
}
