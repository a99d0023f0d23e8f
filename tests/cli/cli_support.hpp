// Running the `hallucinate` program from a test: its exit status, stdout and stderr, and files.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hallucinate::cli_test {

inline const std::string cli = HALLUCINATE_CLI;

struct Run {
  int status = -1;  // exit status; 128 + signal when killed by one
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
inline void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
inline bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A fresh directory per test case, so that "no file left behind" can be checked by listing it.
inline std::string scratch(const std::string& name) {
  const std::string dir = std::string(HALLUCINATE_CLI_SCRATCH) + "/" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}
inline std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  std::FILE* p = ::popen(("ls -A '" + dir + "'").c_str(), "r");
  char line[4096];
  while (p && std::fgets(line, sizeof line, p)) {
    std::string s(line);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    names.push_back(s);
  }
  if (p) ::pclose(p);
  return names;
}

// Runs `cli ARGS` through the shell (ARGS may hold redirections such as "< file").
inline Run run(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/.stdout", err = dir + "/.stderr";
  const int raw = std::system((cli + " " + args + " > '" + out + "' 2> '" + err + "'").c_str());
  Run r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

inline int lines_of(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// Whitespace-separated numbers of each line ("nan", "inf" included).
inline std::vector<std::vector<double>> parse_rows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream tokens(line);
    std::vector<double> row;
    std::string t;
    while (tokens >> t) row.push_back(std::strtod(t.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

inline std::string golden_weights(const std::string& config) {
  return std::string(HALLUCINATE_GOLDEN_DIR) + "/" + config + ".safetensors";
}

}  // namespace hallucinate::cli_test
