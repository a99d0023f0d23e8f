// The CLI in raw mode on PyTorch goldens: a line of exactly N beams at the training resolution is one
// window, so the program's output must be PyTorch's output (in metres) for every Table I
// configuration of both shapes, in text and in npy, and for a file without metadata given by flags.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "../support/files.hpp"
#include "cli_support.hpp"

using namespace hallucinate;
using namespace hallucinate::cli_test;

namespace {

constexpr double s = 30.0;  // the goldens' max_range (their metadata says 30.0)
// The core parity tolerance (float, PyTorch vs this library); the CLI must not add to it beyond
// the rounding of metres in text.
constexpr double tolerance = 1e-5;

std::string text_of(const test::Matrix& scaled) {
  std::string t;
  char buf[48];
  for (int r = 0; r < scaled.rows; ++r) {
    for (int c = 0; c < scaled.cols; ++c) {
      // Metres as float, the shortest exact form: the CLI reads back the same float.
      std::snprintf(buf, sizeof buf, c ? " %.9g" : "%.9g", double(static_cast<float>(scaled.row(r)[c] * s)));
      t += buf;
    }
    t += '\n';
  }
  return t;
}

std::string npy_of(const test::Matrix& scaled) {
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(scaled.rows) + ", " +
                     std::to_string(scaled.cols) + "), }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict += '\n';
  std::string b("\x93NUMPY\x01\x00", 8);
  b += static_cast<char>(dict.size() & 0xFF);
  b += static_cast<char>(dict.size() >> 8);
  b += dict;
  for (double v : scaled.values) {
    const float f = static_cast<float>(v * s);
    b.append(reinterpret_cast<const char*>(&f), 4);
  }
  return b;
}

std::vector<double> npy_values(const std::string& bytes, int& rows, int& cols) {
  const std::size_t header = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  const std::string dict = bytes.substr(10, header);
  REQUIRE(dict.find("'<f4'") != std::string::npos);
  const std::size_t at = dict.find("'shape': (");
  REQUIRE(at != std::string::npos);
  std::sscanf(dict.c_str() + at + 10, "%d, %d", &rows, &cols);
  std::vector<double> v;
  for (std::size_t i = 10 + header; i + 4 <= bytes.size(); i += 4) {
    float f;
    std::memcpy(&f, bytes.data() + i, 4);
    v.push_back(f);
  }
  return v;
}

void check_against_pytorch(const test::GoldenIO& g, const std::vector<std::vector<double>>& rows) {
  REQUIRE(static_cast<int>(rows.size()) == g.outputs.rows);
  double worst = 0;
  for (int r = 0; r < g.outputs.rows; ++r) {
    REQUIRE(static_cast<int>(rows[r].size()) == g.outputs.cols);
    for (int c = 0; c < g.outputs.cols; ++c) worst = std::max(worst, std::fabs(rows[r][c] / s - g.outputs.row(r)[c]));
  }
  CHECK(worst <= tolerance);
}

const char* const configs[] = {"authors_add_g1_2", "authors_add_g1", "authors_add_g2", "authors_add_g4",
                               "authors_none_g1_2", "authors_none_g1", "authors_none_g2", "authors_none_g4",
                               "paper_add_g1_2",   "paper_add_g1",   "paper_add_g2",   "paper_add_g4",
                               "paper_none_g1_2",  "paper_none_g1",  "paper_none_g2",  "paper_none_g4"};

}  // namespace

TEST_CASE("raw mode, text: every Table I configuration of N = 126 and N = 128 matches PyTorch") {
  const std::string dir = scratch("parity_text");
  for (const char* config : configs) {
    CAPTURE(config);
    const test::GoldenIO g = test::load_io(config);
    spit(dir + "/in.txt", text_of(g.inputs));
    const Run r = run("--mode raw --weights '" + golden_weights(config) + "' '" + dir + "/in.txt'", dir);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    check_against_pytorch(g, parse_rows(r.out));
  }
}

TEST_CASE("raw mode, npy in and out, from stdin to --output") {
  const std::string dir = scratch("parity_npy");
  for (const char* config : {"authors_add_g2", "paper_none_g1_2"}) {
    CAPTURE(config);
    const test::GoldenIO g = test::load_io(config);
    spit(dir + "/in.npy", npy_of(g.inputs));
    const Run r = run("--mode raw --format npy --weights '" + golden_weights(config) + "' --output '" + dir +
                          "/out.npy' - < '" + dir + "/in.npy'",
                      dir);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    CHECK(r.out.empty());
    int rows = 0, cols = 0;
    const std::vector<double> v = npy_values(slurp(dir + "/out.npy"), rows, cols);
    REQUIRE(rows == g.outputs.rows);
    REQUIRE(cols == g.outputs.cols);
    std::vector<std::vector<double>> table(static_cast<std::size_t>(rows));
    for (int i = 0; i < rows; ++i) table[i].assign(v.begin() + i * cols, v.begin() + (i + 1) * cols);
    check_against_pytorch(g, table);
  }
}

TEST_CASE("a bare state_dict without metadata runs with --beams/--skip/--gamma, and only with them") {
  const std::string dir = scratch("parity_nometa");
  const test::GoldenIO g = test::load_io("authors_add_g2_nometa");
  spit(dir + "/in.txt", text_of(g.inputs));
  const std::string weights = "--weights '" + golden_weights("authors_add_g2_nometa") + "' ";
  const Run ok = run("--mode raw " + weights + "--beams 126 --skip add --gamma 2 '" + dir + "/in.txt'", dir);
  REQUIRE_MESSAGE(ok.status == 0, ok.err);
  check_against_pytorch(g, parse_rows(ok.out));

  const Run missing = run("--mode raw " + weights + "'" + dir + "/in.txt'", dir);
  CHECK(missing.status == 1);
  CHECK(missing.out.empty());
  CHECK(missing.err.find("--beams 126|128 --skip add|none --gamma G") != std::string::npos);
  CHECK(lines_of(missing.err) == 1);
}
