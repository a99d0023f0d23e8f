// hallucinate-planner: the paper's planner figure. On a demo scene with a goal (a table blocking a
// door), plans on the raw scan and on the hallucinated one and draws both grids and paths.
#include <cstdio>
#include <cstring>
#include <string>

#include "figure.hpp"
#include "files.hpp"
#include "weights.hpp"

using namespace hallucinate;

int main(int argc, char** argv) {
  std::string weights, out = "planner.svg", scene = "table_blocking_door";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--weights" || a == "--svg" || a == "--scene") && i + 1 < argc) {
      (a == "--weights" ? weights : a == "--svg" ? out : scene) = argv[++i];
    } else {
      std::fprintf(stderr, "usage: hallucinate-planner [--weights FILE] [--scene NAME] [--svg FILE]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  if (weights.empty()) weights = cli::default_weights_path(argv[0]);
  std::string error;
  auto model = cli::load_model(weights, {}, error);
  if (!model) {
    std::fprintf(stderr, "hallucinate-planner: %s\n", error.c_str());
    return 1;
  }
  planner::Figure fig;
  if (!planner::make_figure(scene, *model, 2018, fig, error)) {
    std::fprintf(stderr, "hallucinate-planner: %s\n", error.c_str());
    return 1;
  }
  for (const auto* p : {&fig.from_raw, &fig.from_hallucinated}) {
    std::printf("%-12s %s, %.2f m, %s\n", p == &fig.from_raw ? "raw:" : "hallucinated:",
                p->path.reaches_goal ? "reaches the goal" : "goal unreachable", p->path.length,
                planner::crosses(fig.scene, p->path, sim::Family::table) ? "crosses the table" : "clear of the table");
  }
  cli::PendingFiles files;
  if (!files.add(out, planner::figure_svg(fig, cli::describe(model->shape())), error) || !files.commit(error)) {
    std::fprintf(stderr, "hallucinate-planner: %s\n", error.c_str());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
