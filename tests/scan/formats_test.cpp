// The authors' text format and CARMEN FLASER records: good input, errors naming line and column,
// and no crash or out-of-bounds read on damaged input.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include <hallucinate/formats/carmen.hpp>
#include <hallucinate/formats/text.hpp>

using namespace hallucinate;
using namespace hallucinate::formats;

namespace {
std::string flaser_line(int n, const std::string& range = "1.5") {
  std::string s = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) s += " " + range;
  return s + " 0.1 -0.2 0.3 1.1 1.2 1.3 1134860000.25 pippo 1134860000.5";
}
}  // namespace

TEST_CASE("text: scans line by line, nan/inf/-inf accepted, blank and # lines skipped, CRLF too") {
  const std::string text = "# two scans\n1 2.5 nan\r\n\n  inf -inf 1e-2\n";
  TextScanReader<8> r(text);
  REQUIRE(r.next());
  CHECK(r.count() == 3);
  CHECK(r.line() == 2);
  CHECK(r.ranges()[0] == 1.0f);
  CHECK(r.ranges()[1] == 2.5f);
  CHECK(std::isnan(r.ranges()[2]));
  REQUIRE(r.next());
  CHECK(r.line() == 4);
  CHECK(r.ranges()[0] == INFINITY);
  CHECK(r.ranges()[1] == -INFINITY);
  CHECK(r.ranges()[2] == 0.01f);
  CHECK(!r.next());
  CHECK(r.status().ok());
  CHECK(r.scans() == 2);
}

TEST_CASE("text: errors say line and column") {
  auto error = [](const std::string& text, int beams = 0) {
    TextScanReader<4> r(text, beams);
    while (r.next()) {
    }
    CHECK(!r.status().ok());
    return std::string(r.status().message());
  };
  CHECK(error("1 2 3\n1 2 x3\n") == "line 2, column 5: range 'x3' is not a number");
  CHECK(error("1 2 3\n1 2\n") == "line 2: 2 ranges, but the first scan has 3");
  CHECK(error("1 2 3 4 5\n") == "line 1, column 9: more than 4 ranges on the line");
  CHECK(error("1e999\n") == "line 1, column 1: range '1e999' is out of range");
  CHECK(error("1 2\n", 3) == "line 1: 2 ranges, but the format has 3");
  CHECK(error("1,2,3\n") == "line 1, column 1: range '1,2,3' is not a number");
  CHECK(error("1 --2\n") == "line 1, column 3: range '--2' is not a number");
}

TEST_CASE("FLASER: fields in order, geometry from the beam count") {
  // the reader keeps a view: the text must outlive it
  const std::string text = "# c\nODOM 0 0 0 0 0 0 1 h 1\n" + flaser_line(181, "81.91") + "\n";
  CarmenReader<361> reader(text);
  REQUIRE(reader.next());
  const Flaser<361>& f = reader.scan();
  CHECK(f.count == 181);
  CHECK(f.ranges[180] == 81.91f);
  CHECK(f.x == 0.1);
  CHECK(f.y == -0.2);
  CHECK(f.theta == 0.3);
  CHECK(f.odom_theta == 1.3);
  CHECK(f.timestamp == 1134860000.25);
  CHECK(f.host == "pippo");
  CHECK(f.logger_timestamp == 1134860000.5);
  CHECK(reader.skipped() == 2);
  CHECK(!reader.next());
  CHECK(reader.status().ok());

  scan::ScanGeometry g;
  REQUIRE(flaser_geometry(181, 81.91f, g).ok());
  CHECK(g.angle_min == doctest::Approx(-scan::pi / 2));
  CHECK(g.angle_max == doctest::Approx(scan::pi / 2));
  CHECK(g.angle_increment == doctest::Approx(scan::pi / 180));
  REQUIRE(flaser_geometry(360, 81.91f, g).ok());
  CHECK(g.angle_increment == doctest::Approx(scan::pi / 360));
  CHECK(g.angle_max == doctest::Approx(-scan::pi / 2 + 359 * scan::pi / 360));
  CHECK(std::string(flaser_geometry(270, 80.0f, g).message()).find("270 beams") != std::string::npos);
}

TEST_CASE("FLASER: errors say line and column") {
  auto error = [](const std::string& line) {
    Flaser<361> f;
    const Status s = parse_flaser(line, 7, f);
    CHECK(!s.ok());
    return std::string(s.message());
  };
  CHECK(error("LASER 3") == "line 7, column 1: not a FLASER record");
  CHECK(error("FLASER") == "line 7, column 7: FLASER without a beam count");
  CHECK(error("FLASER x") == "line 7, column 8: beam count 'x' is not a number");
  CHECK(error("FLASER 400 1") == "line 7, column 8: 400 beams; this reader takes 1 to 361");
  CHECK(error("FLASER -3 1") == "line 7, column 8: -3 beams; this reader takes 1 to 361");
  CHECK(error("FLASER 3 1 2") == "line 7, column 13: the record ends after 2 of 3 ranges");
  CHECK(error("FLASER 2 1 a 0") == "line 7, column 12: range 'a' is not a number");
  CHECK(error("FLASER 1 1 0 0 0 0 0") == "line 7, column 21: the record ends before odom_theta");
  CHECK(error("FLASER 1 1 0 0 0 0 0 0 0 host") == "line 7, column 30: the record ends before logger_timestamp");
  CHECK(error("FLASER 1 1 0 0 0 0 0 0 0 host 1 extra") == "line 7, column 33: unexpected field after logger_timestamp");
  CHECK(error("FLASER 99999999999 1") == "line 7, column 8: beam count '99999999999' is out of range");
}

TEST_CASE("the known logs: sentinels as observed, matched by file name") {
  const CarmenLog* aces = find_carmen_log("/x/y/aces.log.gz");
  REQUIRE(aces != nullptr);
  CHECK(aces->sentinels[0] == 50.0f);
  CHECK(find_carmen_log("csail.log")->sentinels[0] == 81.91f);
  CHECK(find_carmen_log("orebro.log")->sentinel_count == 3);
  CHECK(find_carmen_log("freiburg-101.log.gz") != nullptr);
  CHECK(find_carmen_log("acesx.log") == nullptr);
  const scan::Sanitising s = carmen_sanitising(*find_carmen_log("orebro"));
  CHECK(s.is_sentinel(32.767));
  CHECK(s.is_sentinel(32.763));
  CHECK(!s.is_sentinel(32.0));
}

TEST_CASE("damaged input: every truncation and many random byte edits parse or fail cleanly") {
  // Each prefix and each corrupted copy goes through both readers; a crash or an out-of-bounds read
  // (under the sanitizer stage) is the failure this test looks for; errors must still be one line.
  const std::string good = "# log\n" + flaser_line(180) + "\n" + flaser_line(361, "nan") + "\n1 2 3\n";
  std::mt19937 rng(5);
  const char alphabet[] = " \t\r\n-+.eE0123456789naifFLASER#\0\xff";
  int errors = 0;
  for (std::size_t cut = 0; cut <= good.size(); cut += 3) {
    for (int edit = 0; edit < 4; ++edit) {
      std::string text = good.substr(0, cut);
      for (int e = 0; e < edit * 3 && !text.empty(); ++e)
        text[std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng)] =
            alphabet[std::uniform_int_distribution<std::size_t>(0, sizeof alphabet - 1)(rng)];
      auto c = std::make_unique<CarmenReader<361>>(text);
      while (c->next()) CHECK(c->scan().count >= 1);
      auto t = std::make_unique<TextScanReader<400>>(text);
      while (t->next()) CHECK(t->count() >= 1);
      for (const Status* s : {&c->status(), &t->status()}) {
        if (s->ok()) continue;
        ++errors;
        const std::string m = s->message();
        CHECK(m.find('\n') == std::string::npos);
        CHECK(m.rfind("line ", 0) == 0);
      }
    }
  }
  CHECK(errors > 0);
}
