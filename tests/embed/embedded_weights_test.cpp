#include <doctest/doctest.h>

#include <memory>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"
#include "embedded_mixture_weights.hpp"
#include "embedded_weights.hpp"

using namespace hallucinate;
using Net = Network<DefaultSpec>;

TEST_CASE("a network loaded from the embedded header equals the one loaded from the file, bit for bit") {
  auto from_file = std::make_unique<Net>();
  auto from_header = std::make_unique<Net>();
  REQUIRE(io::load_safetensors_file(test::golden("authors_add_g2.safetensors").c_str(), *from_file).ok());
  const Status s = io::load_safetensors(embedded_weights, embedded_weights_size, *from_header);
  REQUIRE_MESSAGE(s.ok(), s.message());
  CHECK(embedded_weights_size == test::read_file(test::golden("authors_add_g2.safetensors")).size());

  const test::GoldenIO golden = test::load_io("authors_add_g2");
  auto ws = std::make_unique<Net::Workspace>();
  for (int r = 0; r < golden.inputs.rows; ++r) {
    Net::Scan in{}, a{}, b{};
    for (int t = 0; t < Net::beams; ++t) in[static_cast<std::size_t>(t)] = static_cast<float>(golden.inputs.row(r)[t]);
    from_file->infer(in, a, *ws);
    from_header->infer(in, b, *ws);
    CHECK(a == b);
  }
}

TEST_CASE("a mixture head's weights embedded load into MixtureSpec and give the file's belief, bit for bit") {
  using Mix = Network<MixtureSpec>;
  auto from_file = std::make_unique<Mix>();
  auto from_header = std::make_unique<Mix>();
  REQUIRE(io::load_safetensors_file(test::golden("head_mixture2_authors_add_g2.safetensors").c_str(), *from_file).ok());
  const Status s = io::load_safetensors(embedded_mixture_weights, embedded_mixture_weights_size, *from_header);
  REQUIRE_MESSAGE(s.ok(), s.message());
  // The header is checked against the spec like the file: a point spec refuses it.
  auto point = std::make_unique<Net>();
  CHECK(io::load_safetensors(embedded_mixture_weights, embedded_mixture_weights_size, *point).code() ==
        StatusCode::head_mismatch);
  auto ws = std::make_unique<Mix::Workspace>();
  auto a = std::make_unique<Mix::Belief>();
  auto b = std::make_unique<Mix::Belief>();
  const test::GoldenIO golden = test::load_io("head_mixture2_authors_add_g2");
  for (int r = 0; r < golden.inputs.rows; ++r) {
    Mix::Scan in{};
    for (int t = 0; t < Mix::beams; ++t) in[static_cast<std::size_t>(t)] = static_cast<float>(golden.inputs.row(r)[t]);
    from_file->infer_belief(in.data(), *a, *ws);
    from_header->infer_belief(in.data(), *b, *ws);
    CHECK(a->location == b->location);
    CHECK(a->scale == b->scale);
    CHECK(a->weight == b->weight);
  }
}
