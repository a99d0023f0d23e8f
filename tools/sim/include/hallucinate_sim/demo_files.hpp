// Demo output: per named scene a picture, its scan pair in the authors' text format, and its
// geometry (for a planner's occupancy grid).
#pragma once

#include <string>
#include <vector>

#include "hallucinate_sim/demos.hpp"
#include "hallucinate_sim/npy_writer.hpp"
#include "hallucinate_sim/output_files.hpp"
#include "hallucinate_sim/scan_pair.hpp"
#include "hallucinate_sim/scene_io.hpp"
#include "hallucinate_sim/svg.hpp"

namespace hallucinate::sim {

// Writes the named demo scenes (all when `names` is empty) with one S300 scan pair each.
inline void write_demos(const std::string& dir, std::size_t beams, std::uint64_t seed, const std::vector<std::string>& names,
                        std::ostream* log) {
  OutputFiles files(dir);
  const LaserSpec laser = LaserSpec::s300(beams);
  const TruthSpec truth;
  for (const std::string& n : names)
    if (!demo_scene(n)) throw std::runtime_error("no demo scene named '" + n + "' (see list-demos)");
  for (const DemoScene& d : demo_scenes()) {
    bool want = names.empty();
    for (const std::string& n : names) want |= n == d.name;
    if (!want) continue;
    const Scene s = d.make();
    PairSimulator sim(s, laser, truth);
    Rng rng(scene_seed(seed, d.name, 0));
    const ScanPair p = sim.simulate(*s.robot, rng);
    const std::string base = d.name;
    auto out = files.open(base + ".svg");
    write_svg(out, s, laser, truth, p.pose, p.x.data(), p.y.data());
    OutputFiles::close(out, base + ".svg");
    out = files.open(base + "_x.txt");
    write_text_row(out, p.x.data(), beams);
    OutputFiles::close(out, base + "_x.txt");
    out = files.open(base + "_y.txt");
    write_text_row(out, p.y.data(), beams);
    OutputFiles::close(out, base + "_y.txt");
    out = files.open(base + ".scene");
    write_scene(out, s);
    OutputFiles::close(out, base + ".scene");
    if (log) *log << "[demos] " << d.name << ": " << d.description << "\n";
  }
  files.commit();
}

}  // namespace hallucinate::sim
