// Output files that appear all at once or not at all: everything is written under a temporary
// name and renamed only when the whole run has succeeded; on failure the temporaries are removed.
#pragma once

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace hallucinate::sim {

class OutputFiles {
 public:
  explicit OutputFiles(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::error_code ec;
    if (std::filesystem::exists(dir_, ec) && !std::filesystem::is_directory(dir_, ec))
      throw std::runtime_error(dir_.string() + ": output path exists and is not a directory");
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw std::runtime_error(dir_.string() + ": cannot create output directory: " + ec.message());
  }
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles() {
    if (committed_) return;
    std::error_code ec;
    for (const auto& f : files_) std::filesystem::remove(f.first, ec);
  }

  // Opens `name` for writing under a temporary name in the output directory.
  std::ofstream open(const std::string& name) {
    const auto final_path = dir_ / name;
    const auto tmp = dir_ / (name + ".tmp");
    files_.emplace_back(tmp, final_path);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    return out;
  }
  static void close(std::ofstream& out, const std::string& name) {
    out.close();
    if (!out) throw std::runtime_error(name + ": write failed (disk full?)");
  }
  // Renames every temporary to its final name.
  void commit() {
    for (const auto& f : files_) {
      std::error_code ec;
      std::filesystem::rename(f.first, f.second, ec);
      if (ec) throw std::runtime_error(f.second.string() + ": cannot rename into place: " + ec.message());
    }
    committed_ = true;
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> files_;
  bool committed_ = false;
};

}  // namespace hallucinate::sim
