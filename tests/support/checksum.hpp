// Tests that edit a weights file to provoke one particular error re-seal its crc32 checksum, as the
// writer of such a (well-formed but wrong) file would have: otherwise every edit would only ever
// test the checksum. A file without a crc32 entry, or one the view cannot open, is left as it is.
#pragma once

#include <vector>

#include <hallucinate/io/metadata.hpp>

namespace hallucinate::test {

inline std::vector<unsigned char> resealed(std::vector<unsigned char> b) {
  io::SafetensorsView view;
  if (view.open(b.data(), b.size()).ok() && view.metadata_count(io::checksum_key) == 1)
    (void)io::seal_checksum(b.data(), b.size());
  return b;
}

}  // namespace hallucinate::test
