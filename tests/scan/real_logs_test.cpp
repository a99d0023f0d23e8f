// Every scan of the four real CARMEN logs through parse -> sanitise -> windows -> network -> fuse,
// with the invariants checked on every scan and no heap allocation after set-up (a counting global
// operator new in this binary). Skips with a message when ../shared is not there.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

#include <hallucinate/formats/carmen.hpp>
#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>

#include "../support/files.hpp"
#include "../support/golden_network.hpp"

#include "../support/counting_new.hpp"

using hallucinate::test::allocations;

using namespace hallucinate;
using namespace hallucinate::scan;

namespace {
using Net = Network<DefaultSpec>;
using H = Hallucinator<DefaultSpec, 1024, 1>;

struct Log {
  const char* file;
  int scans;  // FLASER records, from ../shared/reference/laser-conventions.md
  int beams;
};
const Log logs[] = {{"aces.log", 440, 180}, {"csail.log", 406, 361}, {"freiburg-101.log", 292, 360}, {"orebro.log", 237, 181}};

bool same_reading(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// One violated invariant, counted (REQUIRE inside the hot loop would allocate its message).
struct Violations {
  long input = 0, raw = 0, farther = 0, flagged = 0, length = 0;
  long total() const { return input + raw + farther + flagged + length; }
};
}  // namespace

TEST_CASE("the counter sees allocations (so it can fail)") {
  const long before = allocations.load();
  auto p = std::make_unique<int>(3);
  CHECK(allocations.load() == before + 1);
}

TEST_CASE("every scan of the four real logs keeps the invariants, with no allocation after set-up") {
  const std::string dir = HALLUCINATE_SCAN_LOG_DIR;
  const Net& net = test::golden_network<DefaultSpec>();
  for (const Log& log : logs) {
    const std::string path = dir + "/" + log.file;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) {
      MESSAGE("skipped: " << path << " not found (no ../shared/data/real-scans, or the unpack fixture did not run)");
      continue;
    }
    std::fclose(f);
    INFO(log.file);
    // Set-up: read the text, configure from the first record's beam count.
    const std::vector<unsigned char> bytes = test::read_file(path);
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const formats::CarmenLog* known = formats::find_carmen_log(log.file);
    REQUIRE(known != nullptr);
    ScanGeometry g;
    REQUIRE(formats::flaser_geometry(log.beams, known->range_max, g).ok());
    Options o;
    o.sanitising = formats::carmen_sanitising(*known);
    auto h = std::make_unique<H>(net);
    auto ws = std::make_unique<H::Workspace>();
    const Status configured = h->configure(g, o);
    REQUIRE_MESSAGE(configured.ok(), configured.message());
    auto reader = std::make_unique<formats::CarmenReader<361>>(text);
    auto out = std::make_unique<std::array<float, 361 + 4>>();

    // Run: parse and process every record; from here on nothing may allocate.
    Violations v;
    SanitiseCounts counts;
    long closer = 0;
    const float s = net.max_range();
    const long before = allocations.load();
    while (reader->next()) {
      const formats::Flaser<361>& scan = reader->scan();
      if (scan.count != g.count) {
        ++v.length;
        continue;
      }
      out->fill(-5.0f);
      const Report rep = h->process(scan.ranges.data(), out->data(), *ws);
      counts += rep.input;
      closer += rep.closer;
      for (int j = 0; j < h->grid().beams; ++j) {
        const float x = ws->network_input()[j];
        v.input += !(x >= 0.0f && x <= 1.0f);  // false for NaN as well
      }
      for (int k = 0; k < g.count; ++k) {
        const float in = scan.ranges[std::size_t(k)], o_k = (*out)[std::size_t(k)];
        const float raw = ws->hallucinated()[k];
        v.raw += !(raw >= 0.0f && raw <= s);
        if (ws->states()[k] == BeamState::valid)
          v.farther += !(o_k <= in);
        else
          v.flagged += !(same_reading(o_k, in) || (std::isfinite(o_k) && o_k >= g.range_min && o_k < g.range_max));
      }
      for (std::size_t k = std::size_t(g.count); k < out->size(); ++k) v.length += (*out)[k] != -5.0f;
    }
    const long allocated = allocations.load() - before;
    CHECK(allocated == 0);
    REQUIRE_MESSAGE(reader->status().ok(), reader->status().message());
    CHECK(reader->scans() == log.scans);
    CHECK(counts.total() == long(log.scans) * log.beams);
    CHECK(v.input == 0);
    CHECK(v.raw == 0);
    CHECK(v.farther == 0);
    CHECK(v.flagged == 0);
    CHECK(v.length == 0);
    CHECK(counts.sentinel > 0);  // every log has no-return codes; they must be recognised
    std::printf("%-18s %4d scans x %3d beams: valid %6d, sentinel %5d, too far %4d, too close %4d, NaN %d; "
                "%ld beams nearer after fusion\n",
                log.file, reader->scans(), log.beams, counts.valid, counts.sentinel, counts.too_far,
                counts.too_close, counts.invalid, closer);
  }
}
