// Fine-tuning labels from a recording (tools/train/labels.hpp, hallucinate-label): which beams the
// camera labels, what the drive's map adds, and the windows cut from a labelled scan.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <vector>

#include "../../tools/train/labels.hpp"
#include "hallucinate_sim/camera.hpp"
#include "hallucinate_sim/laser.hpp"


using namespace hallucinate::sim;

namespace {

RecordingInfo recording_of(const DepthCameraSpec& cam, std::size_t beams = 541) {
  const LaserSpec laser = LaserSpec::s300(beams);
  RecordingInfo r;
  r.frames = 1;
  r.rate = 2;
  r.laser_angle_min = laser.angle_min();
  r.laser_angle_increment = laser.angle_increment;
  r.laser_beams = beams;
  r.depth_width = cam.width;
  r.depth_height = cam.height;
  r.camera = cam.model();
  return r;
}

// A scene with one table top and no legs: nothing at the laser's height, so only a camera sees it.
Scene table_top_scene() {
  Scene s;
  Part top;
  top.footprint = Footprint::box({2.25, 0.0}, 0.0, 0.25, 0.5);  // x 2.0 .. 2.5, y -0.5 .. 0.5
  top.z_min = 0.6;
  top.z_max = 0.75;
  s.parts.push_back(top);
  return s;
}

}  // namespace

TEST_CASE("the camera labels the beams its image's middle row covers, whole beams only") {
  // Independently of camera_view's formula: render a room all round the robot, keep the image row
  // through the principal point, and project it (depth_projection.hpp) onto the scan.
  Scene room;
  for (const auto& [centre, hx, hy] : {std::tuple<Vec2, double, double>{{3.0, 0.0}, 0.05, 3.0}, {{-3.0, 0.0}, 0.05, 3.0},
                                       {{0.0, 3.0}, 3.0, 0.05}, {{0.0, -3.0}, 3.0, 0.05}}) {
    Part wall;
    wall.footprint = Footprint::box(centre, 0.0, hx, hy);
    wall.z_min = 0.0;
    wall.z_max = 3.0;
    room.parts.push_back(wall);
  }
  for (double pitch : {0.0, deg(15)}) {
    CAPTURE(pitch);
    DepthCameraSpec cam;
    cam.width = 160;
    cam.height = 121;  // an odd height: one row runs through the principal point
    cam.pitch = pitch;
    const RecordingInfo r = recording_of(cam);
    std::vector<float> image;
    render_depth(room, cam, {0, 0, 0}, nullptr, image);
    const std::size_t middle = cam.height / 2;
    for (std::size_t v = 0; v < cam.height; ++v)
      if (v != middle)
        for (std::size_t u = 0; u < cam.width; ++u) image[v * cam.width + u] = NAN;
    std::vector<float> ranges(r.laser_beams);
    std::vector<std::uint32_t> points(r.laser_beams);
    const auto geometry = hallucinate::groundtruth::scan_geometry(r.laser_angle_min, r.laser_angle_increment, r.laser_beams);
    const hallucinate::groundtruth::HeightBand everything{-10.0, 10.0};
    REQUIRE(hallucinate::groundtruth::project_depth_to_scan({image.data(), cam.width, cam.height, 0}, r.camera, geometry,
                                                            everything, ranges.data(), ranges.size(), points.data(), points.size()));
    const auto view = hallucinate::labels::camera_view(r);
    int labelled = 0, seen_only = 0;
    for (std::size_t i = 0; i < r.laser_beams; ++i) {
      CAPTURE(i);
      if (view[i]) CHECK(points[i] > 0);  // a labelled beam is one the row's pixels fall in
      labelled += view[i];
      seen_only += points[i] > 0 && !view[i];
    }
    // Beyond them, at most the two beams the image's edge columns cut through.
    CHECK(seen_only <= 2);
    CHECK(labelled >= 114);  // 58 degrees of 0.5 degree beams (a little more when pitched)
    CHECK(labelled <= 126);
  }
}

TEST_CASE("the drive's map labels a table top the camera saw earlier, once the robot has turned away") {
  const Scene scene = table_top_scene();
  DepthCameraSpec cam;
  cam.width = 160;
  cam.height = 120;
  const RecordingInfo r = recording_of(cam);
  const hallucinate::groundtruth::HeightBand band;
  std::vector<float> image;
  // Frame 0: at the origin facing the table 2 m ahead. Frame 1: at (1.6, 0) facing +y, the table on
  // its right, 0.4 m away, outside the camera's view.
  const Pose2D at0{0, 0, 0}, at1{1.6, 0, pi / 2};
  hallucinate::labels::DriveMap map(0.025, 0.1);
  map.min_points = 3;
  render_depth(scene, cam, at0, nullptr, image);
  map.add(0, {image.data(), cam.width, cam.height, 0}, r.camera, {at0.x, at0.y, at0.yaw}, band);
  render_depth(scene, cam, at1, nullptr, image);
  map.add(1, {image.data(), cam.width, cam.height, 0}, r.camera, {at1.x, at1.y, at1.yaw}, band);
  CHECK(map.obstacle_cells() > 0);

  std::vector<float> near(r.laser_beams);
  const hallucinate::labels::DriveMap::Pose p1{at1.x, at1.y, at1.yaw};
  map.nearest(1, 1, p1, r.laser_angle_min, r.laser_angle_increment, r.laser_beams, 8.0, near.data());
  // The beam pointing at world +x (laser bearing -90 degrees) meets the table's edge 0.4 m away.
  const auto right = static_cast<std::size_t>(std::lround((-pi / 2 - r.laser_angle_min) / r.laser_angle_increment));
  CHECK(near[right] == doctest::Approx(0.4).epsilon(0.05));
  // And the floor on the way there was seen from frame 0: the beam is labelled, not only guessed.
  CHECK(map.seen_along(1, 1, p1, -pi / 2, 0.3, 0.35));
  // Straight ahead of frame 1 (world +y) there is nothing.
  const auto ahead = static_cast<std::size_t>(std::lround(-r.laser_angle_min / r.laser_angle_increment));
  CHECK(std::isinf(near[ahead]));
  // What frame 0 saw is not used for frame 1 when the window does not reach back to it.
  map.nearest(1, 0, p1, r.laser_angle_min, r.laser_angle_increment, r.laser_beams, 8.0, near.data());
  CHECK(std::isinf(near[right]));
  CHECK_FALSE(map.seen_along(1, 0, p1, -pi / 2, 0.3, 0.35));
}

TEST_CASE("windows: every stride, the scan's far end too, only those with enough labelled beams") {
  const int beams = 541;
  std::vector<float> laser(beams), y(beams), mask(beams, 0.f);
  for (int i = 0; i < beams; ++i) laser[i] = y[i] = 1.0f + 0.01f * float(i);
  for (int i = 100; i < 220; ++i) mask[i] = 1.f;
  hallucinate::labels::Options o;
  hallucinate::labels::Pairs p;
  hallucinate::labels::add_windows(laser.data(), y.data(), mask.data(), beams, o, p);
  // Starts 0, 8, ..., 408 and 415; a window keeps >= 16 of beams 100..219 when it starts at 0..200.
  CHECK(p.count == 26);
  REQUIRE(p.beams == 126);
  for (std::size_t k = 0; k < p.count; ++k) {
    CAPTURE(k);
    CHECK(p.x[k * 126] == laser[8 * k]);
    CHECK(p.y[k * 126 + 125] == y[8 * k + 125]);
    int labelled = 0;
    for (int i = 0; i < 126; ++i) labelled += p.mask[k * 126 + std::size_t(i)] == 1.f;
    CHECK(labelled >= 16);
  }
  o.min_labelled = 121;  // only windows holding all 120 labelled beams and one more cannot exist
  hallucinate::labels::Pairs none;
  hallucinate::labels::add_windows(laser.data(), y.data(), mask.data(), beams, o, none);
  CHECK(none.count == 0);
}

TEST_CASE("the drive's laser returns: a surface returned from in two other frames bounds a beam that went through it") {
  namespace labels = hallucinate::labels;
  const LaserSpec laser = LaserSpec::s300(541);
  const std::size_t ahead = static_cast<std::size_t>(std::lround(-laser.angle_min() / laser.angle_increment));
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  // Glass 2 m ahead of the robot, a wall at 5 m behind it: the laser returns from the glass now and
  // then (frames 0 and 2 here) and otherwise from the wall.
  auto scan = [&](bool glass_return) {
    std::vector<float> r(541, 5.0f);
    if (glass_return) r[ahead] = 2.0f;
    return r;
  };
  const labels::DriveMap::Pose p{0, 0, 0};
  labels::DriveMap map(0.025, 0.1);
  for (std::uint32_t f = 0; f < 6; ++f) {
    const std::vector<float> r = scan(f == 0 || f == 2);
    map.add_scan(f, p, laser.angle_min(), laser.angle_increment, r.data(), r.size(), 8.0);
  }
  std::vector<float> surface(541), stray(541);
  auto query = [&](std::uint32_t frame, std::uint32_t window, std::uint32_t min_frames, std::vector<float>& out) {
    map.nearest_return(frame, window, min_frames, p, laser.angle_min(), laser.angle_increment, 541, 8.0, out.data());
  };
  // Frame 1: both returns within 2 frames of it.
  query(1, 2, 2, surface);
  CHECK(surface[ahead] == doctest::Approx(2.0).epsilon(1e-6));
  CHECK(labels::label_with_returns(5.0f, 5.0f, surface[ahead]) == doctest::Approx(2.0));
  // Frame 2: its own return is left out, so only frame 0's counts: not two frames.
  query(2, 2, 2, surface);
  CHECK(surface[ahead] == doctest::Approx(5.0).epsilon(1e-3));
  // Frame 4: only frame 2's return lies within 2 frames: no surface of two frames (the wall behind
  // is one), but a stray return, which leaves the beam out rather than labelling its way free.
  query(4, 2, 2, surface);
  query(4, 2, 1, stray);
  CHECK(surface[ahead] == doctest::Approx(5.0).epsilon(1e-3));
  CHECK(stray[ahead] == doctest::Approx(2.0).epsilon(1e-6));
  CHECK(labels::label_with_returns(5.0f, 5.0f, surface[ahead]) == 5.0f);
  CHECK(labels::doubted_by_returns(5.0f, 5.0f, stray[ahead]));
  CHECK_FALSE(labels::doubted_by_returns(2.0f, 5.0f, stray[ahead]));   // the label reaches it
  CHECK_FALSE(labels::doubted_by_returns(2.04f, 5.0f, stray[ahead]));  // within 5 cm of it
  CHECK(labels::doubted_by_returns(2.1f, 5.0f, stray[ahead]));
  // The window's far end is inside it: frame 0 sees frame 2 with a window of 2, not of 1.
  query(0, 2, 1, stray);
  CHECK(stray[ahead] == doctest::Approx(2.0).epsilon(1e-6));
  query(0, 1, 1, stray);
  CHECK(stray[ahead] == doctest::Approx(5.0).epsilon(1e-3));
  // One pass gives both: the two-frame surface and the stray return, as the two calls above.
  std::vector<float> both_surface(541), both_stray(541);
  map.nearest_return(4, 2, 2, p, laser.angle_min(), laser.angle_increment, 541, 8.0, both_surface.data(), both_stray.data());
  query(4, 2, 1, stray);
  CHECK(both_surface == surface);
  CHECK(both_stray == stray);
  // Frame 5: neither glass return is within 2 frames of it.
  query(5, 2, 1, stray);
  CHECK(stray[ahead] == doctest::Approx(5.0).epsilon(1e-3));
  // The wall's own cells, on the beam's own return, neither pull the label in nor doubt it.
  const std::size_t beside = ahead + 40;
  CHECK(stray[beside] == doctest::Approx(5.0).epsilon(1e-3));
  CHECK(labels::label_with_returns(5.0f, 5.0f, stray[beside]) == 5.0f);
  CHECK_FALSE(labels::doubted_by_returns(5.0f, 5.0f, stray[beside]));
  // Nor a surface less than 0.3 m before the return (a neighbouring cell of a wall met at a grazing
  // angle); one more than 0.3 m before it bounds the label.
  CHECK(labels::label_with_returns(5.0f, 5.0f, 4.8f) == 5.0f);
  CHECK_FALSE(labels::doubted_by_returns(5.0f, 5.0f, 4.8f));
  CHECK(labels::label_with_returns(5.0f, 5.0f, 4.65f) == 4.65f);
  CHECK(labels::doubted_by_returns(5.0f, 5.0f, 4.65f));
  // A beam with no return (+inf) or a dropout (NaN) went past the surface; a "too close" (-inf) did not.
  CHECK(labels::label_with_returns(inf, inf, 2.0f) == 2.0f);
  CHECK(labels::label_with_returns(5.0f, inf, 2.0f) == 2.0f);
  CHECK(labels::label_with_returns(nan, nan, 2.0f) == 2.0f);
  CHECK(labels::label_with_returns(5.0f, -inf, 2.0f) == 5.0f);
  CHECK(labels::doubted_by_returns(inf, inf, 2.0f));
  CHECK(labels::doubted_by_returns(nan, nan, 2.0f));
  CHECK_FALSE(labels::doubted_by_returns(5.0f, -inf, 2.0f));

  // Two returns in one cell from one frame are one frame's: no surface.
  labels::DriveMap once(0.025, 0.1);
  std::vector<float> two(541, inf);
  two[ahead] = two[ahead + 1] = 1.0125f;  // both in the cell x 1.000 .. 1.025, y 0 .. 0.025
  once.add_scan(0, p, laser.angle_min(), laser.angle_increment, two.data(), two.size(), 8.0);
  once.nearest_return(1, 2, 2, p, laser.angle_min(), laser.angle_increment, 541, 8.0, surface.data());
  CHECK(std::isinf(surface[ahead]));
  once.nearest_return(1, 2, 1, p, laser.angle_min(), laser.angle_increment, 541, 8.0, surface.data());
  CHECK(surface[ahead] == doctest::Approx(1.0125).epsilon(1e-4));

  // A cell covers the beams within its width: a table leg's 2.5 cm cell 1 m ahead spans 1.4 degrees,
  // the leg's beam and one on either side, not two.
  labels::DriveMap leg(0.025, 0.1);
  std::vector<float> r(541, 5.0f);
  r[ahead] = 1.0f;
  for (std::uint32_t f = 0; f < 3; ++f) leg.add_scan(f, p, laser.angle_min(), laser.angle_increment, r.data(), r.size(), 8.0);
  leg.nearest_return(3, 3, 2, p, laser.angle_min(), laser.angle_increment, 541, 8.0, surface.data());
  CHECK(surface[ahead] == doctest::Approx(1.0).epsilon(1e-4));
  CHECK(surface[ahead - 1] == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(surface[ahead + 1] == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(surface[ahead - 2] == doctest::Approx(5.0).epsilon(1e-3));
  CHECK(surface[ahead + 2] == doctest::Approx(5.0).epsilon(1e-3));

  // Returns beyond the map's reach are not kept.
  labels::DriveMap near_only(0.025, 0.1);
  const std::vector<float> g = scan(true);
  for (std::uint32_t f = 0; f < 2; ++f) near_only.add_scan(f, p, laser.angle_min(), laser.angle_increment, g.data(), g.size(), 4.0);
  near_only.nearest_return(2, 2, 1, p, laser.angle_min(), laser.angle_increment, 541, 8.0, stray.data());
  CHECK(stray[ahead] == doctest::Approx(2.0).epsilon(1e-6));
  CHECK(std::isinf(stray[beside]));
}
