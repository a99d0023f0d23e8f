// The angle constants every part of the library uses (C++17 has no std::numbers).
#pragma once

namespace hallucinate {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;

}  // namespace hallucinate
