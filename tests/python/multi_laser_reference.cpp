// The reference for test_lasers.py: several lasers through scan::Hallucinator directly (its default
// capacity, 2048 beams and 3 lasers), not through cli::Model or the Python module. It reads raw
// float32 scans, writes raw float32 outputs, and prints configure()'s message on failure.
//
//   python_multi_laser_reference SPEC WEIGHTS OUT_PREFIX SCANS [key=value ...] laser=L [laser=L ...]
//
// SPEC: point (DefaultSpec) | mixture (MixtureSpec) | deep_mixture (DeepMixtureSpec). A laser L is
// angle_min,angle_increment,count,range_min,range_max,angle_max,yaw,IN (numbers as Python's repr
// writes them, IN a file of SCANS x count float32). Options: ring=0|1, ring_start, overlap, fusion=
// raw|conservative, sanitising=rep117|authors_training, unseen=no_return|too_close, invalid_beams=
// keep_input|finite, risk, far_risk, far_from, within. Writes OUT_PREFIX.L.f32 (fused, per laser L), OUT_PREFIX.grid_in.f32
// and .grid_out.f32 (the workspace's network_input / network_output), and for a distributional head
// OUT_PREFIX.spread.L.f32 and .within.L.f32. Exit 2 with the Status message if configure() refuses.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <hallucinate/hallucinate.hpp>
#include <hallucinate/scan/scan.hpp>

namespace {

using namespace hallucinate;

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (std::size_t end; (end = s.find(c, begin)) != std::string::npos; begin = end + 1)
    parts.push_back(s.substr(begin, end - begin));
  parts.push_back(s.substr(begin));
  return parts;
}

bool read_floats(const std::string& path, std::vector<float>& v) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  const std::size_t n = std::fread(v.data(), sizeof(float), v.size(), f);
  std::fclose(f);
  return n == v.size();
}

bool write_floats(const std::string& path, const std::vector<float>& v) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const std::size_t n = std::fwrite(v.data(), sizeof(float), v.size(), f);
  return std::fclose(f) == 0 && n == v.size();
}

template <class Spec>
int run(const char* weights, const std::string& prefix, int scans, const std::vector<std::string>& args) {
  using H = scan::Hallucinator<Spec>;
  auto net = std::make_unique<Network<Spec>>();
  if (Status s = io::load_safetensors_file(weights, *net); !s) {
    std::fprintf(stderr, "reference: %s\n", s.message());
    return 1;
  }
  scan::Options o;
  std::vector<scan::Laser> lasers;
  std::vector<std::string> inputs;
  for (const std::string& a : args) {
    const std::size_t eq = a.find('=');
    const std::string key = a.substr(0, eq), value = eq == std::string::npos ? "" : a.substr(eq + 1);
    const double x = std::strtod(value.c_str(), nullptr);
    if (key == "laser") {
      const std::vector<std::string> f = split(value, ',');
      if (f.size() != 8) {
        std::fprintf(stderr, "reference: laser=%s: 8 fields expected\n", value.c_str());
        return 1;
      }
      scan::Laser l;
      l.geometry.angle_min = static_cast<float>(std::strtod(f[0].c_str(), nullptr));
      l.geometry.angle_increment = static_cast<float>(std::strtod(f[1].c_str(), nullptr));
      l.geometry.count = std::atoi(f[2].c_str());
      l.geometry.range_min = static_cast<float>(std::strtod(f[3].c_str(), nullptr));
      l.geometry.range_max = static_cast<float>(std::strtod(f[4].c_str(), nullptr));
      l.geometry.angle_max = static_cast<float>(std::strtod(f[5].c_str(), nullptr));
      l.yaw = std::strtod(f[6].c_str(), nullptr);
      lasers.push_back(l);
      inputs.push_back(f[7]);
    } else if (key == "ring") {
      o.ring = value == "1";
    } else if (key == "ring_start") {
      o.ring_start = x;
    } else if (key == "overlap") {
      o.overlap = std::atoi(value.c_str());
    } else if (key == "fusion") {
      o.fusion = value == "raw" ? scan::Fusion::raw : scan::Fusion::conservative;
    } else if (key == "sanitising") {
      o.sanitising = value == "authors_training" ? scan::Sanitising::authors_training() : scan::Sanitising::rep117();
    } else if (key == "unseen") {
      o.unseen = value == "too_close" ? scan::Reading::too_close : scan::Reading::no_return;
    } else if (key == "invalid_beams") {
      o.invalid_beams = value == "finite" ? scan::InvalidBeams::finite : scan::InvalidBeams::keep_input;
    } else if (key == "risk") {
      o.risk = static_cast<float>(x);
    } else if (key == "far_risk") {
      o.far_risk = static_cast<float>(x);
    } else if (key == "far_from") {
      o.far_from = static_cast<float>(x);
    } else if (key == "within") {
      o.within_distance = static_cast<float>(x);
    } else {
      std::fprintf(stderr, "reference: unknown argument '%s'\n", a.c_str());
      return 1;
    }
  }
  auto h = std::make_unique<H>(*net);
  auto ws = std::make_unique<typename H::Workspace>();
  if (Status s = h->configure(lasers.data(), int(lasers.size()), o); !s) {
    std::fprintf(stderr, "%s\n", s.message());
    return 2;
  }
  const std::size_t n = lasers.size();
  const std::size_t grid = std::size_t(h->grid().beams);
  std::vector<std::vector<float>> in(n), out(n), spread(n), within(n);
  for (std::size_t l = 0; l < n; ++l) {
    const std::size_t count = std::size_t(lasers[l].geometry.count);
    in[l].resize(count * std::size_t(scans));
    out[l].resize(in[l].size());
    spread[l].resize(in[l].size());
    within[l].resize(in[l].size());
    if (!read_floats(inputs[l], in[l])) {
      std::fprintf(stderr, "reference: cannot read %zu floats from %s\n", in[l].size(), inputs[l].c_str());
      return 1;
    }
  }
  std::vector<float> grid_in(grid * std::size_t(scans)), grid_out(grid_in.size());
  for (int row = 0; row < scans; ++row) {
    std::vector<const float*> ins(n);
    std::vector<float*> outs(n);
    for (std::size_t l = 0; l < n; ++l) {
      const std::size_t at = std::size_t(row) * std::size_t(lasers[l].geometry.count);
      ins[l] = in[l].data() + at;
      outs[l] = out[l].data() + at;
    }
    h->process(ins.data(), outs.data(), *ws);
    std::memcpy(grid_in.data() + std::size_t(row) * grid, ws->network_input(), grid * sizeof(float));
    std::memcpy(grid_out.data() + std::size_t(row) * grid, ws->network_output(), grid * sizeof(float));
    if constexpr (H::distribution) {
      for (std::size_t l = 0; l < n; ++l) {
        const std::size_t count = std::size_t(lasers[l].geometry.count), at = std::size_t(row) * count;
        std::memcpy(spread[l].data() + at, ws->spread(int(l)), count * sizeof(float));
        std::memcpy(within[l].data() + at, ws->probability_within(int(l)), count * sizeof(float));
      }
    }
  }
  bool ok = write_floats(prefix + ".grid_in.f32", grid_in) && write_floats(prefix + ".grid_out.f32", grid_out);
  for (std::size_t l = 0; l < n; ++l) {
    const std::string k = std::to_string(l);
    ok = ok && write_floats(prefix + "." + k + ".f32", out[l]);
    if (H::distribution)
      ok = ok && write_floats(prefix + ".spread." + k + ".f32", spread[l]) &&
           write_floats(prefix + ".within." + k + ".f32", within[l]);
  }
  if (!ok) {
    std::fprintf(stderr, "reference: cannot write %s.*\n", prefix.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s point|mixture|deep_mixture WEIGHTS OUT_PREFIX SCANS [key=value ...]\n", argv[0]);
    return 1;
  }
  const std::string spec = argv[1];
  const std::vector<std::string> args(argv + 5, argv + argc);
  const int scans = std::atoi(argv[4]);
  if (spec == "point") return run<DefaultSpec>(argv[2], argv[3], scans, args);
  if (spec == "mixture") return run<MixtureSpec>(argv[2], argv[3], scans, args);
  if (spec == "deep_mixture") return run<DeepMixtureSpec>(argv[2], argv[3], scans, args);
  std::fprintf(stderr, "reference: unknown spec '%s'\n", spec.c_str());
  return 1;
}
