// libFuzzer harness: CARMEN logs (formats/carmen.hpp), FLASER records and their geometry, on
// arbitrary bytes. Properties: no crash or out-of-bounds read; each record has 1..Capacity ranges and
// its host name lies inside the input; the reader stops for good after false; an error is a clean
// one-line status; the geometry of any beam count is either a clean error or a consistent fan.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <hallucinate/formats/carmen.hpp>

#include "fuzz_check.hpp"

using namespace hallucinate;

namespace {

template <int Capacity>
void read_all(std::string_view text) {
  formats::CarmenReader<Capacity> reader(text);
  int scans = 0;
  while (reader.next()) {
    ++scans;
    const auto& s = reader.scan();
    HL_FUZZ_CHECK(s.count >= 1 && s.count <= Capacity);
    HL_FUZZ_CHECK(s.host.data() >= text.data() && s.host.data() + s.host.size() <= text.data() + text.size());
    scan::ScanGeometry g;
    const Status gs = formats::flaser_geometry(s.count, s.ranges[0], g);
    if (gs.ok()) {
      HL_FUZZ_CHECK(g.count == s.count && g.range_max == s.ranges[0]);
      HL_FUZZ_CHECK(std::isfinite(g.angle_min) && std::isfinite(g.angle_max) && g.angle_increment > 0);
    } else {
      HL_FUZZ_CHECK(fuzz::clean_error(gs));
    }
  }
  HL_FUZZ_CHECK(scans == reader.scans());
  HL_FUZZ_CHECK(!reader.next() && reader.scans() == scans);
  if (!reader.status().ok()) HL_FUZZ_CHECK(fuzz::clean_error(reader.status()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* input, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(input), size);
  read_all<4>(text);    // small: "n beams; this reader takes 1 to 4" is reachable
  read_all<361>(text);  // the default
  if (const auto* log = formats::find_carmen_log(text.substr(0, 64))) (void)formats::carmen_sanitising(*log);
  return 0;
}
