// hallucinate-sim: generates scan-pair datasets and demo scenes (see docs/dataset.md).
#include <iostream>

#include "hallucinate_sim/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return hallucinate::sim::cli_main(args, std::cout, std::cerr);
}
