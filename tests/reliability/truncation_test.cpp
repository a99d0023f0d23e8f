// The default weights file cut at every byte offset, and every header byte flipped (each of its 8
// bits, and all 8 at once): each variant must load to a clean error status, or - for a flip the
// format cannot see, e.g. inside a free-form metadata string - to exactly the original network.
// Never to a silently different one.
#include <doctest/doctest.h>

#include <cstdlib>

#include "../support/checksum.hpp"
#include "sweep.hpp"

using namespace hallucinate;
using namespace hallucinate::reliability;

namespace {
// Every offset and every header byte by default. The coverage stage sets HALLUCINATE_SWEEP_STEP to
// visit every n-th only (coverage needs each path, not each offset, and -O0 with gcov is ~30x
// slower); the full sweeps run in the main suite and under ASan + UBSan.
std::size_t sweep_step() {
  const char* env = std::getenv("HALLUCINATE_SWEEP_STEP");
  const long n = env ? std::atol(env) : 1;
  return n > 1 ? static_cast<std::size_t>(n) : 1;
}
}  // namespace

TEST_CASE("every truncation of the default weights file gives a clean error") {
  Fixture fx;
  MESSAGE("file: " << fx.path << " (" << fx.bytes.size() << " bytes, header ends at " << fx.header_end << ")");
  const std::size_t step = sweep_step();
  const Tally t = sweep_cuts(fx, real_loader, step);
  report("cuts", t);
  CHECK(t.attempts == static_cast<long>((fx.bytes.size() + step - 1) / step));
  CHECK_MESSAGE(t.wrong_networks == 0, t.first_problem);
  CHECK_MESSAGE(t.dirty_failures == 0, t.first_problem);
  // Only cuts that keep every tensor byte (none, when the file ends at its last tensor) may load.
  if (step == 1) CHECK(t.identical_loads == static_cast<long>(fx.bytes.size() - fx.tensors_end));
}

TEST_CASE("every header bit flip gives a clean error or exactly the original network") {
  Fixture fx;
  const Tally t = sweep_flips(fx, real_loader, false, sweep_step());
  report("flips", t);
  CHECK(t.attempts > 8 * 9);
  CHECK_MESSAGE(t.wrong_networks == 0, t.first_problem);
  CHECK_MESSAGE(t.dirty_failures == 0, t.first_problem);
  CHECK(t.clean_failures > t.identical_loads);  // most flips must be caught, not just tolerated
}

// The sweeps can fail: loaders with plausible bugs are caught.
TEST_CASE("the sweeps catch a loader that reports success on a broken file") {
  Fixture fx;
  const Loader ignores_errors = [](const unsigned char* d, std::size_t n, Net& net) {
    (void)io::load_safetensors(d, n, net);
    return Status::success();
  };
  const Tally t = sweep_cuts(fx, ignores_errors, 997);
  CHECK(t.wrong_networks == t.attempts);
  const Tally f = sweep_flips(fx, ignores_errors, false, 37);
  CHECK(f.wrong_networks > 0);
}

TEST_CASE("the sweeps catch a loader that writes part of the network before failing") {
  Fixture fx;
  const Loader partial = [](const unsigned char* d, std::size_t n, Net& net) {
    const Status s = io::load_safetensors(d, n, net);
    if (!s) NetworkWriter::layer<3>(net).weight[7] = 0.5f;  // as if one tensor had been copied in early
    return s;
  };
  const Tally t = sweep_flips(fx, partial, false, 37);
  CHECK(t.fully_checked_failures > 0);
  CHECK(t.dirty_failures == t.fully_checked_failures);  // each fully compared failure is caught
}

TEST_CASE("the sweeps catch a loader that ignores a shape and reads the wrong bytes") {
  // A loader that trusts the spec's shape and the declared start offset, ignoring the declared end
  // (and the checksum): modelled by loading a file whose convs.0.weight starts 4 bytes later (same
  // size, so valid; checksum re-sealed), in place of a flip the real loader rejects. The result
  // differs, and the judge must say so.
  Fixture fx;
  io::SafetensorsView view;
  REQUIRE(view.open(fx.bytes.data(), fx.bytes.size()).ok());
  io::TensorInfo w;
  REQUIRE(view.find("convs.0.weight", w));
  const Loader trusts_start = [&](const unsigned char* d, std::size_t n, Net& net) {
    const Status s = io::load_safetensors(d, n, net);
    if (s.ok() || (s.code() != StatusCode::shape_mismatch && s.code() != StatusCode::bad_offsets &&
                   s.code() != StatusCode::checksum_mismatch))
      return s;
    Bytes shifted = fx.bytes;  // the bytes the lax loader would have used for the first layer
    std::memmove(shifted.data() + (w.data - fx.bytes.data()), w.data + 4, static_cast<std::size_t>(w.end - w.begin - 4));
    shifted = test::resealed(shifted);
    return io::load_safetensors(shifted.data(), shifted.size(), net);
  };
  const Tally t = sweep_flips(fx, trusts_start, false, 37);
  CHECK(t.wrong_networks > 0);
}
