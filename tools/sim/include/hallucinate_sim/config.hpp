// A small INI-like text format for scene recipes:
//   # comment            (also after a value)
//   [section]  or  [section name]
//   key = value
// Values are numbers (0.5), ranges (0.5..1.2, inclusive), words, or weighted choices
// (room:3, corridor:1). Errors name the file and line.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <istream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hallucinate::sim {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ConfigEntry {
  std::string key, value;
  int line = 0;
};
struct ConfigSection {
  std::string type, name;
  int line = 0;
  std::vector<ConfigEntry> entries;
};

struct FloatRange {
  double lo = 0, hi = 0;
};
struct IntRange {
  int lo = 0, hi = 0;
};
using Weights = std::vector<std::pair<std::string, double>>;

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

inline std::vector<ConfigSection> parse_config(std::istream& in, const std::string& file) {
  std::vector<ConfigSection> sections;
  std::string raw;
  int line = 0;
  auto fail = [&](const std::string& what) { throw ConfigError(file + ":" + std::to_string(line) + ": " + what); };
  while (std::getline(in, raw)) {
    ++line;
    std::string s = raw;
    if (const auto hash = s.find('#'); hash != std::string::npos) s.erase(hash);
    s = trim(s);
    if (s.empty()) continue;
    if (s.front() == '[') {
      if (s.back() != ']') fail("section header must end with ']'");
      const std::string inner = trim(s.substr(1, s.size() - 2));
      const auto sp = inner.find_first_of(" \t");
      ConfigSection sec;
      sec.type = inner.substr(0, sp);
      sec.name = sp == std::string::npos ? "" : trim(inner.substr(sp));
      sec.line = line;
      if (sec.type.empty()) fail("empty section header");
      sections.push_back(sec);
      continue;
    }
    const auto eq = s.find('=');
    if (eq == std::string::npos) fail("expected 'key = value', got '" + s + "'");
    ConfigEntry e{trim(s.substr(0, eq)), trim(s.substr(eq + 1)), line};
    if (e.key.empty()) fail("missing key before '='");
    if (e.value.empty()) fail("missing value for key '" + e.key + "'");
    if (sections.empty()) fail("key '" + e.key + "' outside any [section]");
    sections.back().entries.push_back(e);
  }
  return sections;
}

// Binds the keys of one section to variables, checks types and bounds, rejects unknown keys.
class SectionReader {
 public:
  SectionReader(const ConfigSection& sec, std::string file) : sec_(sec), file_(std::move(file)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ConfigError(file_ + ":" + std::to_string(line) + ": " + what);
  }

  void real(const std::string& key, double& dst, double lo, double hi, double scale = 1.0) {
    bind(key, [=, &dst](const ConfigEntry& e) { dst = scale * number(e, e.value, lo, hi); });
  }
  void range(const std::string& key, FloatRange& dst, double lo, double hi) {
    bind(key, [=, &dst](const ConfigEntry& e) {
      const auto [a, b] = split_range(e);
      dst = {number(e, a, lo, hi), number(e, b, lo, hi)};
      if (dst.lo > dst.hi) fail(e.line, "range '" + e.value + "' for '" + e.key + "' has min > max");
    });
  }
  void count(const std::string& key, IntRange& dst, int lo, int hi) {
    bind(key, [=, &dst](const ConfigEntry& e) {
      const auto [a, b] = split_range(e);
      dst = {whole(e, a, lo, hi), whole(e, b, lo, hi)};
      if (dst.lo > dst.hi) fail(e.line, "range '" + e.value + "' for '" + e.key + "' has min > max");
    });
  }
  void integer(const std::string& key, long long& dst, long long lo, long long hi) {
    bind(key, [=, &dst](const ConfigEntry& e) { dst = whole(e, e.value, lo, hi); });
  }
  void word(const std::string& key, std::string& dst, std::set<std::string> allowed) {
    bind(key, [=, &dst](const ConfigEntry& e) {
      if (!allowed.count(e.value)) fail(e.line, "bad value '" + e.value + "' for '" + e.key + "' (allowed: " + join(allowed) + ")");
      dst = e.value;
    });
  }
  void text(const std::string& key, std::string& dst) {
    bind(key, [&dst](const ConfigEntry& e) { dst = e.value; });
  }
  void flag(const std::string& key, bool& dst) {
    bind(key, [=, &dst](const ConfigEntry& e) {
      if (e.value == "true" || e.value == "yes" || e.value == "1") dst = true;
      else if (e.value == "false" || e.value == "no" || e.value == "0") dst = false;
      else fail(e.line, "bad value '" + e.value + "' for '" + e.key + "' (expected true or false)");
    });
  }
  void weights(const std::string& key, Weights& dst, std::set<std::string> allowed) {
    bind(key, [=, &dst](const ConfigEntry& e) {
      Weights w;
      double total = 0;
      std::size_t start = 0;
      while (start <= e.value.size()) {
        const auto comma = e.value.find(',', start);
        const std::string item = trim(e.value.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        const auto colon = item.find(':');
        const std::string name = trim(item.substr(0, colon));
        if (!allowed.count(name)) fail(e.line, "bad choice '" + name + "' for '" + e.key + "' (allowed: " + join(allowed) + ")");
        const double weight = colon == std::string::npos ? 1.0 : number(e, trim(item.substr(colon + 1)), 0, 1e9);
        w.push_back({name, weight});
        total += weight;
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      if (!(total > 0)) fail(e.line, "weights for '" + e.key + "' must not all be zero");
      dst = w;
    });
  }

  // Applies every entry; an unknown or repeated key is an error.
  void apply() {
    std::set<std::string> seen;
    for (const ConfigEntry& e : sec_.entries) {
      const auto it = handlers_.find(e.key);
      const std::string where = sec_.name.empty() ? "[" + sec_.type + "]" : "[" + sec_.type + " " + sec_.name + "]";
      if (it == handlers_.end()) fail(e.line, "unknown key '" + e.key + "' in " + where);
      if (!seen.insert(e.key).second) fail(e.line, "key '" + e.key + "' given twice in " + where);
      it->second(e);
    }
  }
  // The entry for `key`, if the section has one (for keys that must be applied first).
  const ConfigEntry* find(const std::string& key) const {
    for (const ConfigEntry& e : sec_.entries)
      if (e.key == key) return &e;
    return nullptr;
  }

 private:
  void bind(const std::string& key, std::function<void(const ConfigEntry&)> f) { handlers_[key] = std::move(f); }
  static std::string join(const std::set<std::string>& s) {
    std::string out;
    for (const auto& w : s) out += (out.empty() ? "" : ", ") + w;
    return out;
  }
  std::pair<std::string, std::string> split_range(const ConfigEntry& e) const {
    const auto dots = e.value.find("..");
    if (dots == std::string::npos) return {e.value, e.value};
    return {trim(e.value.substr(0, dots)), trim(e.value.substr(dots + 2))};
  }
  double number(const ConfigEntry& e, const std::string& text, double lo, double hi) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
      fail(e.line, "bad number '" + text + "' for '" + e.key + "'");
    if (v < lo || v > hi)
      fail(e.line, "value " + text + " for '" + e.key + "' is outside [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  long long whole(const ConfigEntry& e, const std::string& text, long long lo, long long hi) const {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
      fail(e.line, "bad integer '" + text + "' for '" + e.key + "'");
    if (v < lo || v > hi)
      fail(e.line, "value " + text + " for '" + e.key + "' is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  int whole(const ConfigEntry& e, const std::string& text, int lo, int hi) const {
    return static_cast<int>(whole(e, text, static_cast<long long>(lo), static_cast<long long>(hi)));
  }
  static std::string fmt(double v) {
    std::string s = std::to_string(v);
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  const ConfigSection& sec_;
  std::string file_;
  std::map<std::string, std::function<void(const ConfigEntry&)>> handlers_;
};

}  // namespace hallucinate::sim
