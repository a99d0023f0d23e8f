// What the harnesses share: a property check that aborts (libFuzzer records the input as a crash;
// the ctest replay fails), and the clean-status rule of the loader.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <hallucinate/status.hpp>

#define HL_FUZZ_CHECK(cond)                                                                  \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "%s:%d: fuzz property violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

namespace hallucinate::fuzz {

// A failure a caller can act on: an error code and one non-empty line.
inline bool clean_error(const Status& s) {
  const char* m = s.message();
  return !s.ok() && m[0] != '\0' && std::strchr(m, '\n') == nullptr && std::strlen(m) < Status::capacity;
}

}  // namespace hallucinate::fuzz
