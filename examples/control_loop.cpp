// A robot's fixed-rate control loop (25 Hz, the S300's scan rate) with the network on board: every
// cycle it hallucinates the scan and stops before anything within its stopping distance. The world is
// the simulator's "table across a corridor": the laser sees only the table's legs, which stand outside
// the robot's path, so on the raw laser alone the robot would drive into the table top.
//
//   control_loop [WEIGHTS] [--cycles N] [--no-sleep] [--oracle | --laser-only]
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
#include <thread>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate_sim/sim.hpp>

#ifndef HALLUCINATE_EXAMPLE_WEIGHTS
#define HALLUCINATE_EXAMPLE_WEIGHTS "weights/default.safetensors"
#endif

namespace {

using Net = hallucinate::Network<hallucinate::DefaultSpec>;
// Everything the loop touches is allocated before it starts: no heap use per cycle on the robot side.
Net net;
Net::Workspace workspace;
Net::Scan laser{}, hallucinated{}, fused{};

constexpr double rate_hz = 25.0;          // SICK S300: one scan every 40 ms
constexpr double speed = 0.5;             // [m/s] cruise speed
constexpr double robot_radius = 0.3;      // [m]
constexpr double stopping_distance = 0.4; // [m] between the robot's front and an obstacle when it brakes

// The nearest obstacle in the robot's swept corridor, measured from its front [m].
double clearance_ahead(const Net::Scan& ranges, const hallucinate::sim::LaserSpec& spec) {
  double nearest = INFINITY;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const double r = ranges[k];
    if (!std::isfinite(r)) continue;
    const double a = spec.angle(k);
    const double ahead = r * std::cos(a), lateral = r * std::sin(a);
    if (ahead > 0 && std::fabs(lateral) <= robot_radius) nearest = std::min(nearest, ahead - robot_radius);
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
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--no-sleep") == 0) sleep = false;
    else if (std::strcmp(argv[i], "--oracle") == 0) oracle = true;
    else if (std::strcmp(argv[i], "--laser-only") == 0) laser_only = true;
    else if (argv[i][0] != '-') weights = argv[i];
    else {
      std::fprintf(stderr, "usage: control_loop [WEIGHTS] [--cycles N] [--no-sleep] [--oracle | --laser-only]\n");
      return 2;
    }
  }
  const hallucinate::Status s = hallucinate::io::load_safetensors_file(weights, net);
  if (!s) {
    std::fprintf(stderr, "control_loop: %s\n", s.message());
    return 2;
  }

  namespace sim = hallucinate::sim;
  const sim::Scene world = *sim::demo_scene("table_across_corridor");
  const sim::LaserSpec spec = sim::LaserSpec::s300(Net::beams);
  sim::PairSimulator sensor(world, spec, sim::TruthSpec{});
  sim::Rng noise(7);
  sim::Pose2D pose = *world.robot;
  std::vector<float> truth(Net::beams);

  std::vector<double> latency_us;
  latency_us.reserve(static_cast<std::size_t>(cycles));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  bool stopped = false;
  int cycle = 0;
  for (; cycle < cycles && !stopped; ++cycle) {
    sensor.simulate(pose, noise, laser.data(), truth.data());  // the laser driver's new scan

    const auto t0 = std::chrono::steady_clock::now();
    net.hallucinate(laser, hallucinated, workspace);
    if (oracle) std::copy(truth.begin(), truth.end(), hallucinated.begin());
    if (laser_only) hallucinated = laser;
    for (std::size_t k = 0; k < fused.size(); ++k)  // never farther than the laser; NaN beams: the network
      fused[k] = std::isnan(laser[k]) ? hallucinated[k] : std::min(laser[k], hallucinated[k]);
    const double ahead = clearance_ahead(fused, spec);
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
  const double raw_ahead = clearance_ahead(laser, spec);
  const bool hit = touches(world, {pose.x, pose.y});
  std::printf("cycles: %d at %.0f Hz, robot at x = %.2f m (table top from x = 5.60 m)\n", cycle, rate_hz, pose.x);
  std::printf("%s; the raw laser alone sees %.2f m clear ahead\n",
              hit ? "TOUCHED the table" : stopped ? "stopped before the table" : "still driving", raw_ahead);
  std::printf("latency per cycle (hallucinate + fuse + decide): min %.1f us, median %.1f us, max %.1f us\n",
              latency_us.front(), latency_us[latency_us.size() / 2], latency_us.back());
  return hit ? 1 : 0;
}
