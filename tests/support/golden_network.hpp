// The golden network of the default configuration (authors' shape, skip add, gamma 2: PyTorch's
// random weights from python/make_goldens.py), loaded once per Spec and test binary.
#pragma once

#include <memory>

#include <doctest/doctest.h>
#include <hallucinate/io/load.hpp>
#include <hallucinate/network.hpp>

#include "files.hpp"

namespace hallucinate::test {

template <class Spec>
const Network<Spec>& golden_network() {
  static const std::unique_ptr<Network<Spec>> net = [] {
    auto n = std::make_unique<Network<Spec>>();
    const Status s = io::load_safetensors_file(golden("authors_add_g2.safetensors").c_str(), *n);
    REQUIRE_MESSAGE(s.ok(), s.message());
    return n;
  }();
  return *net;
}

}  // namespace hallucinate::test
