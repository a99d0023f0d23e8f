#include "files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>

#include <unistd.h>

namespace hallucinate::cli {

bool read_input(const std::string& path, std::string& bytes, std::string& error) {
  const bool stdin_input = path == "-";
  std::FILE* f = stdin_input ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    error = "cannot read '" + path + "': " + std::strerror(errno);
    return false;
  }
  bytes.clear();
  char buffer[1 << 16];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.append(buffer, n);
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  if (!stdin_input) std::fclose(f);
  if (failed) {
    error = "cannot read '" + path + "': " + std::strerror(err);  // e.g. a directory: "Is a directory"
    return false;
  }
  return true;
}

PendingFiles::~PendingFiles() {
  for (const Entry& e : entries_)
    if (!e.temporary.empty()) std::remove(e.temporary.c_str());
}

bool PendingFiles::add(const std::string& path, const std::string& contents, std::string& error) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temporary.c_str(), "wb");
  if (f == nullptr) {
    error = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  entries_.push_back({temporary, path});
  const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !written) {
    error = "cannot write '" + path + "': " + std::strerror(written ? errno : err);
    return false;
  }
  return true;
}

bool PendingFiles::commit(std::string& error) {
  for (Entry& e : entries_) {
    if (std::rename(e.temporary.c_str(), e.destination.c_str()) != 0) {
      error = "cannot write '" + e.destination + "': " + std::strerror(errno);
      return false;
    }
    e.temporary.clear();
  }
  return true;
}

}  // namespace hallucinate::cli
