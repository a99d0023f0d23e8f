// Every way a weights file can be wrong gives a status with a one-line message, and leaves the
// network as it was.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/train/state_dict.hpp>

#include "../support/checksum.hpp"
#include "../support/files.hpp"

using namespace hallucinate;
using Bytes = std::vector<unsigned char>;
using Net = Network<DefaultSpec>;

namespace {

Bytes good_file() { return test::read_file(test::golden("authors_add_g2.safetensors")); }

std::string header_of(const Bytes& b) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | b[static_cast<std::size_t>(i)];
  return std::string(reinterpret_cast<const char*>(b.data() + 8), static_cast<std::size_t>(n));
}

// The same file with a new JSON header (the data section kept as it is), its checksum re-sealed.
Bytes with_header(const Bytes& b, const std::string& header) {
  const std::size_t old_length = header_of(b).size();
  Bytes out;
  out.reserve(8 + header.size() + b.size());
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(n >> (8 * i)));
  for (char c : header) out.push_back(static_cast<unsigned char>(c));
  out.insert(out.end(), b.begin() + static_cast<long>(8 + old_length), b.end());
  return test::resealed(out);
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, "golden header lacks " << from);
  return s.replace(at, from.size(), to);
}

// The text of one tensor's entry, "name":{...}.
std::string entry(const std::string& header, const std::string& name) {
  const std::size_t at = header.find("\"" + name + "\":{");
  REQUIRE(at != std::string::npos);
  return header.substr(at, header.find('}', at) - at + 1);
}

// Overwrites element `index` of a float32 tensor in the data section (checksum re-sealed).
Bytes with_value(Bytes b, const char* tensor, std::size_t index, float value) {
  io::SafetensorsView file;
  REQUIRE(file.open(b.data(), b.size()).ok());
  io::TensorInfo t;
  REQUIRE(file.find(tensor, t));
  REQUIRE(t.dtype == io::DType::F32);
  const std::size_t at = static_cast<std::size_t>(t.data - b.data()) + 4 * index;
  std::uint32_t bits;
  std::memcpy(&bits, &value, 4);
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<unsigned char>(bits >> (8 * i));
  return test::resealed(b);
}

template <class S = DefaultSpec>
Status load(const Bytes& b) {
  auto net = std::make_unique<Network<S>>();
  return io::load_safetensors(b.data(), b.size(), *net);
}

void expect(const Status& s, StatusCode code, std::initializer_list<const char*> words) {
  CHECK_FALSE(s.ok());
  CHECK(s.code() == code);
  const std::string m = s.message();
  CHECK(m.find('\n') == std::string::npos);
  CHECK(m.size() < Status::capacity);
  for (const char* w : words) CHECK_MESSAGE(m.find(w) != std::string::npos, "message '" << m << "' lacks '" << std::string(w) << "'");
}

}  // namespace

TEST_CASE("the good golden file loads") {
  const Status s = load(good_file());
  CHECK_MESSAGE(s.ok(), s.message());
}

TEST_CASE("missing and unreadable files") {
  auto net = std::make_unique<Net>();
  expect(io::load_safetensors_file("/nonexistent/dir/model.safetensors", *net), StatusCode::file_error,
         {"/nonexistent/dir/model.safetensors", "No such file"});
  expect(io::load_safetensors_file("/", *net), StatusCode::file_error, {"'/'"});
  expect(io::load_safetensors(nullptr, 10, *net), StatusCode::bad_argument, {"null"});
  CHECK_FALSE(net->loaded());
}

TEST_CASE("truncated files and a header length past the end") {
  const Bytes b = good_file();
  expect(load(Bytes(b.begin(), b.begin() + 5)), StatusCode::truncated, {"5 bytes"});
  const std::size_t header_end = 8 + header_of(b).size();
  expect(load(Bytes(b.begin(), b.begin() + static_cast<long>(header_end - 1))), StatusCode::truncated, {"header length"});
  expect(load(Bytes(b.begin(), b.end() - 1)), StatusCode::truncated, {"run past", "truncated"});
  expect(load(Bytes(b.begin(), b.begin() + static_cast<long>(header_end + 100))), StatusCode::truncated, {"run past"});
  Bytes huge = b;
  for (int i = 0; i < 8; ++i) huge[static_cast<std::size_t>(i)] = 0xFF;
  expect(load(huge), StatusCode::truncated, {"header length 18446744073709551615"});
}

TEST_CASE("malformed JSON headers") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  expect(load(with_header(b, "[" + h.substr(1))), StatusCode::bad_header, {"'{'"});
  // Cut inside a tensor name (not at half the length: where that falls depends on the metadata).
  expect(load(with_header(b, h.substr(0, h.find("\"convs.3.weight\"") + 5))), StatusCode::bad_header, {"malformed", "byte"});
  expect(load(with_header(b, replace_once(h, "\"dtype\":", "\"dtype\""))), StatusCode::bad_header, {"':'"});
  expect(load(with_header(b, replace_once(h, "\"shape\":[", "\"shape\":[-"))), StatusCode::bad_header, {"integer"});
  expect(load(with_header(b, h + "}")), StatusCode::bad_header, {"after the closing"});
  expect(load(with_header(b, std::string(200, '[') + h)), StatusCode::bad_header, {"'{'"});
  std::string deep = "{\"__x\":{\"dtype\":\"F32\",\"shape\":[0],\"data_offsets\":[0,0],\"k\":" + std::string(500, '[');
  expect(load(with_header(b, deep)), StatusCode::bad_header, {"too deep"});
}

TEST_CASE("unknown and non-float dtypes") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  const std::string e = entry(h, "convs.0.bias");
  expect(load(with_header(b, replace_once(h, e, replace_once(e, "F32", "F99")))), StatusCode::unsupported_dtype,
         {"convs.0.bias", "F99"});
  expect(load(with_header(b, replace_once(h, e, replace_once(e, "F32", "I32")))), StatusCode::unsupported_dtype,
         {"convs.0.bias", "I32"});
}

TEST_CASE("missing, unexpected and duplicated tensors") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  const std::string var = entry(h, "bns.3.running_var");
  expect(load(with_header(b, replace_once(h, var + ",", ""))), StatusCode::missing_tensor, {"bns.3.running_var", "missing"});
  expect(load(with_header(b, replace_once(h, "bns.3.running_var", "bns.3.running_vax"))), StatusCode::unexpected_tensor,
         {"bns.3.running_vax"});
  expect(load(with_header(b, replace_once(h, "convs.7.bias", "convs.8.bias"))), StatusCode::unexpected_tensor,
         {"convs.8.bias", "8 layers"});
  expect(load(with_header(b, replace_once(h, var, var + "," + var))), StatusCode::duplicate_tensor,
         {"bns.3.running_var", "twice"});
  // num_batches_tracked is optional and ignored.
  const std::string count = entry(h, "bns.0.num_batches_tracked");
  const Status s = load(with_header(b, replace_once(h, count + ",", "")));
  CHECK_MESSAGE(s.ok(), s.message());
}

TEST_CASE("a wrong shape names the tensor and both shapes") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  expect(load(with_header(b, replace_once(h, "\"shape\":[16,1,5]", "\"shape\":[16,5,1]"))), StatusCode::shape_mismatch,
         {"convs.0.weight", "[16, 5, 1]", "[16, 1, 5]"});
  // A model of other channel widths does not fit: its first tensor with another shape is named.
  const std::string e = entry(h, "convs.3.weight");
  expect(load(with_header(b, replace_once(h, e, replace_once(e, "[128,64,5]", "[64,128,5]")))), StatusCode::shape_mismatch,
         {"convs.3.weight", "[64, 128, 5]", "[128, 64, 5]"});
}

TEST_CASE("overlapping and out-of-range offsets") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  io::SafetensorsView file;
  REQUIRE(file.open(b.data(), b.size()).ok());
  io::TensorInfo bias, weight;
  REQUIRE(file.find("bns.0.bias", bias));
  REQUIRE(file.find("bns.0.weight", weight));
  auto offsets = [](const io::TensorInfo& t) {
    return "[" + std::to_string(t.begin) + "," + std::to_string(t.end) + "]";
  };
  const std::string e = entry(h, "bns.0.bias");
  expect(load(with_header(b, replace_once(h, e, replace_once(e, offsets(bias), offsets(weight))))), StatusCode::bad_offsets,
         {"overlap"});
  const std::size_t data = b.size() - 8 - h.size();
  const std::string past = "[" + std::to_string(data) + "," + std::to_string(data + 64) + "]";
  expect(load(with_header(b, replace_once(h, e, replace_once(e, offsets(bias), past)))), StatusCode::truncated,
         {"bns.0.bias", "run past"});
  const std::string reversed = "[" + std::to_string(bias.end) + "," + std::to_string(bias.begin) + "]";
  expect(load(with_header(b, replace_once(h, e, replace_once(e, offsets(bias), reversed)))), StatusCode::bad_offsets,
         {"bns.0.bias"});
  const std::string short_range = "[" + std::to_string(bias.begin) + "," + std::to_string(bias.end - 4) + "]";
  expect(load(with_header(b, replace_once(h, e, replace_once(e, offsets(bias), short_range)))), StatusCode::bad_offsets,
         {"bns.0.bias", "64 bytes"});
}

TEST_CASE("non-finite weights and negative variances") {
  const Bytes b = good_file();
  expect(load(with_value(b, "convs.2.weight", 17, std::numeric_limits<float>::quiet_NaN())), StatusCode::bad_value,
         {"convs.2.weight", "element 17", "NaN"});
  expect(load(with_value(b, "bns.5.bias", 3, std::numeric_limits<float>::infinity())), StatusCode::bad_value,
         {"bns.5.bias", "infinite"});
  expect(load(with_value(b, "bns.1.running_var", 0, -0.25f)), StatusCode::bad_value, {"bns.1.running_var", "negative"});
}

TEST_CASE("metadata that contradicts the spec, and unparsable metadata") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  expect(load<PaperSpec<>>(b), StatusCode::metadata_mismatch, {"beams", "126", "128"});
  expect(load<AuthorsSpec<Skip::none>>(b), StatusCode::metadata_mismatch, {"skip", "add", "none"});
  expect(load<AuthorsSpec<Skip::add, std::ratio<1, 2>>>(b), StatusCode::metadata_mismatch, {"gamma", "1/2"});
  expect(load(with_header(b, replace_once(h, "\"gamma\":\"2\"", "\"gamma\":\"two\""))), StatusCode::bad_metadata,
         {"gamma", "two"});
  expect(load(with_header(b, replace_once(h, "\"encoder_padding\":\"3,2,2,2\"", "\"encoder_padding\":\"2,2,2,2\""))),
         StatusCode::metadata_mismatch, {"encoder_padding", "2,2,2,2", "3,2,2,2"});
  expect(load(with_header(b, replace_once(h, "\"max_range\":\"30.0\"", "\"max_range\":\"-1\""))), StatusCode::bad_metadata,
         {"max_range"});
  expect(load(with_header(b, replace_once(h, "\"bn_eps\":\"1e-05\"", "\"bn_eps\":\"0\""))), StatusCode::bad_metadata,
         {"bn_eps"});
  expect(load(with_header(b, replace_once(h, "\"skip\":\"add\"", "\"skip\":7"))), StatusCode::bad_header,
         {"skip", "not a string"});
}

TEST_CASE("metadata sets max_range and the BatchNorm eps") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors(b.data(), b.size(), *net).ok());
  auto wide = std::make_unique<Net>();
  const Bytes b2 = with_header(b, replace_once(h, "\"max_range\":\"30.0\"", "\"max_range\":\"29.5\""));
  REQUIRE(io::load_safetensors(b2.data(), b2.size(), *wide).ok());
  CHECK(wide->max_range() == doctest::Approx(29.5));
  // A different eps changes the folded weights, so the outputs differ.
  auto eps = std::make_unique<Net>();
  const Bytes b3 = with_header(b, replace_once(h, "\"bn_eps\":\"1e-05\"", "\"bn_eps\":\"0.5\""));
  REQUIRE(io::load_safetensors(b3.data(), b3.size(), *eps).ok());
  auto ws = std::make_unique<Net::Workspace>();
  Net::Scan in{}, a{}, c{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.2f + 0.005f * static_cast<float>(i);
  net->infer(in, a, *ws);
  eps->infer(in, c, *ws);
  CHECK(a != c);
}

TEST_CASE("a failed load leaves the network exactly as it was") {
  const Bytes b = good_file();
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors(b.data(), b.size(), *net).ok());
  auto ws = std::make_unique<Net::Workspace>();
  Net::Scan in{}, before{}, after{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.5f + 0.4f * std::sin(0.1f * static_cast<float>(i));
  net->infer(in, before, *ws);
  // The last layer's variance is bad: everything before it would already have been folded.
  const Bytes bad = with_value(b, "bns.7.running_var", 0, -1.0f);
  CHECK_FALSE(io::load_safetensors(bad.data(), bad.size(), *net).ok());
  const Bytes other = test::read_file(test::golden("authors_add_g4.safetensors"));
  CHECK_FALSE(io::load_safetensors(other.data(), other.size(), *net).ok());  // gamma 4 metadata
  net->infer(in, after, *ws);
  CHECK(before == after);
  CHECK(net->loaded());
}

TEST_CASE("things that are not safetensors files") {
  const std::string text = "this is a text file, not weights\n";
  const Bytes t(text.begin(), text.end());
  const Status s = load(t);
  CHECK_FALSE(s.ok());
  CHECK((s.code() == StatusCode::truncated || s.code() == StatusCode::bad_header));
  expect(load(Bytes{}), StatusCode::truncated, {"0 bytes"});
}

namespace {
Bytes golden_file(const char* name) { return test::read_file(test::golden(std::string(name) + ".safetensors")); }
using Mixture3Spec = AuthorsSpec<Skip::add, LaplaceMixtureHead<3>>;
}  // namespace

TEST_CASE("a head's file loads into its spec; another head is refused with one line naming both") {
  const Bytes laplace = golden_file("head_laplace_authors_add_g2"), mixture = golden_file("head_mixture2_authors_add_g2");
  CHECK(header_of(laplace).find("\"head\":\"laplace\"") != std::string::npos);
  CHECK(header_of(mixture).find("\"components\":\"2\"") != std::string::npos);
  Status s = load<LaplaceSpec>(laplace);
  CHECK_MESSAGE(s.ok(), s.message());
  s = load<MixtureSpec>(mixture);
  CHECK_MESSAGE(s.ok(), s.message());
  expect(load<DefaultSpec>(laplace), StatusCode::head_mismatch, {"weights file has a laplace head", "the spec a point head"});
  expect(load<MixtureSpec>(laplace), StatusCode::head_mismatch, {"laplace head", "laplace_mixture head"});
  expect(load<LaplaceSpec>(mixture), StatusCode::head_mismatch, {"laplace_mixture head", "the spec a laplace head"});
  expect(load<DefaultSpec>(mixture), StatusCode::head_mismatch, {"laplace_mixture head", "point head"});
  expect(load<Mixture3Spec>(mixture), StatusCode::head_mismatch, {"2 components", "laplace_mixture head of 3"});
}

TEST_CASE("the authors' point files (no 'head' key) load as before and are point heads to a distributional spec") {
  const Bytes b = good_file();
  const std::string h = header_of(b);
  CHECK(h.find("\"head\"") == std::string::npos);
  Status s = load(b);
  CHECK_MESSAGE(s.ok(), s.message());
  s = load(golden_file("authors_add_g2_nometa"));
  CHECK_MESSAGE(s.ok(), s.message());
  expect(load<LaplaceSpec>(b), StatusCode::head_mismatch, {"point head (no 'head' metadata)", "the spec a laplace head"});
  expect(load<MixtureSpec>(b), StatusCode::head_mismatch, {"point head", "laplace_mixture head"});
  // Stating the point head, or one component, is the same file.
  s = load(with_header(b, replace_once(h, "\"gamma\":\"2\"", "\"gamma\":\"2\",\"head\":\"point\",\"components\":\"1\"")));
  CHECK_MESSAGE(s.ok(), s.message());
}

TEST_CASE("unparsable head metadata") {
  const Bytes b = golden_file("head_mixture2_authors_add_g2");
  const std::string h = header_of(b);
  expect(load<MixtureSpec>(with_header(b, replace_once(h, "\"head\":\"laplace_mixture\"", "\"head\":\"gauss\""))),
         StatusCode::bad_metadata, {"head", "gauss", "'point', 'laplace' or 'laplace_mixture'"});
  expect(load<MixtureSpec>(with_header(b, replace_once(h, "\"components\":\"2\"", "\"components\":\"two\""))),
         StatusCode::bad_metadata, {"components", "two"});
  expect(load<MixtureSpec>(with_header(b, replace_once(h, "\"components\":\"2\"", "\"components\":\"0\""))),
         StatusCode::bad_metadata, {"components", "not a positive integer"});
  const std::string twice = replace_once(h, "\"components\":\"2\"", "\"components\":\"2\",\"head\":\"laplace\"");
  expect(load<MixtureSpec>(with_header(b, twice)), StatusCode::bad_header, {"head", "2 times"});
}

TEST_CASE("a bare state_dict whose last layer has another head's channels fails with the shapes and the heads") {
  // No metadata: only the tensor shapes can tell, and the last layer's channels are the head's.
  const Bytes point = golden_file("authors_add_g2_nometa"), laplace = golden_file("head_laplace_nometa");
  CHECK(header_of(laplace).find("__metadata__") == std::string::npos);
  Status s = load<LaplaceSpec>(laplace);
  CHECK_MESSAGE(s.ok(), s.message());
  expect(load<LaplaceSpec>(point), StatusCode::shape_mismatch,
         {"convs.7.weight", "[16, 1, 5]", "[16, 2, 5]", "head's channels", "the spec's head is laplace"});
  expect(load<DefaultSpec>(laplace), StatusCode::shape_mismatch,
         {"convs.7.weight", "[16, 2, 5]", "[16, 1, 5]", "the spec's head is point"});
  expect(load<MixtureSpec>(laplace), StatusCode::shape_mismatch,
         {"convs.7.weight", "[16, 2, 5]", "[16, 6, 5]", "the spec's head is laplace_mixture"});
  // A failed load of another head leaves a loaded network as it was.
  auto net = std::make_unique<Net>();
  REQUIRE(io::load_safetensors(point.data(), point.size(), *net).ok());
  auto ws = std::make_unique<Net::Workspace>();
  Net::Scan in{}, before{}, after{};
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.5f + 0.4f * std::sin(0.1f * static_cast<float>(i));
  net->infer(in, before, *ws);
  CHECK_FALSE(io::load_safetensors(laplace.data(), laplace.size(), *net).ok());
  const Bytes with_meta = golden_file("head_laplace_authors_add_g2");
  CHECK(io::load_safetensors(with_meta.data(), with_meta.size(), *net).code() == StatusCode::head_mismatch);
  net->infer(in, after, *ws);
  CHECK(before == after);
}

TEST_CASE("the C++ trainer's writer states the head, and the loader reads it back") {
  auto written = [](auto spec) {
    using S = decltype(spec);
    auto p = std::make_unique<train::Parameters<S>>();
    for (std::size_t i = 0; i < p->values.size(); ++i) p->values[i] = 0.01f * static_cast<float>(i % 97) - 0.4f;
    return train::state_dict_bytes(*p, train::spec_metadata<S>(30.0));
  };
  const Bytes mixture = written(MixtureSpec{}), laplace = written(LaplaceSpec{}), point = written(DefaultSpec{});
  CHECK(header_of(mixture).find("\"head\":\"laplace_mixture\"") != std::string::npos);
  CHECK(header_of(mixture).find("\"components\":\"2\"") != std::string::npos);
  CHECK(header_of(laplace).find("\"head\":\"laplace\"") != std::string::npos);
  CHECK(header_of(point).find("\"head\"") == std::string::npos);  // as the authors' files
  Status s = load<MixtureSpec>(mixture);
  CHECK_MESSAGE(s.ok(), s.message());
  s = load<LaplaceSpec>(laplace);
  CHECK_MESSAGE(s.ok(), s.message());
  s = load<DefaultSpec>(point);
  CHECK_MESSAGE(s.ok(), s.message());
  expect(load<LaplaceSpec>(mixture), StatusCode::head_mismatch, {"laplace_mixture head", "laplace head"});
  expect(load<Mixture3Spec>(mixture), StatusCode::head_mismatch, {"2 components"});
  expect(load<MixtureSpec>(point), StatusCode::head_mismatch, {"point head"});
}

// Smaller weights (layers/weight_storage.hpp): files from python/make_quant_goldens.py.
namespace {
using Int8Spec = DefaultSpec::with_weight_storage<Int8>;
using Fp16Spec = DefaultSpec::with_weight_storage<Fp16>;
Bytes quant_file(const char* storage) {
  return test::read_file(test::golden(std::string("quant_paper_config0_") + storage + ".safetensors"));
}
}  // namespace

TEST_CASE("fp16 and int8 files load into their storage, and a storage mismatch is one clear line") {
  CHECK_MESSAGE(load<Int8Spec>(quant_file("int8")).ok(), load<Int8Spec>(quant_file("int8")).message());
  CHECK_MESSAGE(load<Fp16Spec>(quant_file("fp16")).ok(), load<Fp16Spec>(quant_file("fp16")).message());
  expect(load<DefaultSpec>(quant_file("int8")), StatusCode::storage_mismatch, {"int8", "float", "quantise_weights.py"});
  expect(load<Fp16Spec>(quant_file("int8")), StatusCode::storage_mismatch, {"stores int8", "spec fp16"});
  expect(load<Int8Spec>(quant_file("fp16")), StatusCode::storage_mismatch, {"stores fp16", "spec int8"});
  expect(load<Int8Spec>(good_file()), StatusCode::storage_mismatch, {"stores float", "no 'weight_storage'"});
  // The storage must be named, not guessed from the dtypes.
  const Bytes b = quant_file("int8");
  const std::string h = header_of(b);
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"weight_storage\":\"int8\"", "\"weight_storage\":\"int4\""))),
         StatusCode::bad_metadata, {"weight_storage", "int4"});
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"weight_storage\":\"int8\"", "\"note\":\"int8\""))),
         StatusCode::storage_mismatch, {"no 'weight_storage'"});
}

TEST_CASE("a quantised file's every bad tensor is one clear line, and the network stays as it was") {
  const Bytes b = quant_file("int8");
  const std::string h = header_of(b);
  // No scale for a layer.
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"convs.3.weight_scale\"", "\"convs.3.weight_scalf\""))),
         StatusCode::unexpected_tensor, {"convs.3.weight_scalf"});
  const std::string scale = entry(h, "convs.3.weight_scale");
  std::string dropped = h;
  dropped.erase(dropped.find(scale), scale.size() + 1);  // and its comma
  expect(load<Int8Spec>(with_header(b, dropped)), StatusCode::missing_tensor, {"convs.3.weight_scale"});
  // Weights of another dtype than the storage's; the first and last layers are float in an int8 file.
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"convs.1.weight\":{\"dtype\":\"I8\"",
                                                     "\"convs.1.weight\":{\"dtype\":\"U8\""))),
         StatusCode::unsupported_dtype, {"convs.1.weight", "U8", "I8"});
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"convs.7.weight\":{\"dtype\":\"F32\"",
                                                     "\"convs.7.weight\":{\"dtype\":\"I32\""))),
         StatusCode::unsupported_dtype, {"convs.7.weight", "I32"});
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"convs.0.bias\"", "\"convs.0.weight_scale\""))),
         StatusCode::unexpected_tensor, {"convs.0.weight_scale", "not the first and last"});
  // A BatchNorm tensor: a quantised file holds folded layers only.
  expect(load<Int8Spec>(with_header(b, replace_once(h, "\"convs.5.bias\"", "\"bns.5.bias\""))),
         StatusCode::unexpected_tensor, {"bns.5.bias", "folded"});
  // A scale in a float network's file.
  const Bytes f = good_file();
  expect(load<DefaultSpec>(with_header(f, replace_once(header_of(f), "\"convs.2.bias\"", "\"convs.2.weight_scale\""))),
         StatusCode::unexpected_tensor, {"weight_scale", "int8"});
  // Values: a negative or non-finite scale, a non-finite fp16 weight.
  expect(load<Int8Spec>(with_value(b, "convs.4.weight_scale", 3, -0.5f)), StatusCode::bad_value, {"convs.4.weight_scale", "negative"});
  expect(load<Int8Spec>(with_value(b, "convs.4.weight_scale", 3, std::numeric_limits<float>::infinity())),
         StatusCode::bad_value, {"convs.4.weight_scale", "infinite"});
  Bytes half = quant_file("fp16");
  {
    io::SafetensorsView file;
    REQUIRE(file.open(half.data(), half.size()).ok());
    io::TensorInfo t;
    REQUIRE(file.find("convs.6.weight", t));
    const std::size_t at = static_cast<std::size_t>(t.data - half.data()) + 2 * 7;
    half[at] = 0x00;
    half[at + 1] = 0x7e;  // a NaN half
    half = test::resealed(half);
  }
  expect(load<Fp16Spec>(half), StatusCode::bad_value, {"convs.6.weight", "element 7", "NaN"});
  // A refused file leaves the network as it was: loaded from the good file, still giving its outputs.
  auto net = std::make_unique<Network<Int8Spec>>();
  REQUIRE(io::load_safetensors(b.data(), b.size(), *net).ok());
  const auto before = net->layer<4>().weight.scale;
  CHECK_FALSE(io::load_safetensors(with_value(b, "convs.4.weight_scale", 3, -0.5f).data(), b.size(), *net).ok());
  CHECK(net->layer<4>().weight.scale == before);
}

// A distributional file's risk calibration (risk_calibration.hpp): read into the network, checked
// once, and every bad value one line that leaves the network as it was.
TEST_CASE("metadata risk_calibration is read into the network; a bad one is one line and loads nothing") {
  const Bytes mixture = golden_file("head_mixture2_authors_add_g2");
  const std::string h = header_of(mixture);
  auto with_calibration = [&](const std::string& value) {
    return with_header(mixture, replace_once(h, "\"head\":\"laplace_mixture\"",
                                             "\"head\":\"laplace_mixture\",\"risk_calibration\":\"" + value + "\""));
  };
  {
    auto net = std::make_unique<Network<MixtureSpec>>();
    REQUIRE(io::load_safetensors(mixture.data(), mixture.size(), *net).ok());
    CHECK(net->risk_calibration().identity());
    const Bytes b = with_calibration("0.01:0.004, 0.1:0.07,0.5:0.48");
    const Status s = io::load_safetensors(b.data(), b.size(), *net);
    REQUIRE_MESSAGE(s.ok(), s.message());
    const auto& c = net->risk_calibration();
    REQUIRE(c.knots() == 3);
    CHECK(c.asked_knot(0) == double(0.01f));  // as the network's float holds them
    CHECK(c.belief_knot(0) == double(0.004f));
    CHECK(c.asked_knot(2) == 0.5);
    CHECK(c.belief_knot(2) == double(0.48f));
    CHECK(c.belief_level(0.1f) == doctest::Approx(0.07f).epsilon(1e-6));
  }
  // 32 knots at 9 significant digits fit the metadata buffer; 33 are too many.
  std::string many;
  char pair[64];
  for (int j = 1; j <= 33; ++j) {
    std::snprintf(pair, sizeof pair, "%s%.9g:%.9g", j > 1 ? "," : "", 0.001 + j / 34.0, 0.0013 + j / 35.0);
    many += pair;
  }
  const std::string thirty_two = many.substr(0, many.rfind(','));
  Status s = load<MixtureSpec>(with_calibration(thirty_two));
  CHECK_MESSAGE(s.ok(), s.message());
  expect(load<MixtureSpec>(with_calibration(many)), StatusCode::bad_metadata, {"risk_calibration", "32 pairs"});
  expect(load<MixtureSpec>(with_calibration("0.1:0.2:0.3")), StatusCode::bad_metadata, {"risk_calibration", "asked:belief"});
  expect(load<MixtureSpec>(with_calibration("0.1:0.07,")), StatusCode::bad_metadata, {"risk_calibration"});
  expect(load<MixtureSpec>(with_calibration("")), StatusCode::bad_metadata, {"risk_calibration"});
  expect(load<MixtureSpec>(with_calibration("0.1:nan")), StatusCode::bad_metadata, {"risk_calibration"});
  expect(load<MixtureSpec>(with_calibration("0.1:0.07,0.05:0.08")), StatusCode::bad_metadata, {"knot 1", "does not rise"});
  expect(load<MixtureSpec>(with_calibration("0.1:0.07,0.2:0.07")), StatusCode::bad_metadata, {"knot 1", "does not rise"});
  expect(load<MixtureSpec>(with_calibration("0.1:1")), StatusCode::bad_metadata, {"knot 0", "(0, 1)"});
  expect(load<MixtureSpec>(with_calibration("0:0.1")), StatusCode::bad_metadata, {"knot 0", "(0, 1)"});
  // Knots a float cannot keep apart, though a double could.
  expect(load<MixtureSpec>(with_calibration("0.5:0.4,0.500000000001:0.6")), StatusCode::bad_metadata, {"knot 1", "too close"});
  // A point head has no levels to map.
  const Bytes point = good_file();
  expect(load(with_header(point, replace_once(header_of(point), "\"gamma\":\"2\"",
                                              "\"gamma\":\"2\",\"risk_calibration\":\"0.1:0.07\""))),
         StatusCode::metadata_mismatch, {"risk_calibration", "point head"});
  // A refused file leaves the loaded calibration as it was.
  auto net = std::make_unique<Network<MixtureSpec>>();
  const Bytes good = with_calibration("0.2:0.1");
  REQUIRE(io::load_safetensors(good.data(), good.size(), *net).ok());
  const Bytes bad = with_calibration("0.2:0.1,0.1:0.3");
  CHECK_FALSE(io::load_safetensors(bad.data(), bad.size(), *net).ok());
  CHECK(net->risk_calibration().knots() == 1);
  CHECK(net->risk_calibration().belief_knot(0) == double(0.1f));
  // So does a good calibration in a file refused for a tensor.
  const std::string other = "0.3:0.2";
  Bytes bad_tensor = with_calibration(other);
  {
    io::SafetensorsView file;
    REQUIRE(file.open(bad_tensor.data(), bad_tensor.size()).ok());
    io::TensorInfo t;
    REQUIRE(file.find("convs.0.weight", t));
    const std::size_t at = static_cast<std::size_t>(t.data - bad_tensor.data());
    const float inf = std::numeric_limits<float>::infinity();
    std::memcpy(bad_tensor.data() + at, &inf, 4);
    bad_tensor = test::resealed(bad_tensor);
  }
  CHECK_FALSE(io::load_safetensors(bad_tensor.data(), bad_tensor.size(), *net).ok());
  CHECK(net->risk_calibration().belief_knot(0) == double(0.1f));
  // A file without the key loads the identity over an earlier calibration.
  REQUIRE(io::load_safetensors(mixture.data(), mixture.size(), *net).ok());
  CHECK(net->risk_calibration().identity());
}
