#include <doctest/doctest.h>

#include <memory>

#include <hallucinate/hallucinate.hpp>

#include "../support/files.hpp"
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
