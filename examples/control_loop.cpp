// A robot's fixed-rate control loop (25 Hz, the S300's scan rate) with the network on board: every
// cycle it hallucinates the S300's 541-beam scan (scan::Hallucinator: windows, blending, fusion),
// remembers the obstacles of the last second in the odometry frame, and stops before anything within
// its stopping distance. The world is
// the simulator's "table across a corridor": the laser sees only the table's legs, which stand outside
// the robot's path, so on the raw laser alone the robot would drive into the table top.
//
//   control_loop [WEIGHTS] [--cycles N] [--seed N] [--no-sleep] [--oracle | --laser-only]
// --oracle replaces the network's output by the simulator's ground truth: what a perfect model would
// let the robot do (a check of the loop itself, independent of any weights); --laser-only ignores the
// network, to show that the raw laser alone drives the robot into the table.
// Exit status: 0 stopped clear of the table (or ran out of cycles without touching it), 1 touched it,
// 2 bad arguments or weights.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <array>
#include <thread>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>
#include <hallucinate_sim/sim.hpp>

#ifndef HALLUCINATE_EXAMPLE_WEIGHTS
#define HALLUCINATE_EXAMPLE_WEIGHTS "weights/point.safetensors"
#endif

namespace {

namespace scan = hallucinate::scan;
using Net = hallucinate::Network<hallucinate::DefaultSpec>;
constexpr int beams = 541;  // SICK S300: 270 degrees at 0.5 degrees
using Front = scan::Hallucinator<hallucinate::DefaultSpec, beams, 1>;

constexpr double rate_hz = 25.0;          // SICK S300: one scan every 40 ms
constexpr double speed = 0.5;             // [m/s] cruise speed
constexpr double robot_radius = 0.3;      // [m]
constexpr double stopping_distance = 0.4; // [m] between the robot's front and an obstacle when it brakes
// The obstacles of the last second stay in mind, as in a costmap: the network places a table top in
// most scans but not in every one, and a robot must not forget it between two scans.
constexpr int memory_scans = 25;

// Everything the loop touches is allocated before it starts: no heap use per cycle on the robot side.
Net net;
Front front(net);  // sanitising, 126-beam windows over the 541 beams, blending, fusion
Front::Workspace workspace;
std::array<float, beams> laser{}, fused{};
struct Point {
  double x = 0, y = 0;
};
std::array<std::array<Point, beams>, memory_scans> memory{};  // obstacle points, odometry frame
std::array<int, memory_scans> memory_count{};

// Remembers the scan's obstacle points (finite ranges) in the odometry frame, over the oldest scan.
void remember(int cycle, const std::array<float, beams>& ranges, const hallucinate::sim::LaserSpec& spec,
              const hallucinate::sim::Pose2D& pose) {
  const std::size_t slot = static_cast<std::size_t>(cycle % memory_scans);
  int n = 0;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const double r = ranges[k];
    if (!std::isfinite(r) || r >= spec.max_range) continue;
    const double a = pose.yaw + spec.angle(k);
    memory[slot][static_cast<std::size_t>(n++)] = {pose.x + r * std::cos(a), pose.y + r * std::sin(a)};
  }
  memory_count[slot] = n;
}

// How far a point (robot frame) is from the robot's front if it lies in its swept corridor [m].
double gap_ahead(double ahead, double lateral) {
  return ahead > 0 && std::fabs(lateral) <= robot_radius ? ahead - robot_radius : INFINITY;
}

// The nearest remembered obstacle in the robot's swept corridor, measured from its front [m].
double clearance_ahead(const hallucinate::sim::Pose2D& pose) {
  double nearest = INFINITY;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (std::size_t m = 0; m < memory.size(); ++m)
    for (int i = 0; i < memory_count[m]; ++i) {
      const Point& p = memory[m][static_cast<std::size_t>(i)];
      const double dx = p.x - pose.x, dy = p.y - pose.y;
      nearest = std::min(nearest, gap_ahead(dx * c + dy * s, -dx * s + dy * c));
    }
  return nearest;
}

// The same for one scan alone (the raw laser's view, for the report).
double clearance_in(const std::array<float, beams>& ranges, const hallucinate::sim::LaserSpec& spec) {
  double nearest = INFINITY;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const double r = ranges[k];
    if (!std::isfinite(r)) continue;
    nearest = std::min(nearest, gap_ahead(r * std::cos(spec.angle(k)), r * std::sin(spec.angle(k))));
  }
  return nearest;
}

// Whether the robot's disc overlaps anything it could hit (any height in [eps, H]) in the world.
bool touches(const hallucinate::sim::Scene& world, hallucinate::sim::Vec2 centre) {
  for (const auto& part : world.parts)
    if (part.z_max >= 0.05 && part.z_min <= 1.5 && hallucinate::sim::distance_to(part.footprint, centre) < robot_radius)
      return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const char* weights = HALLUCINATE_EXAMPLE_WEIGHTS;
  int cycles = 300;  // 12 s: enough to cross the corridor to the table
  bool sleep = true, oracle = false, laser_only = false;
  unsigned long long seed = 7;  // the laser's noise
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (std::strcmp(argv[i], "--no-sleep") == 0) sleep = false;
    else if (std::strcmp(argv[i], "--oracle") == 0) oracle = true;
    else if (std::strcmp(argv[i], "--laser-only") == 0) laser_only = true;
    else if (argv[i][0] != '-') weights = argv[i];
    else {
      std::fprintf(stderr, "usage: control_loop [WEIGHTS] [--cycles N] [--seed N] [--no-sleep] [--oracle | --laser-only]\n");
      return 2;
    }
  }
  // A HALLUCINATE_ISA the network would ignore: say so rather than time another instruction set.
  if (const char* problem = hallucinate::simd::isa_request_problem()) {
    std::fprintf(stderr, "control_loop: %s\n", problem);
    return 2;
  }
  const hallucinate::Status s = hallucinate::io::load_safetensors_file(weights, net);
  if (!s) {
    std::fprintf(stderr, "control_loop: %s\n", s.message());
    return 2;
  }

  namespace sim = hallucinate::sim;
  const sim::Scene world = *sim::demo_scene("table_across_corridor");
  const sim::LaserSpec spec = sim::LaserSpec::s300(beams);
  scan::ScanGeometry geometry;  // what the driver's LaserScan message says
  geometry.count = beams;
  geometry.angle_min = static_cast<float>(spec.angle_min());
  geometry.angle_increment = static_cast<float>(spec.angle_increment);
  geometry.angle_max = static_cast<float>(spec.angle(beams - 1));
  geometry.range_min = 0.0f;
  geometry.range_max = static_cast<float>(spec.max_range);
  scan::Options options;
  options.sanitising = scan::Sanitising::authors_training();  // the simulator writes the authors' NaN / inf
  if (const hallucinate::Status c = front.configure(geometry, options); !c) {
    std::fprintf(stderr, "control_loop: %s\n", c.message());
    return 2;
  }
  sim::PairSimulator sensor(world, spec, sim::TruthSpec{});
  sim::Rng noise(seed);
  sim::Pose2D pose = *world.robot;
  std::vector<float> truth(beams);

  std::vector<double> latency_us;
  latency_us.reserve(static_cast<std::size_t>(cycles));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  bool stopped = false;
  int cycle = 0;
  for (; cycle < cycles && !stopped; ++cycle) {
    sensor.simulate(pose, noise, laser.data(), truth.data());  // the laser driver's new scan

    const auto t0 = std::chrono::steady_clock::now();
    front.process(laser.data(), fused.data(), workspace);  // min(laser, network); obstacles on NaN beams too
    if (oracle) std::copy(truth.begin(), truth.end(), fused.begin());
    if (laser_only) fused = laser;
    remember(cycle, fused, spec, pose);
    const double ahead = clearance_ahead(pose);
    stopped = ahead <= stopping_distance;
    const auto t1 = std::chrono::steady_clock::now();
    latency_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());

    if (!stopped) pose.x += speed / rate_hz;  // the motors' command for this cycle
    if (touches(world, {pose.x, pose.y})) break;
    if (sleep) {
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

  std::sort(latency_us.begin(), latency_us.end());
  const double raw_ahead = clearance_in(laser, spec);
  const bool hit = touches(world, {pose.x, pose.y});
  constexpr double table_top = 5.60;  // [m] the near edge of the table top (demos.hpp)
  std::printf("cycles: %d at %.0f Hz, robot at x = %.2f m, its front %.2f m from the table top (x = %.2f m)\n",
              cycle, rate_hz, pose.x, table_top - pose.x - robot_radius, table_top);
  std::printf("%s; the raw laser alone sees %.2f m clear ahead\n",
              hit ? "TOUCHED the table" : stopped ? "stopped before the table" : "still driving", raw_ahead);
  std::printf("latency per cycle (hallucinate + fuse + remember + decide): min %.1f us, median %.1f us, max %.1f us\n",
              latency_us.front(), latency_us[latency_us.size() / 2], latency_us.back());
  // Say which kernels ran, so the figure is read right: on x86 without -march, the widest instruction
  // set the CPU has, chosen at run time (layers/isa.hpp); else what the flags give (layers/simd.hpp).
#if HALLUCINATE_DISPATCH
  std::printf("kernels: %s (chosen at run time)\n", hallucinate::simd::isa_name(net.isa()));
#elif HALLUCINATE_SIMD
  std::printf("kernels: %d-bit vectors (as compiled)\n", hallucinate::simd::bytes * 8);
#else
  std::printf("kernels: plain loops (no vector extensions)\n");
#endif
  return hit ? 1 : 0;
}
