// libFuzzer harness: the safetensors view and the network loader on arbitrary bytes.
// Input byte 0 chooses the mode:
//   even: the rest is a whole file, loaded into the default network and into a tiny one (whose
//         valid files are a few hundred bytes, so the fuzzer can reach a successful load);
//   odd:  the rest is the JSON header of a default-network file; the harness adds the length prefix
//         and a fixed, valid data section, so header mutations reach metadata checks and folding.
// Properties: no crash or out-of-bounds read (ASan), no UB (UBSan); a failure is a clean status that
// leaves the network unloaded; a success gives a network whose outputs are finite and in range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <ratio>
#include <vector>

#include <hallucinate/hallucinate.hpp>

#include "fuzz_check.hpp"

using namespace hallucinate;

namespace {

// depth 1: Conv1d 1 -> 2 and ConvTranspose1d 2 -> 1 on 8 beams.
using TinySpec = Spec<8, Channels<2>, EncoderPaddings<2>, DecoderPaddings<2>, OutputPaddings<1>, 5, 2, Skip::add, std::ratio<2>, float>;

// The default network's data section size: folded-away BatchNorm tensors included (4 x out_channels
// floats and one I64 counter per layer), as the trainer's files lay them out.
constexpr std::size_t default_data_size() {
  std::size_t floats = static_cast<std::size_t>(DefaultSpec::parameters());
  for (int l = 0; l < DefaultSpec::layers; ++l) floats += 4 * static_cast<std::size_t>(DefaultSpec::out_channels(l));
  return 4 * floats + 8 * static_cast<std::size_t>(DefaultSpec::layers);
}

// Small positive floats (a positive running_var included), so a well-formed header loads.
const std::vector<unsigned char>& default_data() {
  static const std::vector<unsigned char> data = [] {
    std::vector<unsigned char> d(default_data_size());
    for (std::size_t i = 0; i + 4 <= d.size(); i += 4) {
      const float v = 0.01f + 0.09f * static_cast<float>((i * 2654435761u >> 8) % 1024) / 1024.0f;
      std::memcpy(d.data() + i, &v, 4);
    }
    return d;
  }();
  return data;
}

// Reads every element of every tensor and every metadata entry of a valid view: ASan checks that
// each lies inside the input.
void exercise_view(const unsigned char* data, std::size_t size) {
  io::SafetensorsView view;
  const Status s = view.open(data, size);
  if (!s) {
    HL_FUZZ_CHECK(fuzz::clean_error(s));
    HL_FUZZ_CHECK(!view.valid());
    return;
  }
  std::size_t tensors = 0;
  volatile double sink = 0;
  view.for_each_tensor([&](const io::TensorInfo& t) {
    ++tensors;
    HL_FUZZ_CHECK(t.data >= data && t.data + (t.end - t.begin) <= data + size);
    const std::uint64_t n = t.elements();
    for (std::uint64_t i = 0; i < n; ++i) sink = sink + t.value(static_cast<std::size_t>(i));
    return true;
  });
  HL_FUZZ_CHECK(tensors == view.tensor_count());
  view.for_each_metadata([&](std::string_view key, std::string_view value) {
    char text[512];
    std::size_t length = 0;
    if (json::decode_string(key, text, sizeof text, length)) HL_FUZZ_CHECK(length < sizeof text && text[length] == '\0');
    if (json::decode_string(value, text, sizeof text, length)) HL_FUZZ_CHECK(length < sizeof text && text[length] == '\0');
  });
  char value[64];
  std::size_t length = 0;
  (void)view.metadata("max_range", value, sizeof value, length);
  io::TensorInfo info;
  (void)view.find("convs.0.weight", info);
}

// Loads into a blank network; afterwards the network is blank again for the next input.
template <class S>
void load_and_check(const unsigned char* data, std::size_t size) {
  using Net = Network<S>;
  static Net* const blank = new Net();
  static Net* const net = new Net();
  static typename Net::Workspace* const ws = new typename Net::Workspace();
  const Status s = io::load_safetensors(data, size, *net);
  if (!s) {
    HL_FUZZ_CHECK(fuzz::clean_error(s));
    HL_FUZZ_CHECK(!net->loaded() && net->max_range() == blank->max_range());
    return;
  }
  HL_FUZZ_CHECK(net->loaded());
  using T = typename S::scalar;
  for (T fill : {T(0), T(0.25), T(1), std::numeric_limits<T>::quiet_NaN()}) {
    typename Net::Scan in, out;
    in.fill(fill);
    net->infer(in, out, *ws);
    for (T v : out) HL_FUZZ_CHECK(std::isfinite(v) && v >= T(0) && v <= T(1));
    for (auto& x : in) x = fill * net->max_range();
    net->hallucinate(in, out, *ws);
    for (T v : out) HL_FUZZ_CHECK(std::isfinite(v) && v >= T(0) && v <= net->max_range());
  }
  *net = *blank;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* input, std::size_t size) {
  if (size == 0) return 0;
  const bool header_mode = input[0] & 1;
  const unsigned char* rest = input + 1;
  const std::size_t n = size - 1;
  if (!header_mode) {
    exercise_view(rest, n);
    load_and_check<TinySpec>(rest, n);
    load_and_check<DefaultSpec>(rest, n);
    return 0;
  }
  const std::vector<unsigned char>& tail = default_data();
  std::vector<unsigned char> file(8 + n + tail.size());
  for (int i = 0; i < 8; ++i) file[static_cast<std::size_t>(i)] = static_cast<unsigned char>(static_cast<std::uint64_t>(n) >> (8 * i));
  if (n > 0) std::memcpy(file.data() + 8, rest, n);
  std::memcpy(file.data() + 8 + n, tail.data(), tail.size());
  load_and_check<DefaultSpec>(file.data(), file.size());
  return 0;
}
