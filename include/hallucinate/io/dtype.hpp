// safetensors element types and their little-endian decoding to double.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

namespace hallucinate::io {

enum class DType { F64, F32, F16, BF16, I64, I32, I16, I8, U64, U32, U16, U8, BOOL, unknown };

inline DType dtype_from_name(std::string_view n) noexcept {
  if (n == "F64") return DType::F64;
  if (n == "F32") return DType::F32;
  if (n == "F16") return DType::F16;
  if (n == "BF16") return DType::BF16;
  if (n == "I64") return DType::I64;
  if (n == "I32") return DType::I32;
  if (n == "I16") return DType::I16;
  if (n == "I8") return DType::I8;
  if (n == "U64") return DType::U64;
  if (n == "U32") return DType::U32;
  if (n == "U16") return DType::U16;
  if (n == "U8") return DType::U8;
  if (n == "BOOL") return DType::BOOL;
  return DType::unknown;
}

inline std::size_t dtype_size(DType t) noexcept {
  switch (t) {
    case DType::F64: case DType::I64: case DType::U64: return 8;
    case DType::F32: case DType::I32: case DType::U32: return 4;
    case DType::F16: case DType::BF16: case DType::I16: case DType::U16: return 2;
    case DType::I8: case DType::U8: case DType::BOOL: return 1;
    default: return 0;
  }
}

inline bool dtype_is_float(DType t) noexcept {
  return t == DType::F64 || t == DType::F32 || t == DType::F16 || t == DType::BF16;
}

namespace detail {
inline std::uint64_t little_endian(const unsigned char* p, std::size_t n) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = n; i-- > 0;) v = (v << 8) | p[i];
  return v;
}
inline double half_to_double(std::uint16_t h) noexcept {
  const int sign = (h >> 15) & 1;
  const int exponent = (h >> 10) & 0x1F;
  const int mantissa = h & 0x3FF;
  double v;
  if (exponent == 0) {
    v = std::ldexp(static_cast<double>(mantissa), -24);  // subnormal
  } else if (exponent == 31) {
    v = mantissa == 0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  } else {
    v = std::ldexp(static_cast<double>(1024 + mantissa), exponent - 25);  // (1 + m/1024) * 2^(e-15)
  }
  return sign ? -v : v;
}
}  // namespace detail

// Element `index` of raw little-endian data of type t, as double (integers exactly up to 2^53).
inline double element_as_double(DType t, const unsigned char* data, std::size_t index) noexcept {
  const unsigned char* p = data + index * dtype_size(t);
  switch (t) {
    case DType::F64: {
      const std::uint64_t bits = detail::little_endian(p, 8);
      double v;
      std::memcpy(&v, &bits, 8);
      return v;
    }
    case DType::F32: {
      const std::uint32_t bits = static_cast<std::uint32_t>(detail::little_endian(p, 4));
      float v;
      std::memcpy(&v, &bits, 4);
      return v;
    }
    case DType::BF16: {
      const std::uint32_t bits = static_cast<std::uint32_t>(detail::little_endian(p, 2)) << 16;
      float v;
      std::memcpy(&v, &bits, 4);
      return v;
    }
    case DType::F16: return detail::half_to_double(static_cast<std::uint16_t>(detail::little_endian(p, 2)));
    case DType::I64: return static_cast<double>(static_cast<std::int64_t>(detail::little_endian(p, 8)));
    case DType::I32: return static_cast<double>(static_cast<std::int32_t>(detail::little_endian(p, 4)));
    case DType::I16: return static_cast<double>(static_cast<std::int16_t>(detail::little_endian(p, 2)));
    case DType::I8: return static_cast<double>(static_cast<std::int8_t>(p[0]));
    case DType::U64: return static_cast<double>(detail::little_endian(p, 8));
    case DType::U32: return static_cast<double>(detail::little_endian(p, 4));
    case DType::U16: return static_cast<double>(detail::little_endian(p, 2));
    case DType::U8: case DType::BOOL: return static_cast<double>(p[0]);
    default: return 0.0;
  }
}

}  // namespace hallucinate::io
