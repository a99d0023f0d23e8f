// Simulator speed: scan pairs per second on one core (issue: >= 20,000 at N = 126).
// Built from tools/sim/CMakeLists.txt when HALLUCINATE_BUILD_BENCHMARKS is on.
#include <benchmark/benchmark.h>

#include "hallucinate_sim/sim.hpp"

using namespace hallucinate::sim;

namespace {

const Recipe& recipe() {
  static const Recipe r = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/default.recipe");
  return r;
}

// Scan pairs from ready-made scenes: casting, sensor model, ground truth.
void BM_ScanPairs(benchmark::State& state) {
  Recipe r = recipe();
  r.laser.beams = static_cast<std::size_t>(state.range(0));
  const MixSpec& mix = r.mixes.at("indoor");
  std::vector<Scene> scenes;
  for (int k = 0; k < 32; ++k) scenes.push_back(generate_scene(mix, scene_seed(r.seed, "bench", k)));
  std::vector<PairSimulator> sims;
  std::vector<std::vector<Pose2D>> poses(scenes.size());
  Rng rng(1);
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    sims.emplace_back(scenes[k], r.laser, r.truth);
    for (int j = 0; j < 64; ++j) poses[k].push_back(*sample_pose(scenes[k], r.truth, r.laser, 0.6, rng));
  }
  std::vector<float> x(r.laser.beams), y(r.laser.beams);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = (i / 64) % scenes.size();
    sims[k].simulate(poses[k][i % 64], rng, x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
    ++i;
  }
  state.counters["pairs_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScanPairs)->Arg(126)->Arg(128)->Arg(720);

// End to end as the generator runs it: scene generation, pose sampling and 64 pairs per scene.
void BM_GenerateSplit(benchmark::State& state) {
  const Recipe& r = recipe();
  SplitSpec s{"bench", "indoor", 50, 64, 0};
  std::size_t pairs = 0;
  for (auto _ : state) {
    const SplitData d = generate_split(r, s);
    benchmark::DoNotOptimize(d.y.data());
    pairs += d.pairs;
  }
  state.counters["pairs_per_second"] = benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateSplit)->Unit(benchmark::kMillisecond);

// The depth-camera pipeline on a VGA image (users run this on their own robot's images).
void BM_DepthProjection(benchmark::State& state) {
  Scene s = *demo_scene("table_across_corridor");
  DepthCameraSpec cam;
  cam.width = 640;
  cam.height = 480;
  std::vector<float> img;
  Rng rng(2);
  render_depth(s, cam, *s.robot, &rng, img);
  const LaserSpec l = LaserSpec::s300(128);
  std::vector<float> out(l.beams);
  const auto model = cam.model();
  const auto geometry = hallucinate::groundtruth::scan_geometry(l.angle_min(), l.angle_increment, l.beams);
  for (auto _ : state) {
    auto st = hallucinate::groundtruth::project_depth_to_scan({img.data(), cam.width, cam.height, 0}, model, geometry,
                                                              {}, out.data(), out.size());
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["images_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DepthProjection)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
