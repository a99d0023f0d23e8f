// Whole-file input and all-or-nothing output: every output is written to a temporary file beside its
// destination and renamed only when the whole run succeeded, so a failed run leaves nothing behind.
#pragma once

#include <string>
#include <vector>

namespace hallucinate::cli {

// The bytes of `path`, or of stdin for "-". false and a one-line message on failure.
bool read_input(const std::string& path, std::string& bytes, std::string& error);

class PendingFiles {
 public:
  PendingFiles() = default;
  PendingFiles(const PendingFiles&) = delete;
  PendingFiles& operator=(const PendingFiles&) = delete;
  ~PendingFiles();  // removes every temporary not committed

  // Writes `contents` to a temporary next to `path`.
  bool add(const std::string& path, const std::string& contents, std::string& error);
  // Renames every temporary onto its destination.
  bool commit(std::string& error);

 private:
  struct Entry {
    std::string temporary, destination;
  };
  std::vector<Entry> entries_;
};

}  // namespace hallucinate::cli
