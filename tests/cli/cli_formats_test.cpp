// Each input format through the program: text, CARMEN (with every non-scan line and every record's
// tail kept verbatim) and npy. The program's ranges must be the library pipeline's for the same
// geometry, fused output never farther than the laser, and pictures one per scan.
#include <doctest/doctest.h>

#include <cmath>
#include <sstream>

#include <hallucinate/formats/carmen.hpp>
#include <hallucinate/io/load.hpp>
#include <hallucinate/scan/hallucinator.hpp>

#include "cli_support.hpp"

using namespace hallucinate;
using namespace hallucinate::cli_test;

namespace {

using Spec = AuthorsSpec<Skip::add, std::ratio<2>, float>;  // the golden authors_add_g2

// A corridor-like scan: walls at 2 m each side, open ahead, some table legs; NaN and inf included.
std::vector<float> synthetic_scan(int beams, double increment, int seed) {
  std::vector<float> r(static_cast<std::size_t>(beams));
  for (int k = 0; k < beams; ++k) {
    const double a = (k - 0.5 * (beams - 1)) * increment;
    const double side = std::fabs(std::sin(a)) > 1e-6 ? 2.0 / std::fabs(std::sin(a)) : 1e9;
    double v = std::min(side, 12.0 + seed);
    if ((k + seed) % 37 == 0) v = 1.5;  // a leg
    r[static_cast<std::size_t>(k)] = static_cast<float>(std::round(v * 100) / 100);
  }
  r[5] = NAN;
  r[9] = INFINITY;
  return r;
}

std::string row_text(const std::vector<float>& r) {
  std::ostringstream o;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (k) o << ' ';
    if (std::isnan(r[k])) o << "nan";
    else if (std::isinf(r[k])) o << "inf";
    else o << r[k];
  }
  return o.str();
}

struct Library {
  Network<Spec> net;
  scan::Hallucinator<Spec, 2048, 1> pipeline{net};
  std::unique_ptr<scan::Hallucinator<Spec, 2048, 1>::Workspace> ws = std::make_unique<scan::Hallucinator<Spec, 2048, 1>::Workspace>();
  Library(const scan::ScanGeometry& g, const scan::Options& o) {
    REQUIRE(io::load_safetensors_file(golden_weights("authors_add_g2").c_str(), net));
    REQUIRE(pipeline.configure(g, o));
  }
  std::vector<float> run(const std::vector<float>& in) {
    std::vector<float> out(in.size());
    pipeline.process(in.data(), out.data(), *ws);
    return out;
  }
};

// Same value, NaN equal to NaN.
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b || std::fabs(a - b) <= 1e-6 * std::fabs(b); }

}  // namespace

TEST_CASE("text: 200 beams at 0.5 deg, several windows; equals the library pipeline; fused <= laser") {
  const std::string dir = scratch("text");
  const int beams = 200;
  std::vector<std::vector<float>> scans;
  std::string text;
  for (int i = 0; i < 3; ++i) {
    scans.push_back(synthetic_scan(beams, 0.5 * scan::degrees, i));
    text += row_text(scans.back()) + "\n";
  }
  spit(dir + "/in.txt", text);
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' '" + dir + "/in.txt'", dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const auto rows = parse_rows(r.out);
  REQUIRE(rows.size() == 3);

  scan::ScanGeometry g;
  g.count = beams;
  g.angle_increment = static_cast<float>(0.5 * scan::degrees);
  g.angle_min = static_cast<float>(-0.5 * (beams - 1) * 0.5 * scan::degrees);
  g.angle_max = -g.angle_min;
  g.range_min = 0;
  g.range_max = 30;
  scan::Options o;
  o.sanitising = scan::Sanitising::authors_training();
  Library lib(g, o);
  for (int i = 0; i < 3; ++i) {
    const std::vector<float> expected = lib.run(scans[i]);
    REQUIRE(rows[i].size() == static_cast<std::size_t>(beams));
    for (int k = 0; k < beams; ++k) {
      CAPTURE(k);
      CHECK(same(rows[i][k], expected[k]));
      // The output is printed as the shortest text of a float: compare as floats.
      if (std::isfinite(scans[i][k])) CHECK(static_cast<float>(rows[i][k]) <= scans[i][k]);
    }
  }
}

TEST_CASE("npy and text inputs of the same scans give the same ranges") {
  const std::string dir = scratch("npy_vs_text");
  const int beams = 126;
  std::vector<float> all;
  std::string text;
  for (int i = 0; i < 2; ++i) {
    const auto s = synthetic_scan(beams, 0.5 * scan::degrees, i + 4);
    all.insert(all.end(), s.begin(), s.end());
    text += row_text(s) + "\n";
  }
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 126), }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict += '\n';
  std::string npy = std::string("\x93NUMPY\x01\x00", 8) + char(dict.size()) + char(0) + dict;
  npy.append(reinterpret_cast<const char*>(all.data()), all.size() * 4);
  spit(dir + "/in.txt", text);
  spit(dir + "/in.npy", npy);
  const std::string w = "--weights '" + golden_weights("authors_add_g2") + "' ";
  const Run t = run(w + "'" + dir + "/in.txt'", dir);
  const Run n = run(w + "--output '" + dir + "/out.npy' '" + dir + "/in.npy'", dir);  // npy sniffed, not told
  REQUIRE_MESSAGE(t.status == 0, t.err);
  REQUIRE_MESSAGE(n.status == 0, n.err);
  const auto rows = parse_rows(t.out);
  const std::string out = slurp(dir + "/out.npy");
  REQUIRE(out.size() == 128 + all.size() * 4);
  for (std::size_t i = 0; i < all.size(); ++i) {
    float f;
    std::memcpy(&f, out.data() + 128 + 4 * i, 4);
    CHECK(same(f, rows[i / beams][i % beams]));
  }
}

TEST_CASE("CARMEN: every other line and each record's tail verbatim, ranges from the library") {
  const std::string dir = scratch("carmen");
  const int beams = 181;  // 1 deg over 180 deg
  std::string log = "# CARMEN Logfile\nPARAM robot_front_laser_max 30.0\n";
  std::vector<std::vector<float>> scans;
  std::vector<std::string> tails = {"1.5 2.0 0.1 1.5 2.0 0.1 1000.25 myhost 1000.5",
                                    "1.6 2.1 0.2 1.6 2.1 0.2 1000.375 myhost 1000.625"};
  for (int i = 0; i < 2; ++i) {
    auto s = synthetic_scan(beams, scan::degrees, i);
    for (float& v : s)
      if (!std::isfinite(v)) v = 81.91f;  // CARMEN logs code "no return" as a large sentinel
    scans.push_back(s);
    log += "FLASER 181 " + row_text(s) + " " + tails[i] + "\n";
    log += "ODOM 1.5 2.0 0.1 0 0 0 1000.3 myhost 1000.3\n";
  }
  spit(dir + "/in.log", log);
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' < '" + dir + "/in.log'", dir);  // stdin
  REQUIRE_MESSAGE(r.status == 0, r.err);
  std::istringstream in(log), out(r.out);
  std::string a, b;
  int scan_index = 0;
  scan::ScanGeometry g;
  REQUIRE(formats::flaser_geometry(beams, 30.0f, g));
  scan::Options o;  // REP 117: 81.91 >= range_max is "no return"
  Library lib(g, o);
  while (std::getline(in, a)) {
    REQUIRE(std::getline(out, b));
    if (a.rfind("FLASER", 0) != 0) {
      CHECK(a == b);
      continue;
    }
    CHECK(b.size() > tails[scan_index].size());
    CHECK(b.compare(b.size() - tails[scan_index].size(), std::string::npos, tails[scan_index]) == 0);
    formats::Flaser<361> rec;
    REQUIRE(formats::parse_flaser(b, 1, rec));
    REQUIRE(rec.count == beams);
    const std::vector<float> expected = lib.run(scans[scan_index]);
    for (int k = 0; k < beams; ++k) {
      CHECK(same(rec.ranges[k], expected[k]));
      CHECK(rec.ranges[k] <= scans[scan_index][k]);
    }
    ++scan_index;
  }
  CHECK(scan_index == 2);
  CHECK_FALSE(std::getline(out, b));
}

TEST_CASE("CARMEN: a real log runs whole, every record kept, fused never farther than the laser") {
  const std::string log = std::string(HALLUCINATE_SHARED_DIR) + "/data/real-scans/aces.log.gz";
  if (!exists(log)) {
    MESSAGE("skipped: no " << log);
    return;
  }
  const std::string dir = scratch("real_log");
  REQUIRE(std::system(("gzip -dc '" + log + "' > '" + dir + "/aces.log'").c_str()) == 0);
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' --output '" + dir + "/out.log' '" + dir +
                        "/aces.log'",
                    dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  std::istringstream in(slurp(dir + "/aces.log")), out(slurp(dir + "/out.log"));
  std::string a, b;
  int records = 0;
  while (std::getline(in, a)) {
    REQUIRE(std::getline(out, b));
    if (a.rfind("FLASER", 0) != 0) {
      CHECK(a == b);
      continue;
    }
    formats::Flaser<361> x, y;
    REQUIRE(formats::parse_flaser(a, 1, x));
    REQUIRE(formats::parse_flaser(b, 1, y));
    REQUIRE(x.count == y.count);
    CHECK(x.timestamp == y.timestamp);
    bool below = true;
    for (int k = 0; k < x.count; ++k) below = below && y.ranges[k] <= x.ranges[k];
    CHECK(below);
    ++records;
  }
  CHECK(records == 440);  // the table in laser-conventions.md
}

TEST_CASE("--svg: one picture per scan, --truth adds the ground truth") {
  const std::string dir = scratch("svg");
  const auto s = synthetic_scan(126, 0.5 * scan::degrees, 1);
  spit(dir + "/in.txt", row_text(s) + "\n" + row_text(s) + "\n");
  spit(dir + "/truth.txt", row_text(s) + "\n" + row_text(s) + "\n");
  const std::string w = "--weights '" + golden_weights("authors_add_g2") + "' ";
  const Run r = run(w + "--svg '" + dir + "/pic.svg' --truth '" + dir + "/truth.txt' --output '" + dir + "/out.txt' '" +
                        dir + "/in.txt'",
                    dir);
  REQUIRE_MESSAGE(r.status == 0, r.err);
  for (const char* name : {"/pic_0001.svg", "/pic_0002.svg"}) {
    const std::string svg = slurp(dir + name);
    CHECK(svg.rfind("<svg ", 0) == 0);
    CHECK(svg.find("</svg>") != std::string::npos);
    CHECK(svg.find("#2ca02c") != std::string::npos);  // laser green
    CHECK(svg.find("#d62728") != std::string::npos);  // hallucinated red
    CHECK(svg.find("ground truth") != std::string::npos);
  }
  CHECK_FALSE(exists(dir + "/pic_0003.svg"));
  CHECK(listing(dir).size() == 5);  // in, truth, out, two pictures: no temporaries
}
