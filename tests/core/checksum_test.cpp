// The crc32 integrity checksum (io/crc32.hpp, io/metadata.hpp): io::crc32 is zlib's, the files the
// project writes (PyTorch's writer, the C++ trainer's writer, the shipped weights) carry it and it
// verifies, any flipped bit in the data section or in a metadata value is a clean error, a malformed
// value is a clean error, a file without it still loads, and verifying allocates nothing.
#include <doctest/doctest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/train/state_dict.hpp>

#include "../support/counting_new.hpp"
#include "../support/files.hpp"

using namespace hallucinate;
using Bytes = std::vector<unsigned char>;
using Net = Network<DefaultSpec>;

namespace {

Bytes golden_file(const char* name) { return test::read_file(test::golden(name)); }

std::string header_of(const Bytes& b) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | b[static_cast<std::size_t>(i)];
  return std::string(reinterpret_cast<const char*>(b.data() + 8), static_cast<std::size_t>(n));
}

Bytes with_header(const Bytes& b, const std::string& header) {
  const std::size_t old_length = header_of(b).size();
  Bytes out;
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(n >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), b.begin() + static_cast<long>(8 + old_length), b.end());
  return out;
}

// The raw crc32 value of a file ("" if it has none).
std::string stated_crc(const Bytes& b) {
  io::SafetensorsView view;
  REQUIRE(view.open(b.data(), b.size()).ok());
  std::string value;
  view.for_each_metadata([&](std::string_view k, std::string_view v) {
    if (k == "crc32") value = std::string(v);
  });
  return value;
}

// The header with the crc32 value replaced by `value` (raw JSON text between the quotes).
std::string with_crc_text(std::string h, const std::string& value) {
  const std::string key = "\"crc32\":\"";
  const std::size_t at = h.find(key);
  REQUIRE(at != std::string::npos);
  const std::size_t begin = at + key.size();
  return h.replace(begin, h.find('"', begin) - begin, value);
}

bool clean(const Status& s) {
  const std::string m = s.message();
  return !s.ok() && !m.empty() && m.find('\n') == std::string::npos && m.size() < Status::capacity;
}

// Loads into a fresh network; on failure the network must still be blank (unloaded, default range).
Status load_checked(const Bytes& b) {
  auto net = std::make_unique<Net>();
  const float range = net->max_range();
  const Status s = io::load_safetensors(b.data(), b.size(), *net);
  if (!s) CHECK_MESSAGE((!net->loaded() && net->max_range() == range), "a failed load changed the network");
  return s;
}

std::uint32_t hex_value(const std::string& text) {
  REQUIRE(text.size() == 8);
  return static_cast<std::uint32_t>(std::stoul(text, nullptr, 16));
}

}  // namespace

TEST_CASE("io::crc32 gives zlib.crc32's values, whole and in pieces") {
  const Bytes b = golden_file("crc32_vectors.safetensors");
  io::SafetensorsView view;
  REQUIRE(view.open(b.data(), b.size()).ok());
  io::TensorInfo t;
  REQUIRE(view.find("data", t));
  REQUIRE(t.dtype == io::DType::U8);
  int checked = 0;
  view.for_each_metadata([&](std::string_view key, std::string_view value) {
    if (key.substr(0, 4) != "crc_") return;
    const std::size_t n = std::stoul(std::string(key.substr(4)));
    REQUIRE(n <= t.end - t.begin);
    const std::uint32_t expected = hex_value(std::string(value));  // written by zlib in make_goldens.py
    CAPTURE(n);
    CHECK(io::crc32(t.data, n) == expected);
    for (std::size_t k : {std::size_t(0), std::size_t(1), n / 3, n / 2 + 1, n})
      if (k <= n) CHECK(io::crc32(t.data + k, n - k, io::crc32(t.data, k)) == expected);
    ++checked;
  });
  CHECK(checked >= 10);
}

TEST_CASE("files written by the PyTorch-side writer carry a crc32 that verifies") {
  for (const char* name : {"authors_add_g2.safetensors", "paper_none_g1_2.safetensors", "paper_add_g2_f64.safetensors",
                           "authors_add_g2_wf16.safetensors", "ring_authors_add_g2.safetensors",
                           "crc32_vectors.safetensors"}) {
    CAPTURE(std::string(name));
    const Bytes b = golden_file(name);
    io::SafetensorsView view;
    REQUIRE(view.open(b.data(), b.size()).ok());
    CHECK(view.metadata_count("crc32") == 1);
    CHECK(stated_crc(b).size() == 8);
    const Status s = io::verify_checksum(view);
    CHECK_MESSAGE(s.ok(), s.message());
  }
  const Status s = load_checked(golden_file("authors_add_g2.safetensors"));
  CHECK_MESSAGE(s.ok(), s.message());
}

TEST_CASE("the committed weights carry a crc32 that verifies") {
  const Bytes point = test::read_file(std::string(HALLUCINATE_SOURCE_DIR) + "/weights/point.safetensors");
  CHECK(stated_crc(point).size() == 8);
  const Status s = load_checked(point);
  CHECK_MESSAGE(s.ok(), s.message());
  // The shipped mixture, written by python/hallucinate_ref (tools/train/choose_risk.py), into its own spec.
  Bytes shipped = test::read_file(std::string(HALLUCINATE_SOURCE_DIR) + "/weights/default.safetensors");
  CHECK(stated_crc(shipped).size() == 8);
  auto net = std::make_unique<Network<DeepMixtureSpec>>();
  const Status m = io::load_safetensors(shipped.data(), shipped.size(), *net);
  CHECK_MESSAGE(m.ok(), m.message());
  shipped[shipped.size() / 2] ^= 0x10;  // one flipped bit in the data: the checksum refuses it
  CHECK(io::load_safetensors(shipped.data(), shipped.size(), *net).code() == StatusCode::checksum_mismatch);
}

TEST_CASE("a file written by the C++ trainer's writer carries a crc32 that verifies") {
  train::Parameters<DefaultSpec> p;
  for (std::size_t i = 0; i < p.values.size(); ++i) p.values[i] = 0.01f * static_cast<float>(i % 97) - 0.4f;
  p.batches_tracked = 12;
  train::Metadata meta = train::spec_metadata<DefaultSpec>(30.0);
  meta["crc32"] = "not mine";  // a value carried over from another file is replaced
  const Bytes b = train::state_dict_bytes(p, meta);
  CHECK(stated_crc(b).size() == 8);
  Status s = load_checked(b);
  CHECK_MESSAGE(s.ok(), s.message());
  // The writer's own CRC equals a fresh one over the file with the value zeroed.
  const std::string h = header_of(b);
  const Bytes zeroed = with_header(b, with_crc_text(h, "00000000"));
  CHECK(io::crc32(zeroed.data(), zeroed.size()) == hex_value(stated_crc(b)));
  // A damaged byte in the data section is caught.
  Bytes bad = b;
  bad[bad.size() - 100] ^= 0x10;
  CHECK(load_checked(bad).code() == StatusCode::checksum_mismatch);
  // And without the checksum: no crc32 entry, and it loads.
  const Bytes bare = train::safetensors_bytes(train::state_dict_tensors(p), meta, false);
  CHECK(stated_crc(bare).empty());
  s = load_checked(bare);
  CHECK_MESSAGE(s.ok(), s.message());
}

TEST_CASE("every bit flip in the data section is detected (every 61st byte, each bit in turn)") {
  const Bytes b = golden_file("authors_add_g2.safetensors");
  const std::size_t data_begin = 8 + header_of(b).size();
  Bytes v = b;
  long variants = 0, caught = 0;
  std::string first_problem;
  for (std::size_t at = data_begin; at < b.size(); at += 61) {
    const unsigned char mask = static_cast<unsigned char>(1u << (at % 8));
    v[at] = static_cast<unsigned char>(b[at] ^ mask);
    const Status s = load_checked(v);
    ++variants;
    if (s.code() == StatusCode::checksum_mismatch && clean(s)) ++caught;
    else if (first_problem.empty()) first_problem = "byte " + std::to_string(at) + ": " + s.message();
    v[at] = b[at];
  }
  MESSAGE(variants << " data-section flips, " << caught << " checksum mismatches");
  CHECK(variants > 7000);
  CHECK_MESSAGE(caught == variants, first_problem);

  // Control: the same kind of flip in the file written without the checksum loads (a different
  // network nobody notices), so it is the checksum that catches them.
  const Bytes bare = golden_file("authors_add_g2_nocrc.safetensors");
  Bytes w = bare;
  w[8 + header_of(bare).size() + 1000] ^= 0x01;
  CHECK(load_checked(w).ok());
}

TEST_CASE("every bit flip in every metadata value is detected") {
  for (const std::string name : {"authors_add_g2.safetensors", "authors_add_g2_wf16.safetensors"}) {
    CAPTURE(name);
    const Bytes b = golden_file(name.c_str());
    REQUIRE(load_checked(b).ok());  // so each failure below is the flip's
    io::SafetensorsView view;
    REQUIRE(view.open(b.data(), b.size()).ok());
    std::vector<std::pair<std::size_t, std::size_t>> values;  // [begin, end) of each raw value
    const char* base = reinterpret_cast<const char*>(b.data());
    view.for_each_metadata([&](std::string_view, std::string_view value) {
      values.emplace_back(static_cast<std::size_t>(value.data() - base),
                          static_cast<std::size_t>(value.data() - base) + value.size());
    });
    REQUIRE(values.size() > 10);
    Bytes v = b;
    long variants = 0, caught = 0;
    std::string first_problem;
    for (const auto& [begin, end] : values)
      for (std::size_t at = begin; at < end; ++at)
        for (int bit = 0; bit < 8; ++bit) {
          v[at] = static_cast<unsigned char>(b[at] ^ (1u << bit));
          const Status s = load_checked(v);
          ++variants;
          if (clean(s)) ++caught;
          else if (first_problem.empty()) first_problem = "byte " + std::to_string(at) + " bit " + std::to_string(bit) + " loaded";
          v[at] = b[at];
        }
    MESSAGE(name << ": " << variants << " metadata-value flips, " << caught << " clean errors");
    CHECK_MESSAGE(caught == variants, first_problem);
  }
}

TEST_CASE("a checksum mismatch names both values and says the file is damaged") {
  const Bytes b = golden_file("authors_add_g2.safetensors");
  Bytes bad = b;
  bad[bad.size() / 2] ^= 0x40;
  const Status s = load_checked(bad);
  CHECK(s.code() == StatusCode::checksum_mismatch);
  CHECK(clean(s));
  const std::string m = s.message();
  CHECK_MESSAGE(m.find("checksum mismatch: crc32 says " + stated_crc(b) + ", the file gives ") != std::string::npos, m);
  CHECK_MESSAGE(m.find("damaged") != std::string::npos, m);
  // The file loader names the file as well.
  const std::string path = test::golden("damaged_for_checksum_test.safetensors");
  test::write_file(path, bad);
  auto net = std::make_unique<Net>();
  const Status f = io::load_safetensors_file(path.c_str(), *net);
  std::remove(path.c_str());
  CHECK(f.code() == StatusCode::checksum_mismatch);
  CHECK(std::string(f.message()).find(path + ": weights file checksum mismatch") == 0);
  CHECK_FALSE(net->loaded());
}

TEST_CASE("a malformed crc32 value is a clean bad_metadata error") {
  const Bytes b = golden_file("authors_add_g2.safetensors");
  const std::string h = header_of(b);
  std::string upper = stated_crc(b);
  for (char& c : upper) c = static_cast<char>(c >= 'a' && c <= 'f' ? c - 32 : c);
  for (const std::string& value : {std::string("1234567"), std::string("123456789"), std::string(""),
                                   std::string("zzzzzzzz"), std::string("0x123456"), std::string(" 1234567"),
                                   std::string("\\u00311234567"), std::string(300, '0'), upper}) {
    CAPTURE(value);
    if (value == upper && upper == stated_crc(b)) continue;  // digits only: nothing to upper-case
    const Status s = load_checked(with_header(b, with_crc_text(h, value)));
    CHECK(s.code() == StatusCode::bad_metadata);
    CHECK(clean(s));
    CHECK(std::string(s.message()).find("crc32") != std::string::npos);
    CHECK(std::string(s.message()).find("8 lowercase hex digits") != std::string::npos);
  }
  // Not a string, and twice: bad_header, as for every metadata key.
  const std::string key = "\"crc32\":\"" + stated_crc(b) + "\"";
  const std::size_t at = h.find(key);
  REQUIRE(at != std::string::npos);
  std::string number = h;
  number.replace(at, key.size(), "\"crc32\":12345678");
  Status s = load_checked(with_header(b, number));
  CHECK(s.code() == StatusCode::bad_header);
  CHECK(clean(s));
  std::string twice = h;
  twice.insert(at, key + ",");
  s = load_checked(with_header(b, twice));
  CHECK(s.code() == StatusCode::bad_header);
  CHECK(std::string(s.message()).find("'crc32' appears 2 times") != std::string::npos);
}

TEST_CASE("a file without the checksum still loads, to the same network") {
  // The same model (make_goldens.py, seed 200) written three ways: sealed (F64 weights, the float32
  // values exactly), with metadata but no crc32, and with no metadata at all.
  auto sealed = std::make_unique<Net>(), bare = std::make_unique<Net>(), none = std::make_unique<Net>();
  const Bytes a = golden_file("authors_add_g2_wf64.safetensors");
  const Bytes c = golden_file("authors_add_g2_nocrc.safetensors");
  const Bytes n = golden_file("authors_add_g2_nometa.safetensors");
  CHECK(stated_crc(c).empty());
  CHECK(stated_crc(a).size() == 8);
  REQUIRE(io::load_safetensors(a.data(), a.size(), *sealed).ok());
  Status s = io::load_safetensors(c.data(), c.size(), *bare);
  CHECK_MESSAGE(s.ok(), s.message());
  s = io::load_safetensors(n.data(), n.size(), *none);
  CHECK_MESSAGE(s.ok(), s.message());
  auto ws = std::make_unique<Net::Workspace>();
  Net::Scan in{}, x{}, y{}, z{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.3f + 0.004f * static_cast<float>(i);
  sealed->infer(in, x, *ws);
  bare->infer(in, y, *ws);
  none->infer(in, z, *ws);
  CHECK(x == y);
  CHECK(x == z);
}

TEST_CASE("verifying the checksum and loading a sealed file allocate nothing") {
  const Bytes b = golden_file("authors_add_g2.safetensors");
  Bytes bad = b;
  bad[bad.size() - 1] ^= 0x01;
  auto net = std::make_unique<Net>();
  io::SafetensorsView view;
  const long before = test::allocations.load();
  const bool opened = view.open(b.data(), b.size()).ok();
  const Status v = io::verify_checksum(view);
  const Status good = io::load_safetensors(b.data(), b.size(), *net);
  const Status damaged = io::load_safetensors(bad.data(), bad.size(), *net);
  const long after = test::allocations.load();
  CHECK(opened);
  CHECK(v.ok());
  CHECK(good.ok());
  CHECK(damaged.code() == StatusCode::checksum_mismatch);
  CHECK(after == before);
}

TEST_CASE("seal_checksum refuses files it cannot seal") {
  Bytes c = golden_file("authors_add_g2_nocrc.safetensors");
  Status s = io::seal_checksum(c.data(), c.size());
  CHECK(s.code() == StatusCode::bad_argument);
  CHECK(clean(s));
  const Bytes b = golden_file("authors_add_g2.safetensors");
  Bytes longer = with_header(b, with_crc_text(header_of(b), "000000000"));
  s = io::seal_checksum(longer.data(), longer.size());
  CHECK(s.code() == StatusCode::bad_metadata);
  Bytes text = {'n', 'o'};
  CHECK_FALSE(io::seal_checksum(text.data(), text.size()).ok());
  // And a sealed file resealed is unchanged.
  Bytes again = b;
  REQUIRE(io::seal_checksum(again.data(), again.size()).ok());
  CHECK(again == b);
}

TEST_CASE("Checksum::required refuses a file without the crc32 entry with its own status, and nothing else") {
  const Bytes sealed = golden_file("authors_add_g2.safetensors");
  const Bytes bare = golden_file("authors_add_g2_nocrc.safetensors");
  const Bytes none = golden_file("authors_add_g2_nometa.safetensors");
  auto net = std::make_unique<Net>();
  // Without the entry: refused, clean, and the network untouched (still blank).
  for (const Bytes* b : {&bare, &none}) {
    const Status s = io::load_safetensors(b->data(), b->size(), *net, io::Checksum::required);
    CHECK(s.code() == StatusCode::checksum_missing);
    CHECK(clean(s));
    CHECK(std::string(s.message()).find("crc32") != std::string::npos);
    CHECK_FALSE(net->loaded());
  }
  // The default still loads them.
  CHECK(io::load_safetensors(bare.data(), bare.size(), *net).ok());
  // A sealed file loads when the checksum is required; a damaged one is still a mismatch.
  auto required = std::make_unique<Net>();
  CHECK(io::load_safetensors(sealed.data(), sealed.size(), *required, io::Checksum::required).ok());
  Bytes damaged = sealed;
  damaged[damaged.size() - 1] ^= 0x01;
  CHECK(io::load_safetensors(damaged.data(), damaged.size(), *required, io::Checksum::required).code() ==
        StatusCode::checksum_mismatch);
  // The gap it closes (docs/safety.md): one flipped bit in the key's name turns the check off by
  // default, but not when it is required.
  const std::string h = header_of(sealed);
  const std::size_t at = h.find("\"crc32\"");
  REQUIRE(at != std::string::npos);
  Bytes renamed = sealed;
  renamed[8 + at + 1] ^= 0x02;  // 'c' -> 'a': "arc32"
  auto loose = std::make_unique<Net>();
  CHECK(io::load_safetensors(renamed.data(), renamed.size(), *loose).ok());
  CHECK(io::load_safetensors(renamed.data(), renamed.size(), *required, io::Checksum::required).code() ==
        StatusCode::checksum_missing);
  // And the file loader passes the mode on, naming the file.
  const std::string path = test::golden("authors_add_g2_nocrc.safetensors");
  auto from_file = std::make_unique<Net>();
  const Status f = io::load_safetensors_file(path.c_str(), *from_file, io::Checksum::required);
  CHECK(f.code() == StatusCode::checksum_missing);
  CHECK(std::string(f.message()).find(path) != std::string::npos);
  CHECK_FALSE(from_file->loaded());
}
