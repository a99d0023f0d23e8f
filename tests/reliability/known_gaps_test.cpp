// Known gaps in the core: each test states the promise the library should keep and currently fails
// it. They are marked doctest::should_fail() so the suite passes while the gap is open, and the
// marker turns the test red as soon as the core is fixed - then delete the marker (and move the
// promise in docs/safety.md from "not yet guaranteed" to "guaranteed").
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "../support/checksum.hpp"
#include "sweep.hpp"

using namespace hallucinate;
using namespace hallucinate::reliability;

namespace {

std::string header_of(const Bytes& b) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | b[static_cast<std::size_t>(i)];
  return std::string(reinterpret_cast<const char*>(b.data() + 8), static_cast<std::size_t>(n));
}

// The file with a new JSON header and its data section unchanged, its checksum re-sealed (so the
// tests below reach the check they are about).
Bytes with_header(const Bytes& b, const std::string& header) {
  const std::size_t data_begin = 8 + header_of(b).size();
  Bytes out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(static_cast<std::uint64_t>(header.size()) >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), b.begin() + static_cast<long>(data_begin), b.end());
  return test::resealed(out);
}

// The header with metadata key `key` set to `value` (added if absent).
std::string with_metadata(std::string h, const std::string& key, const std::string& value) {
  const std::string quoted = "\"" + key + "\":\"";
  const std::size_t at = h.find(quoted);
  if (at == std::string::npos) {
    const std::size_t meta = h.find("\"__metadata__\":{");
    REQUIRE(meta != std::string::npos);
    return h.insert(meta + 16, quoted + value + "\",");
  }
  const std::size_t begin = at + quoted.size();
  return h.replace(begin, h.find('"', begin) - begin, value);
}

}  // namespace

// Gap 1 (fixed: the crc32 metadata checksum, io/metadata.hpp). The format has no checksum, and
// max_range and bn_eps are free numbers: flipping one bit of "30.0" gives "31.0", a valid file whose
// network scales every output by 31/30. The shipped file now carries a CRC-32 of all its bytes, which
// the loader verifies, so every such flip is a clean error (or, in the key, an identical network).
TEST_CASE("a bit flip in the max_range or bn_eps metadata is detected") {
  Fixture fx;
  const Tally t = sweep_flips(fx, real_loader, true);
  report("flips in the runtime settings", t);
  REQUIRE(t.attempts > 0);
  CHECK_MESSAGE(t.wrong_networks == 0, t.first_problem);
}

// Gap 2 (fixed: the loader checks the value in the scalar type). max_range was checked finite and positive as a double, then cast to float: "1e300" becomes
// +inf, and hallucinate() then returns inf or NaN for every beam. The loader must reject a
// max_range the scalar type cannot hold (or the output must stay finite).
TEST_CASE("a max_range the scalar type cannot hold is rejected") {
  const Bytes b = test::read_file(default_weights_path());
  const Bytes huge = with_header(b, with_metadata(header_of(b), "max_range", "1e300"));
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<Net::Workspace>();
  const Status s = io::load_safetensors(huge.data(), huge.size(), *net);
  if (s.ok()) {
    Net::Scan in{}, out{};
    in.fill(2.0f);
    net->hallucinate(in, out, *ws);
    bool finite = true;
    for (float v : out) finite = finite && std::isfinite(v) && v >= 0 && v <= net->max_range();
    CHECK_MESSAGE(finite, "load said ok, max_range() = " << net->max_range() << ", out[0] = " << out[0]);
  }
  CHECK_FALSE(s.ok());
}

// Gap 3 (fixed: a known key too long is bad_metadata). A metadata value longer than the loader's
// buffer (1024 bytes) was treated as absent, so a spec
// setting that contradicts the network is silently skipped: here beams "128" (the paper's N) padded
// with spaces loads into the authors' N = 126 network. It must be bad_metadata.
TEST_CASE("an over-long metadata value is an error, not an absent key") {
  const Bytes b = test::read_file(default_weights_path());
  const Bytes padded = with_header(b, with_metadata(header_of(b), "beams", "128" + std::string(1100, ' ')));
  auto net = std::make_unique<Net>();
  const Status s = io::load_safetensors(padded.data(), padded.size(), *net);
  CHECK_MESSAGE(!s.ok(), "an N = 128 file loaded into an N = 126 network");
}

// Gap 4 (fixed: a known key twice is bad_header). Duplicate metadata keys are accepted and the first one wins; Python's json (and so any
// PyTorch-side tool reading the same header) takes the last. A duplicate key must be bad_header.
TEST_CASE("a duplicated metadata key is an error") {
  const Bytes b = test::read_file(default_weights_path());
  std::string h = header_of(b);
  const std::size_t meta = h.find("\"__metadata__\":{");
  REQUIRE(meta != std::string::npos);
  h.insert(meta + 16, "\"max_range\":\"12.0\",");  // before the file's own max_range
  const Bytes dup = with_header(b, h);
  auto net = std::make_unique<Net>();
  const Status s = io::load_safetensors(dup.data(), dup.size(), *net);
  CHECK_MESSAGE(!s.ok(), "loaded with max_range() = " << net->max_range());
}

// The controls: the same edits with in-range values are accepted, so the tests above fail for the
// stated reason and not because the edited file is broken in some other way.
TEST_CASE("controls: the same edits with ordinary values load") {
  const Bytes b = test::read_file(default_weights_path());
  auto net = std::make_unique<Net>();
  const Bytes ranged = with_header(b, with_metadata(header_of(b), "max_range", "12.5"));
  REQUIRE(io::load_safetensors(ranged.data(), ranged.size(), *net).ok());
  CHECK(net->max_range() == 12.5f);
  const Bytes beams = with_header(b, with_metadata(header_of(b), "beams", "128"));
  CHECK(io::load_safetensors(beams.data(), beams.size(), *net).code() == StatusCode::metadata_mismatch);
  const Bytes short_pad = with_header(b, with_metadata(header_of(b), "beams", "128" + std::string(100, ' ')));
  CHECK(io::load_safetensors(short_pad.data(), short_pad.size(), *net).code() == StatusCode::metadata_mismatch);
}
