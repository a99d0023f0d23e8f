#include <hallucinate/hallucinate.hpp>

#include <cstdio>

static hallucinate::Network<hallucinate::DefaultSpec> net;
static hallucinate::Network<hallucinate::DefaultSpec>::Workspace workspace;

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const hallucinate::Status s = hallucinate::io::load_safetensors_file(argv[1], net);
  if (!s) {
    std::fprintf(stderr, "%s\n", s.message());
    return 1;
  }
  std::array<float, 126> scan{}, out{};
  scan.fill(10.0f);
  net.hallucinate(scan, out, workspace);
  std::printf("beam 63: %.3f m\n", static_cast<double>(out[63]));
  return out[63] >= 0.0f && out[63] <= net.max_range() ? 0 : 1;
}
