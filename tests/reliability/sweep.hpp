// The machinery of the truncation and bit-flip sweeps: every variant of the default weights file is
// loaded into a blank network and judged against the original (see truncation_test.cpp).
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support.hpp"

namespace hallucinate::reliability {

using Bytes = std::vector<unsigned char>;
using Loader = std::function<Status(const unsigned char*, std::size_t, Net&)>;

struct Tally {
  long attempts = 0;
  long clean_failures = 0;   // not ok, one-line message, network untouched
  long identical_loads = 0;  // ok, and bit for bit the original network
  long wrong_networks = 0;   // ok, but a different network: the failure this test exists for
  long dirty_failures = 0;   // not ok, but the network was changed or the message is not clean
  long fully_checked_failures = 0;  // failures whose whole network was compared with the blank one
  std::string first_problem;
  void problem(const std::string& what) {
    if (first_problem.empty()) first_problem = what;
  }
};

// Everything the sweeps need: the bytes, the reference network, a blank one, and the target.
struct Fixture {
  std::string path = default_weights_path();
  Bytes bytes = test::read_file(path);
  std::unique_ptr<Net> reference = std::make_unique<Net>();
  std::unique_ptr<Net> blank = std::make_unique<Net>();
  std::unique_ptr<Net> target = std::make_unique<Net>();
  std::size_t header_end = 0;   // 8 + header length
  std::size_t tensors_end = 0;  // one past the last tensor byte: shorter cuts lose data
  Fixture() {
    REQUIRE_MESSAGE(io::load_safetensors(bytes.data(), bytes.size(), *reference).ok(), path);
    std::uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | bytes[static_cast<std::size_t>(i)];
    header_end = 8 + static_cast<std::size_t>(n);
    io::SafetensorsView view;
    REQUIRE(view.open(bytes.data(), bytes.size()).ok());
    view.for_each_tensor([&](const io::TensorInfo& t) {
      tensors_end = std::max(tensors_end, header_end + static_cast<std::size_t>(t.end));
      return true;
    });
  }
};

// Loads one variant into the (blank) target and files the outcome. A full "network untouched"
// comparison costs 440 KB of reads, so failures get it only when `full_check` is set; loaded() and
// max_range() are checked on every failure.
inline void judge(Fixture& fx, Tally& tally, const Loader& load, const unsigned char* data, std::size_t size,
                  bool full_check, const std::string& what) {
  ++tally.attempts;
  const Status s = load(data, size, *fx.target);
  if (s.ok()) {
    if (same_network(*fx.target, *fx.reference)) {
      ++tally.identical_loads;
    } else {
      ++tally.wrong_networks;
      tally.problem(what + " loaded to a different network");
    }
    *fx.target = *fx.blank;
    return;
  }
  tally.fully_checked_failures += full_check;
  const bool untouched = !fx.target->loaded() && fx.target->max_range() == fx.blank->max_range() &&
                         (!full_check || same_network(*fx.target, *fx.blank));
  if (clean_error(s) && untouched) {
    ++tally.clean_failures;
  } else {
    ++tally.dirty_failures;
    tally.problem(what + ": " + s.message() + (untouched ? "" : " (and the network was changed)"));
    *fx.target = *fx.blank;
  }
}

// Cut at every offset 0 .. size-1 (or every `step`-th). Where the loader reads before it has checked
// every offset against the size (the header, and 4 KiB beyond for good measure) each cut is an
// exact-size heap copy, so AddressSanitizer sees any read past the cut; further in, a view of the
// original buffer keeps the sweep to seconds (every 4099th cut is still copied).
inline Tally sweep_cuts(Fixture& fx, const Loader& load, std::size_t step = 1) {
  Tally tally;
  const std::size_t copied_below = fx.header_end + 4096;
  for (std::size_t cut = 0; cut < fx.bytes.size(); cut += step) {
    const bool exact = cut < copied_below || cut % 4099 == 0;
    const bool full_check = cut < fx.header_end || cut % 1021 == 0;
    const std::string what = "cut at " + std::to_string(cut);
    if (exact) {
      std::unique_ptr<unsigned char[]> copy(new unsigned char[cut > 0 ? cut : 1]);
      std::memcpy(copy.get(), fx.bytes.data(), cut);
      judge(fx, tally, load, copy.get(), cut, full_check, what);
    } else {
      judge(fx, tally, load, fx.bytes.data(), cut, full_check, what);
    }
  }
  return tally;
}

// The byte ranges of the runtime settings (max_range, bn_eps: key and value) in the metadata. They
// have no redundancy anywhere in the file, so a flip there can give a different valid file; the
// known gap is tested separately (known_gaps_test.cpp) and excluded from the strict sweep.
inline std::vector<std::pair<std::size_t, std::size_t>> settings_ranges(const Bytes& b) {
  io::SafetensorsView view;
  REQUIRE(view.open(b.data(), b.size()).ok());
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  const char* base = reinterpret_cast<const char*>(b.data());
  view.for_each_metadata([&](std::string_view key, std::string_view value) {
    if (key == "max_range" || key == "bn_eps") {
      ranges.emplace_back(static_cast<std::size_t>(key.data() - base), static_cast<std::size_t>(key.data() - base) + key.size());
      ranges.emplace_back(static_cast<std::size_t>(value.data() - base),
                          static_cast<std::size_t>(value.data() - base) + value.size());
    }
  });
  return ranges;
}

inline bool in_ranges(std::size_t at, const std::vector<std::pair<std::size_t, std::size_t>>& ranges) {
  for (const auto& r : ranges)
    if (at >= r.first && at < r.second) return true;
  return false;
}

// Every header byte (the 8 length bytes included; or every `step`-th) with each single bit flipped,
// and inverted. `only_settings` selects the complement: the runtime-settings bytes alone. Every
// success and every 16th failure gets the full network comparison.
inline Tally sweep_flips(Fixture& fx, const Loader& load, bool only_settings, std::size_t step = 1) {
  Tally tally;
  const auto settings = settings_ranges(fx.bytes);
  Bytes b = fx.bytes;
  for (std::size_t at = 0; at < fx.header_end; at += step) {
    if (in_ranges(at, settings) != only_settings) continue;
    for (int mask : {1, 2, 4, 8, 16, 32, 64, 128, 255}) {
      b[at] = static_cast<unsigned char>(fx.bytes[at] ^ mask);
      std::ostringstream what;
      what << "byte " << at << " ('" << static_cast<char>(fx.bytes[at]) << "') ^ 0x" << std::hex << mask;
      judge(fx, tally, load, b.data(), b.size(), tally.attempts % 16 == 0, what.str());
      b[at] = fx.bytes[at];
    }
  }
  return tally;
}

inline Status real_loader(const unsigned char* d, std::size_t n, Net& net) { return io::load_safetensors(d, n, net); }

inline void report(const std::string& name, const Tally& t) {
  MESSAGE(name << ": " << t.attempts << " variants, " << t.clean_failures << " clean errors, " << t.identical_loads
                << " identical loads, " << t.wrong_networks << " wrong networks, " << t.dirty_failures
                << " dirty failures (" << t.fully_checked_failures << " failures fully compared)");
}

}  // namespace hallucinate::reliability
