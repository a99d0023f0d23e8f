// libFuzzer harness: the authors' text scan format (formats/text.hpp) on arbitrary bytes.
// Input byte 0: the expected beam count (0: take the first scan's); the rest is the text.
// Properties: no crash or out-of-bounds read; every scan has 1..Capacity ranges, all scans the same
// count; the reader stops for good after false; an error is a clean one-line status naming the line.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include <hallucinate/formats/text.hpp>

#include "fuzz_check.hpp"

using namespace hallucinate;

namespace {

template <int Capacity>
void read_all(std::string_view text, int beams) {
  formats::TextScanReader<Capacity> reader(text, beams);
  int scans = 0, first = -1;
  while (reader.next()) {
    ++scans;
    HL_FUZZ_CHECK(reader.count() >= 0 && reader.count() <= Capacity);
    if (first < 0) first = reader.count();
    HL_FUZZ_CHECK(reader.count() == (beams > 0 ? beams : first));
    volatile float sink = 0;
    for (int i = 0; i < reader.count(); ++i) sink = sink + reader.ranges()[i];
  }
  HL_FUZZ_CHECK(scans == reader.scans());
  HL_FUZZ_CHECK(!reader.next() && reader.scans() == scans);  // stays at the end / the error
  if (!reader.status().ok()) {
    HL_FUZZ_CHECK(fuzz::clean_error(reader.status()));
    HL_FUZZ_CHECK(std::strncmp(reader.status().message(), "line ", 5) == 0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* input, std::size_t size) {
  if (size == 0) return 0;
  const int beams = input[0] % 9;  // small counts, so the fuzzer meets both match and mismatch
  const std::string_view text(reinterpret_cast<const char*>(input + 1), size - 1);
  read_all<8>(text, beams);     // a small capacity: the "more than N ranges" path is reachable
  read_all<361>(text, 0);       // the size real logs need
  return 0;
}
