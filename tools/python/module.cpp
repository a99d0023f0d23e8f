// hallucinate._core: the CLI's run-time models (every Table I spec, chosen by the weights file) and
// the scan front end, on numpy arrays without copies. The Python package (python/hallucinate/)
// re-exports these and adds the pure-Python parts (bags, simulator, evaluation).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hallucinate/formats/carmen.hpp>

#include "arrays.hpp"
#include "instances.hpp"
#include "weights.hpp"

namespace hallucinate::python {
namespace {

[[noreturn]] void raise_os_error(int error, const std::string& path) {
  errno = error;
  PyErr_SetFromErrnoWithFilename(PyExc_OSError, path.c_str());
  throw py::error_already_set();
}

std::vector<unsigned char> read_bytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) raise_os_error(errno, path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    const int e = S_ISDIR(st.st_mode) ? EISDIR : errno;
    ::close(fd);
    raise_os_error(e, path);
  }
  std::vector<unsigned char> bytes;
  unsigned char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      raise_os_error(e, path);
    }
    bytes.insert(bytes.end(), buf, buf + n);
  }
  ::close(fd);
  return bytes;
}

std::string gamma_text(const cli::ModelShape& s) {
  return std::to_string(s.gamma_num) + (s.gamma_den == 1 ? "" : "/" + std::to_string(s.gamma_den));
}

// A loaded weights file: the spec it chose and its window network.
class Model {
 public:
  static constexpr int max_window = 256;  // the metres path's scratch row; Table I windows are 126 and 128

  explicit Model(std::shared_ptr<Instances> pool) : pool_(std::move(pool)) {
    if (beams() > max_window) throw std::runtime_error("hallucinate: a window of more than 256 beams");
  }

  const Weights& weights() const { return pool_->weights(); }
  int beams() const { return weights().shape.beams; }

  // The network on rows of beams() values: the [0, 1] interface, or metres (x * (1 / s) in, y * s out,
  // the operations of Network::hallucinate).
  py::array run(py::handle x, py::handle out, bool metres, const char* name) {
    Rows r = checked_rows(x, out, beams(), name);
    Instances::Lease m = pool_->acquire();
    {
      py::gil_scoped_release unlocked;
      compute(*m, r, metres);
    }
    return r.result;
  }

  // For the benchmark: seconds per call of the same loop run `repeats` times from C++, in this process.
  double time_cpp(py::handle x, int repeats) {
    Rows r = checked_rows(x, py::none(), beams(), "ranges");
    Instances::Lease m = pool_->acquire();
    py::gil_scoped_release unlocked;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) compute(*m, r, true);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / std::max(repeats, 1);
  }

  void compute(cli::Model& m, const Rows& r, bool metres) const {
    const int n = beams();
    const float s = static_cast<float>(weights().max_range);
    float scaled[max_window];
    for (py::ssize_t row = 0; row < r.count; ++row) {
      const float* in = r.in + row * n;
      float* o = r.out + row * n;
      if (metres) {
        const float inv = 1.0f / s;
        for (int k = 0; k < n; ++k) scaled[k] = in[k] * inv;
        m.infer(scaled, o);
        for (int k = 0; k < n; ++k) o[k] *= s;
      } else {
        m.infer(in, o);
      }
    }
  }

  const std::shared_ptr<Instances>& pool() const { return pool_; }

 private:
  std::shared_ptr<Instances> pool_;
};

Model load(py::object path_like, py::object beams, py::object skip, py::object gamma) {
  // str, bytes or pathlib.Path; anything else is os.fspath's one-line TypeError.
  py::object fs = py::module_::import("os").attr("fsdecode")(path_like);
  const std::string path = fs.cast<std::string>();
  cli::ShapeFlags flags;
  if (!beams.is_none()) {
    if (!py::isinstance<py::int_>(beams))
      throw py::type_error("beams: expected an int (126 or 128), got " + std::string(py::str(py::type::of(beams).attr("__name__"))));
    flags.beams = beams.cast<int>();
  }
  if (!skip.is_none()) {
    const std::string s = py::str(skip);
    if (s != "add" && s != "none") throw py::value_error("skip = '" + s + "': expected 'add' or 'none'");
    flags.skip = s == "add" ? Skip::add : Skip::none;
  }
  if (!gamma.is_none()) flags.gamma = std::string(py::str(gamma));
  auto w = std::make_shared<Weights>();
  w->path = path;
  w->bytes = read_bytes(path);  // OSError (FileNotFoundError, IsADirectoryError, ...) with the path
  std::string error;
  std::unique_ptr<cli::Model> m;
  {
    py::gil_scoped_release unlocked;
    m = cli::load_model(path, flags, error);
  }
  if (!m) throw py::value_error(error);
  w->shape = m->shape();
  w->max_range = m->max_range();
  w->default_risk = m->default_risk();
  return Model(std::make_shared<Instances>(w, std::move(m), std::nullopt));
}

template <class E>
E choose(const std::string& what, const std::string& value, std::initializer_list<std::pair<const char*, E>> names) {
  std::string expected;
  for (const auto& [name, e] : names) {
    if (value == name) return e;
    expected += (expected.empty() ? "'" : ", '") + std::string(name) + "'";
  }
  throw py::value_error(what + " = '" + value + "': expected one of " + expected);
}

// A Python number as a float; float()'s own TypeError / ValueError for anything else.
float number(py::handle v) { return static_cast<float>(double(py::float_(py::reinterpret_borrow<py::object>(v)))); }

struct ReportCounts {
  int valid = 0, too_far = 0, too_close = 0, invalid = 0, sentinel = 0, closer = 0;
  void add(const scan::Report& r) {
    valid += r.input.valid, too_far += r.input.too_far, too_close += r.input.too_close;
    invalid += r.input.invalid, sentinel += r.input.sentinel, closer += r.closer;
  }
};

// The scan front end for one laser geometry (sector, or a 360 degree ring).
class Hallucinator {
 public:
  Hallucinator(const Model& model, float angle_min, float angle_increment, int count, float range_min,
               float range_max, py::object angle_max, const std::string& sanitising, py::object no_return_at,
               float sentinel_tolerance, const std::string& nan, const std::string& below_range_min,
               const std::string& fusion, const std::string& invalid_beams, int overlap, bool align_windows,
               bool ring, double ring_start, const std::string& unseen, float horizon, py::object risk_or_none,
               float within_distance)
      : model_(model) {
    Setup setup;
    scan::ScanGeometry& g = setup.geometry;
    g.angle_min = angle_min;
    g.angle_increment = angle_increment;
    g.count = count;
    g.range_min = range_min;
    g.range_max = range_max;
    g.angle_max = angle_max.is_none() ? static_cast<float>(g.angle(count - 1)) : number(angle_max);
    scan::Options& o = setup.options;
    o.sanitising = choose<scan::Sanitising>("sanitising", sanitising,
                                            {{"rep117", scan::Sanitising::rep117()},
                                             {"authors_training", scan::Sanitising::authors_training()}});
    using scan::Reading;
    o.sanitising.nan = choose<Reading>("nan", nan, {{"no_return", Reading::no_return}, {"too_close", Reading::too_close}});
    o.sanitising.below_range_min = choose<Reading>(
        "below_range_min", below_range_min, {{"too_close", Reading::too_close}, {"no_return", Reading::no_return}});
    if (!no_return_at.is_none())
      for (py::handle v : no_return_at) o.sanitising.no_return_at(number(v));
    o.sanitising.sentinel_tolerance = sentinel_tolerance;
    o.fusion = choose<scan::Fusion>("fusion", fusion,
                                    {{"conservative", scan::Fusion::conservative}, {"raw", scan::Fusion::raw}});
    o.invalid_beams = choose<scan::InvalidBeams>(
        "invalid_beams", invalid_beams, {{"keep_input", scan::InvalidBeams::keep_input}, {"finite", scan::InvalidBeams::finite}});
    o.overlap = overlap;
    o.align_windows = align_windows;
    o.ring = ring;
    o.ring_start = ring_start;
    o.unseen = choose<Reading>("unseen", unseen, {{"no_return", Reading::no_return}, {"too_close", Reading::too_close}});
    o.horizon = horizon;
    const float risk = risk_or_none.is_none() ? model.weights().default_risk : number(risk_or_none);
    o.risk = risk;
    o.within_distance = within_distance;
    if (model.weights().shape.head == HeadKind::point && (risk != 0.5f || within_distance != 0.0f))
      throw py::value_error("risk and within_distance need a distributional head; this model has a point head (" +
                            cli::describe(model.weights().shape) + ")");

    std::string error;
    std::unique_ptr<cli::Model> m = cli::make_model(model.weights().shape, error);
    if (!m) throw py::value_error(error);
    if (Status s = m->load(model.weights().bytes.data(), model.weights().bytes.size()); !s)
      throw std::runtime_error(std::string("hallucinate: reloading the weights failed: ") + s.message());
    if (Status s = m->configure(setup.geometry, setup.options); !s) throw py::value_error(s.message());
    pool_ = std::make_shared<Instances>(model.pool()->shared_weights(), std::move(m), setup);
  }

  int count() const { return pool_->setup()->geometry.count; }
  const scan::ScanGeometry& geometry() const { return pool_->setup()->geometry; }
  const scan::Options& options() const { return pool_->setup()->options; }
  const Model& model() const { return model_; }

  py::tuple process(py::handle ranges, py::handle out) {
    Rows r = checked_rows(ranges, out, count(), "ranges");
    ReportCounts total;
    Instances::Lease m = pool_->acquire();
    {
      py::gil_scoped_release unlocked;
      for (py::ssize_t row = 0; row < r.count; ++row)
        total.add(m->process(r.in + row * count(), r.out + row * count()));
    }
    return py::make_tuple(r.result, total);
  }

  // A distributional head: the fused ranges, each beam's spread [m] and P(obstacle within
  // within_distance), all of the input's shape.
  py::tuple process_belief(py::handle ranges) {
    if (model_.weights().shape.head == HeadKind::point)
      throw py::value_error("process_with_belief needs a distributional head; this model has a point head (" +
                            cli::describe(model_.weights().shape) + ")");
    Rows r = checked_rows(ranges, py::none(), count(), "ranges");
    py::array_t<float> spread(r.result.request().shape), within(r.result.request().shape);
    float* sp = spread.mutable_data();
    float* wi = within.mutable_data();
    ReportCounts total;
    Instances::Lease m = pool_->acquire();
    {
      py::gil_scoped_release unlocked;
      const py::ssize_t n = count();
      for (py::ssize_t row = 0; row < r.count; ++row) {
        total.add(m->process(r.in + row * n, r.out + row * n));
        std::copy(m->spread(), m->spread() + n, sp + row * n);
        std::copy(m->probability_within(), m->probability_within() + n, wi + row * n);
      }
    }
    return py::make_tuple(r.result, spread, within, total);
  }

 private:
  Model model_;
  std::shared_ptr<Instances> pool_;
};

const char* reading_name(scan::Reading r) { return r == scan::Reading::no_return ? "no_return" : "too_close"; }

}  // namespace
}  // namespace hallucinate::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace hallucinate::python;
  using hallucinate::scan::ScanGeometry;
  m.doc() = "The compiled core of hallucinate: weights files, the network, the LaserScan front end.";

  py::class_<ReportCounts>(m, "Report", "What one process() call saw: input beams by state, and how many "
                                        "output beams came out nearer than their reading.")
      .def_readonly("valid", &ReportCounts::valid)
      .def_readonly("too_far", &ReportCounts::too_far, "+inf, or at or beyond range_max")
      .def_readonly("too_close", &ReportCounts::too_close, "-inf, or below range_min")
      .def_readonly("invalid", &ReportCounts::invalid, "NaN")
      .def_readonly("sentinel", &ReportCounts::sentinel, "a driver's no-return code (no_return_at)")
      .def_readonly("closer", &ReportCounts::closer, "output beams nearer than the input said: hallucinated obstacles")
      .def("__repr__", [](const ReportCounts& r) {
        return "Report(valid=" + std::to_string(r.valid) + ", too_far=" + std::to_string(r.too_far) +
               ", too_close=" + std::to_string(r.too_close) + ", invalid=" + std::to_string(r.invalid) +
               ", sentinel=" + std::to_string(r.sentinel) + ", closer=" + std::to_string(r.closer) + ")";
      });

  py::class_<Model>(m, "Model",
                    "A loaded weights file and the compiled network its spec chose (hallucinate.load).\n"
                    "Safe to share between threads: a call that finds the network busy gets its own copy.")
      .def_property_readonly("beams", &Model::beams, "N: beams per window, input and output length")
      .def_property_readonly("skip", [](const Model& x) { return x.weights().shape.skip == hallucinate::Skip::add ? "add" : "none"; },
                             "'add' (skip connections) or 'none'")
      .def_property_readonly("gamma", [](const Model& x) { return gamma_text(x.weights().shape); },
                             "the head's exponent as Table I writes it: '1/2', '1', '2' or '4'")
      .def_property_readonly("max_range", [](const Model& x) { return x.weights().max_range; },
                             "s [m]: ranges are divided by it on the way in, multiplied on the way out")
      .def_property_readonly("path", [](const Model& x) { return x.weights().path; })
      .def_property_readonly("spec", [](const Model& x) { return hallucinate::cli::describe(x.weights().shape); },
                             "'126 beams, skip add, gamma 2'")
      .def_property_readonly("head", [](const Model& x) { return hallucinate::head_name(x.weights().shape.head); },
                             "'point' (one range per beam), 'laplace' or 'laplace_mixture' (a belief per beam)")
      .def_property_readonly("components", [](const Model& x) { return x.weights().shape.components; },
                             "the belief's Laplace components per beam (1 for point and laplace)")
      .def_property_readonly("default_risk", [](const Model& x) { return x.weights().default_risk; },
                             "the risk level a Hallucinator uses when given none: the file's metadata\n"
                             "default_risk (chosen on the navigation benchmark), else 0.5 (the median)")
      .def("infer", [](Model& x, py::handle scaled, py::handle out) { return x.run(scaled, out, false, "scaled"); },
           py::arg("scaled"), py::arg("out") = py::none(),
           "The network's own interface: float32 [N] or [scans, N] of range / max_range in [0, 1], the same\n"
           "shape out (written into `out` if given, which may be `scaled` itself). NaN counts as 1 (no\n"
           "return), values are clamped to [0, 1]. The GIL is released while it computes.")
      .def("hallucinate", [](Model& x, py::handle ranges, py::handle out) { return x.run(ranges, out, true, "ranges"); },
           py::arg("ranges"), py::arg("out") = py::none(),
           "Metres in, metres out: float32 [N] or [scans, N] beams at the training resolution (0.5 deg);\n"
           "each row is one window. The same numbers as Network::hallucinate in C++.")
      .def("_time_cpp", &Model::time_cpp, py::arg("ranges"), py::arg("repeats"),
           "Seconds per hallucinate(ranges) call, looped in C++ (hallucinate.benchmark's reference).")
      .def("__repr__", [](const Model& x) {
        return "<hallucinate.Model " + hallucinate::cli::describe(x.weights().shape) + ", max_range " +
               std::to_string(x.weights().max_range) + " m, '" + x.weights().path + "'>";
      });

  m.def("load", &load, py::arg("path"), py::kw_only(), py::arg("beams") = py::none(), py::arg("skip") = py::none(),
        py::arg("gamma") = py::none(),
        "Loads a .safetensors weights file, as the CLI does: the spec comes from its metadata, or from\n"
        "beams (126 | 128), skip ('add' | 'none') and gamma ('1/2', 1, 2, 4) for a bare state_dict.\n"
        "Raises OSError if the file cannot be read, ValueError if it is not weights the CLI accepts.");

  py::class_<Hallucinator>(m, "Hallucinator",
                           "The LaserScan front end for one laser geometry: sanitising, resampling to the model's\n"
                           "0.5 deg, blended windows, fusion. process() maps `count` ranges to `count` ranges of\n"
                           "the same angles. Raises ValueError for a geometry or option it cannot serve.")
      .def(py::init<const Model&, float, float, int, float, float, py::object, const std::string&, py::object, float,
                    const std::string&, const std::string&, const std::string&, const std::string&, int, bool, bool,
                    double, const std::string&, float, py::object, float>(),
           py::arg("model"), py::kw_only(), py::arg("angle_min"), py::arg("angle_increment"), py::arg("count"),
           py::arg("range_min"), py::arg("range_max"), py::arg("angle_max") = py::none(),
           py::arg("sanitising") = "rep117", py::arg("no_return_at") = py::none(),
           py::arg("sentinel_tolerance") = 5e-4f, py::arg("nan") = "no_return", py::arg("below_range_min") = "too_close",
           py::arg("fusion") = "conservative", py::arg("invalid_beams") = "keep_input", py::arg("overlap") = -1,
           py::arg("align_windows") = true, py::arg("ring") = false, py::arg("ring_start") = -M_PI,
           py::arg("unseen") = "no_return", py::arg("horizon") = 0.0f, py::arg("risk") = py::none(),
           py::arg("within_distance") = 0.0f)
      .def_property_readonly("count", &Hallucinator::count, "beams per scan, in and out")
      .def_property_readonly("model", &Hallucinator::model)
      .def_property_readonly("angle_min", [](const Hallucinator& h) { return h.geometry().angle_min; })
      .def_property_readonly("angle_max", [](const Hallucinator& h) { return h.geometry().angle_max; })
      .def_property_readonly("angle_increment", [](const Hallucinator& h) { return h.geometry().angle_increment; })
      .def_property_readonly("range_min", [](const Hallucinator& h) { return h.geometry().range_min; })
      .def_property_readonly("range_max", [](const Hallucinator& h) { return h.geometry().range_max; })
      .def_property_readonly("fusion", [](const Hallucinator& h) {
        return h.options().fusion == hallucinate::scan::Fusion::raw ? "raw" : "conservative"; })
      .def_property_readonly("nan", [](const Hallucinator& h) { return reading_name(h.options().sanitising.nan); })
      .def_property_readonly("risk", [](const Hallucinator& h) { return h.options().risk; })
      .def("_process", &Hallucinator::process, py::arg("ranges"), py::arg("out") = py::none())
      .def("_process_belief", &Hallucinator::process_belief, py::arg("ranges"));

  py::dict logs;
  for (const auto& log : hallucinate::formats::carmen_logs) {
    py::list sentinels;
    for (int i = 0; i < log.sentinel_count; ++i) sentinels.append(log.sentinels[static_cast<std::size_t>(i)]);
    logs[log.name] = py::make_tuple(log.range_max, py::tuple(sentinels));
  }
  m.attr("carmen_logs") = logs;
  // The source tree's shipped model (hallucinate.weights.default_weights() looks elsewhere first).
  m.attr("source_weights") = HALLUCINATE_SOURCE_WEIGHTS;
}
