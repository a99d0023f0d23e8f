// Replays a committed fuzz corpus (seeds and every crash found, kept as regressions) through a
// harness in the ordinary test build; a violated property aborts the test. The libFuzzer build
// of the same harness is scripts/stages/30-fuzz.sh.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

TEST_CASE("every corpus file of " HALLUCINATE_FUZZ_NAME " passes the harness") {
  namespace fs = std::filesystem;
  const fs::path dir = HALLUCINATE_FUZZ_CORPUS;
  REQUIRE_MESSAGE(fs::is_directory(dir), dir.string());
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream f(entry.path(), std::ios::binary);
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    INFO(entry.path().string());
    CHECK(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()) == 0);
    ++files;
  }
  MESSAGE(files << " inputs replayed");
  CHECK(files > 0);
}
