// Names the libraries link against but this firmware must never run. newlib's vsnprintf (Status
// messages) names realloc and free for strings it grows, which printing into a fixed buffer never does;
// libstdc++'s string_view::substr names its out_of_range throw for positions past the end, which the
// parsers never pass, and its from_chars(double) names abort for broken internal invariants. Defined
// here, each ends the run as a failure if ever reached, and newlib's heap (malloc, _sbrk) and its
// abort (which raises a signal through a malloc'd table) stay out of the link (no_heap.cmake checks).
#include <cstddef>
#include <string_view>

#include "semihosting.hpp"

namespace {
[[noreturn]] void unreachable(const char* what) noexcept {
  mcu::semihosting::write(what);
  mcu::semihosting::exit(4);
}
}  // namespace

struct _reent;
extern "C" void* _malloc_r(_reent*, std::size_t) { unreachable("hallucinate-m7: malloc called\n"); }
extern "C" void* _realloc_r(_reent*, void*, std::size_t) { unreachable("hallucinate-m7: realloc called\n"); }
extern "C" void _free_r(_reent*, void*) { unreachable("hallucinate-m7: free called\n"); }

extern "C" void abort() { unreachable("hallucinate-m7: abort called\n"); }

void std::__throw_out_of_range_fmt(const char*, ...) { unreachable("hallucinate-m7: out_of_range\n"); }
