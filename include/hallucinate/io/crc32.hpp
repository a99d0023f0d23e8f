// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320: zlib.crc32's), slice-by-8 from constexpr tables; no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hallucinate::io {

namespace detail {
struct Crc32Tables {
  std::uint32_t t[8][256] = {};
  constexpr Crc32Tables() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (int s = 1; s < 8; ++s)
      for (int i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
  }
};
inline constexpr Crc32Tables crc32_tables{};
}  // namespace detail

// The CRC-32 of bytes[0, size) continuing from `crc`, the CRC of what came before (0 to start), as
// zlib.crc32(data, crc) does: crc32(b, n) == crc32(b + k, n - k, crc32(b, k)).
inline std::uint32_t crc32(const void* bytes, std::size_t size, std::uint32_t crc = 0) noexcept {
  const auto& t = detail::crc32_tables.t;
  const unsigned char* p = static_cast<const unsigned char*>(bytes);
  std::uint32_t c = ~crc;
  for (; size >= 8; size -= 8, p += 8) {
    const std::uint32_t lo = c ^ (static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                                  static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24);
    c = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][p[4]] ^
        t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
  }
  for (; size > 0; --size, ++p) c = t[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  return ~c;
}

}  // namespace hallucinate::io
