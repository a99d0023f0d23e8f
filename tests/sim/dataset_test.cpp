// Dataset files: same seed same bytes, .npy layout, text format, splits by scene, and no
// partial output on failure.
#include <doctest/doctest.h>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "hallucinate_sim/cli.hpp"

namespace fs = std::filesystem;
using namespace hallucinate::sim;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hallucinate_sim_test_" + name);
  fs::remove_all(d);
  return d;
}

std::string data(const char* name) { return std::string(HALLUCINATE_SIM_TEST_DATA) + "/" + name; }

std::vector<std::string> files_in(const fs::path& d) {
  std::vector<std::string> out;
  if (fs::exists(d))
    for (const auto& e : fs::directory_iterator(d)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("same seed, same bytes; another seed, other bytes") {
  const Recipe rec = load_recipe(data("small.recipe"));
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
  GenerateOptions o;
  o.text_output = true;
  o.out_dir = a.string();
  generate_dataset(rec, o);
  o.out_dir = b.string();
  generate_dataset(rec, o);
  o.out_dir = c.string();
  o.seed = 8;
  generate_dataset(rec, o);
  const auto names = files_in(a);
  REQUIRE(names.size() == 13);  // 2 splits x (4 npy + 2 txt) + manifest
  CHECK(names == files_in(b));
  for (const auto& n : names) {
    CAPTURE(n);
    CHECK(slurp(a / n) == slurp(b / n));
  }
  CHECK(slurp(a / "train_x.npy") != slurp(c / "train_x.npy"));
  CHECK(slurp(a / "test_y.npy") != slurp(c / "test_y.npy"));
}

TEST_CASE(".npy files are float32 [count, N] and match the text format value for value") {
  const Recipe rec = load_recipe(data("small.recipe"));
  const fs::path d = fresh_dir("npy");
  GenerateOptions o;
  o.out_dir = d.string();
  o.text_output = true;
  o.beams = 128;
  generate_dataset(rec, o);
  const std::string x = slurp(d / "train_x.npy");
  REQUIRE(x.size() > 10);
  CHECK(x.substr(0, 8) == std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t hlen = static_cast<unsigned char>(x[8]) | (static_cast<unsigned char>(x[9]) << 8);
  CHECK((10 + hlen) % 64 == 0);
  const std::string header = x.substr(10, hlen);
  CHECK(header.find("'descr': '<f4'") != std::string::npos);
  CHECK(header.find("'fortran_order': False") != std::string::npos);
  CHECK(header.find("'shape': (60, 128)") != std::string::npos);  // 6 scenes x 10 scans
  CHECK(x.size() == 10 + hlen + 60 * 128 * 4);
  // The text file has one scan per line; its values are the same floats.
  std::ifstream txt(d / "train_x.txt");
  std::string line;
  std::size_t row = 0;
  while (std::getline(txt, line)) {
    std::istringstream ls(line);
    std::string tok;
    std::size_t col = 0;
    while (ls >> tok) {
      float v;
      std::memcpy(&v, x.data() + 10 + hlen + 4 * (row * 128 + col), 4);
      const float t = std::strtof(tok.c_str(), nullptr);
      if (std::isnan(v)) CHECK(tok == "nan");
      else CHECK(t == v);
      ++col;
    }
    CHECK(col == 128);
    ++row;
  }
  CHECK(row == 60);
  const std::string scene = slurp(d / "train_scene.npy");
  CHECK(scene.find("'descr': '<i4'") != std::string::npos);
  CHECK(scene.find("'shape': (60,)") != std::string::npos);
}

TEST_CASE("splits are by scene: each split's scenes come from its own seeds") {
  const Recipe rec = load_recipe(std::string(HALLUCINATE_SIM_RECIPES) + "/default.recipe");
  std::set<std::uint64_t> seen;
  std::size_t total = 0;
  for (const SplitSpec& s : rec.splits)
    for (long long k = 0; k < s.scenes; ++k) {
      seen.insert(scene_seed(rec.seed, s.name, static_cast<std::uint64_t>(k)));
      ++total;
    }
  CHECK(seen.size() == total);
  // And the scene stream really depends on the split: scene 0 of train and of test differ.
  const MixSpec& m = rec.mixes.at("indoor");
  const Scene a = generate_scene(m, scene_seed(rec.seed, "train", 0));
  const Scene b = generate_scene(m, scene_seed(rec.seed, "test", 0));
  bool differ = a.parts.size() != b.parts.size();
  for (std::size_t k = 0; !differ && k < a.parts.size(); ++k)
    differ = a.parts[k].footprint.centre.x != b.parts[k].footprint.centre.x;
  CHECK(differ);
}

TEST_CASE("a failing run leaves no files, not even the splits that succeeded") {
  const fs::path d = fresh_dir("crowded");
  GenerateOptions o;
  o.out_dir = d.string();
  CHECK_THROWS_WITH_AS(generate_dataset(load_recipe(data("crowded.recipe")), o),
                       doctest::Contains("split 'impossible': no free robot pose"), std::runtime_error);
  CHECK(files_in(d).empty());
}

TEST_CASE("the command line: a bad recipe is one error line with file and line, exit 1, no output") {
  const fs::path d = fresh_dir("cli_bad");
  std::ostringstream out, err;
  const int rc = cli_main({"generate", "--recipe", data("unknown_key.recipe"), "--out", d.string()}, out, err);
  CHECK(rc == 1);
  CHECK(err.str() == "hallucinate-sim: error: " + data("unknown_key.recipe") + ":4: unknown key 'beamz' in [sensor]\n");
  CHECK(!fs::exists(d));
  std::ostringstream e2;
  CHECK(cli_main({"generate", "--recipe", data("small.recipe"), "--out", d.string(), "--beams", "abc"}, out, e2) == 1);
  CHECK(e2.str() == "hallucinate-sim: error: bad value 'abc' for --beams\n");
  std::ostringstream e3;
  CHECK(cli_main({"demos", "--out", d.string(), "--name", "nope"}, out, e3) == 1);
  CHECK(e3.str() == "hallucinate-sim: error: no demo scene named 'nope' (see list-demos)\n");
  CHECK(files_in(d).empty());
  // An output path that is a file is refused.
  const fs::path f = fresh_dir("cli_file");
  std::ofstream(f.string()) << "x";
  std::ostringstream e4;
  CHECK(cli_main({"generate", "--recipe", data("small.recipe"), "--out", f.string()}, out, e4) == 1);
  CHECK(e4.str().find("output path exists and is not a directory") != std::string::npos);
  fs::remove(f);
}
