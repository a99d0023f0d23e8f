// hallucinate._core: the CLI's run-time models (every Table I spec, chosen by the weights file) and
// the scan front end, on numpy arrays without copies. The Python package (python/hallucinate/)
// re-exports these and adds the pure-Python parts (bags, simulator, evaluation).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <iterator>
#include <limits>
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
  // The weights file's default risk level, as the loaded cli::Model says (cli::load_model reads it).
  float default_risk() const { return pool_->default_risk(); }
  const cli::RiskLevels& default_levels() const { return pool_->default_levels(); }
  // The file's risk calibration knots, (asked, belief level) pairs: [] for the identity.
  py::list risk_calibration() const {
    const RiskCalibration<float> c = pool_->risk_calibration();
    py::list out;
    for (int j = 0; j < c.knots(); ++j) out.append(py::make_tuple(c.asked_knot(j), c.belief_knot(j)));
    return out;
  }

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

std::string type_name(py::handle v) { return py::str(py::type::of(v).attr("__name__")); }

// A geometry field as pybind11 converts a float argument: a number (int, float, numpy scalar; not a
// str); a TypeError naming the field for anything else.
double real(py::handle v, const std::string& what) {
  if (!PyNumber_Check(v.ptr()) || PyUnicode_Check(v.ptr()))
    throw py::type_error(what + ": expected a number, got " + type_name(v));
  const double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  return d;
}

// An int (or anything with __index__, e.g. numpy.int64); a TypeError naming the field for a float.
int integer(py::handle v, const std::string& what) {
  PyObject* index = PyNumber_Index(v.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw py::type_error(what + ": expected an int, got " + type_name(v));
  }
  py::object owned = py::reinterpret_steal<py::object>(index);
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(index, &overflow);
  if (overflow != 0 || n < std::numeric_limits<int>::min() || n > std::numeric_limits<int>::max())
    throw py::value_error(what + " = " + std::string(py::str(owned)) + ": out of range");
  return static_cast<int>(n);
}

// One laser's geometry from a LaserScan's fields; field(name) gives each, None when not given. `who`
// starts every message ("Hallucinator: ", "lasers[1]: ").
template <class Field>
scan::ScanGeometry geometry_of(Field&& field, const std::string& who, const char* hint) {
  std::string missing;
  for (const char* k : {"angle_min", "angle_increment", "count", "range_min", "range_max"})
    if (field(k).is_none()) missing += (missing.empty() ? "" : ", ") + std::string(k);
  if (!missing.empty()) throw py::type_error(who + "missing " + missing + hint);
  scan::ScanGeometry g;
  g.angle_min = static_cast<float>(real(field("angle_min"), who + "angle_min"));
  g.angle_increment = static_cast<float>(real(field("angle_increment"), who + "angle_increment"));
  g.count = integer(field("count"), who + "count");
  g.range_min = static_cast<float>(real(field("range_min"), who + "range_min"));
  g.range_max = static_cast<float>(real(field("range_max"), who + "range_max"));
  const py::object angle_max = field("angle_max");
  g.angle_max = angle_max.is_none() ? static_cast<float>(g.angle(g.count - 1))
                                    : static_cast<float>(real(angle_max, who + "angle_max"));
  return g;
}

constexpr const char* laser_fields[] = {"angle_min", "angle_increment", "count", "range_min", "range_max",
                                        "angle_max", "yaw", "x", "y"};

// lasers[l]: a dict of a LaserScan's fields and the mounting yaw, or an object with them as attributes
// (hallucinate.Laser). x and y are the mounting position: only 0 is served (merged by angle only).
scan::Laser laser_of(py::handle item, int l) {
  const std::string who = "lasers[" + std::to_string(l) + "]: ";
  std::function<py::object(const char*)> field;
  if (py::isinstance<py::dict>(item)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    for (auto kv : d) {
      const std::string key = py::str(kv.first);
      if (std::find_if(std::begin(laser_fields), std::end(laser_fields), [&](const char* f) { return key == f; }) ==
          std::end(laser_fields))
        throw py::type_error(who + "unknown field '" + key +
                             "' (a laser has angle_min, angle_increment, count, range_min, range_max, angle_max, "
                             "yaw, x, y)");
    }
    field = [d](const char* k) { return d.contains(k) ? py::object(d[k]) : py::object(py::none()); };
  } else {
    if (!py::hasattr(item, "angle_min") && !py::hasattr(item, "angle_increment"))
      throw py::type_error(who + "expected a dict of a LaserScan's fields and yaw, or a hallucinate.Laser, got " +
                           type_name(item));
    field = [item](const char* k) { return py::hasattr(item, k) ? py::object(item.attr(k)) : py::object(py::none()); };
  }
  scan::Laser laser;
  laser.geometry = geometry_of(field, who, " (a LaserScan's fields)");
  const py::object yaw = field("yaw"), x = field("x"), y = field("y");
  laser.yaw = yaw.is_none() ? 0.0 : real(yaw, who + "yaw");
  const double px = x.is_none() ? 0.0 : real(x, who + "x"), py_ = y.is_none() ? 0.0 : real(y, who + "y");
  if (px != 0.0 || py_ != 0.0)
    throw py::value_error(who + "mounted at x = " + std::string(py::str(py::float_(px))) + ", y = " +
                          std::string(py::str(py::float_(py_))) +
                          " m: lasers are merged by angle only (their yaw), mounting positions are not supported "
                          "yet; give x = y = 0 to merge it as if at the robot centre");
  return laser;
}

struct ReportCounts {
  int valid = 0, too_far = 0, too_close = 0, invalid = 0, sentinel = 0, closer = 0;
  void add(const scan::Report& r) {
    valid += r.input.valid, too_far += r.input.too_far, too_close += r.input.too_close;
    invalid += r.input.invalid, sentinel += r.input.sentinel, closer += r.closer;
  }
};

// The scan front end: one laser's geometry (a sector, or a 360 degree laser's ring), or up to
// cli::Model::max_lasers lasers merged into one ring (`lasers`).
class Hallucinator {
 public:
  Hallucinator(const Model& model, py::object angle_min, py::object angle_increment, py::object count,
               py::object range_min, py::object range_max, py::object angle_max, py::object lasers,
               const std::string& sanitising, py::object no_return_at, float sentinel_tolerance, const std::string& nan,
               const std::string& below_range_min, const std::string& fusion, const std::string& invalid_beams,
               int overlap, bool align_windows, py::object ring, double ring_start, const std::string& unseen,
               float horizon, py::object risk_or_none, py::object far_or_none, float within_distance, bool calibrated_risk)
      : model_(model) {
    Setup setup;
    setup.several = !lasers.is_none();
    const py::object single[] = {angle_min, angle_increment, count, range_min, range_max, angle_max};
    if (setup.several) {
      for (const py::object& f : single)
        if (!f.is_none())
          throw py::type_error("Hallucinator: give one laser's geometry (angle_min, angle_increment, count, range_min, "
                               "range_max) or lasers=[...], not both");
      if (!py::isinstance<py::sequence>(lasers) || py::isinstance<py::str>(lasers) || py::isinstance<py::bytes>(lasers))
        throw py::type_error("lasers: expected a list of lasers (dicts of a LaserScan's fields and yaw, or "
                             "hallucinate.Laser), got " + type_name(lasers));
      const py::sequence list = py::reinterpret_borrow<py::sequence>(lasers);
      for (std::size_t l = 0; l < list.size(); ++l) setup.lasers.push_back(laser_of(list[l], int(l)));
    } else {
      const char* names[] = {"angle_min", "angle_increment", "count", "range_min", "range_max", "angle_max"};
      auto field = [&](const char* k) {
        for (std::size_t i = 0; i < 6; ++i)
          if (std::strcmp(names[i], k) == 0) return single[i];
        return py::object(py::none());
      };
      setup.lasers.push_back(scan::Laser{geometry_of(field, "Hallucinator: ", " (a LaserScan's fields), or lasers=[...]"), 0.0});
    }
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
    o.ring = ring.is_none() ? setup.several : ring.cast<bool>();  // several lasers: a ring unless told otherwise
    o.ring_start = ring_start;
    o.unseen = choose<Reading>("unseen", unseen, {{"no_return", Reading::no_return}, {"too_close", Reading::too_close}});
    o.horizon = horizon;
    // The file's levels as a whole unless asked: risk alone is one level everywhere.
    cli::RiskLevels levels = model.default_levels();
    if (!risk_or_none.is_none()) levels = cli::RiskLevels{number(risk_or_none)};
    if (!far_or_none.is_none()) {
      if (py::isinstance<py::str>(far_or_none)) {
        std::string error;
        if (!cli::parse_far(far_or_none.cast<std::string>(), "far", levels, error)) throw py::value_error(error);
      } else if (py::isinstance<py::sequence>(far_or_none) && py::len(far_or_none) == 2) {
        const py::sequence pair = py::reinterpret_borrow<py::sequence>(far_or_none);
        if (PyBool_Check(pair[0].ptr()) || PyBool_Check(pair[1].ptr()))
          throw py::type_error("far: (D, B) expected as numbers, got a bool");
        const double d = real(pair[0], "far[0], metres"), b = real(pair[1], "far[1], a risk level");
        if (!(d > 0.0) || !std::isfinite(d) || !(b >= 0.001 && b <= 0.999))
          throw py::value_error("far " + std::string(py::repr(far_or_none)) +
                                ": (D, B) expected, beyond D metres (> 0) the risk level B in [0.001, 0.999]");
        levels.far_from = static_cast<float>(d);
        levels.far_risk = static_cast<float>(b);
      } else {
        throw py::type_error("far: expected (D, B), 'D:B' (beyond D metres the risk level B) or 'off', got " +
                             type_name(far_or_none));
      }
    }
    levels.apply(o);
    o.within_distance = within_distance;
    o.calibrated_risk = calibrated_risk;
    if (model.weights().shape.head == HeadKind::point &&
        (levels.risk != 0.5f || !far_or_none.is_none() || within_distance != 0.0f || !calibrated_risk))
      throw py::value_error("risk, far, within_distance and calibrated_risk need a distributional head; this model has a point head (" +
                            cli::describe(model.weights().shape) + ")");

    std::string error;
    std::unique_ptr<cli::Model> m = cli::make_model(model.weights().shape, error);
    if (!m) throw py::value_error(error);
    if (Status s = m->load(model.weights().bytes.data(), model.weights().bytes.size()); !s)
      throw std::runtime_error(std::string("hallucinate: reloading the weights failed: ") + s.message());
    m->set_default_levels(model.default_levels());
    if (Status s = setup.configure(*m); !s) throw py::value_error(s.message());
    pool_ = std::make_shared<Instances>(model.pool()->shared_weights(), std::move(m), setup);
  }

  const Setup& setup() const { return *pool_->setup(); }
  int count() const { return setup().lasers.front().geometry.count; }
  const scan::ScanGeometry& geometry() const { return setup().lasers.front().geometry; }
  const scan::Options& options() const { return setup().options; }
  const Model& model() const { return model_; }
  // The grid the lasers are merged on, as an instance of the pipeline planned it.
  scan::Grid grid() const { return pool_->acquire()->grid(); }

  // ranges (and out) for one laser: an array; for lasers=[...]: a list of one array per laser.
  py::tuple process(py::handle ranges, py::handle out) {
    std::vector<Rows> rows = checked(ranges, out);
    ReportCounts total;
    Instances::Lease m = pool_->acquire();
    {
      py::gil_scoped_release unlocked;
      for (py::ssize_t row = 0; row < rows.front().count; ++row) total.add(run(*m, rows, row));
    }
    return py::make_tuple(results(rows), total);
  }

  // A distributional head: the fused ranges, each beam's spread [m] and P(obstacle within
  // within_distance), all of the input's shapes.
  py::tuple process_belief(py::handle ranges) {
    if (model_.weights().shape.head == HeadKind::point)
      throw py::value_error("process_with_belief needs a distributional head; this model has a point head (" +
                            cli::describe(model_.weights().shape) + ")");
    std::vector<Rows> rows = checked(ranges, py::none());
    std::vector<Rows> spread = alike(rows), within = alike(rows);
    ReportCounts total;
    Instances::Lease m = pool_->acquire();
    {
      py::gil_scoped_release unlocked;
      for (py::ssize_t row = 0; row < rows.front().count; ++row) {
        total.add(run(*m, rows, row));
        for (std::size_t l = 0; l < rows.size(); ++l) {
          const py::ssize_t n = setup().lasers[l].geometry.count;
          std::copy(m->spread(int(l)), m->spread(int(l)) + n, spread[l].out + row * n);
          std::copy(m->probability_within(int(l)), m->probability_within(int(l)) + n, within[l].out + row * n);
        }
      }
    }
    return py::make_tuple(results(rows), results(spread), results(within), total);
  }

  // The fused ranges and the lasers merged on the model's grid: the network's input (scaled, 1: no
  // return) and its blended output [m], [grid beams] or [scans, grid beams] each.
  py::tuple process_grid(py::handle ranges) {
    std::vector<Rows> rows = checked(ranges, py::none());
    ReportCounts total;
    Instances::Lease m = pool_->acquire();
    const py::ssize_t beams = m->grid().beams;
    Rows grid_in = alike(rows.front(), beams), grid_out = alike(rows.front(), beams);
    {
      py::gil_scoped_release unlocked;
      for (py::ssize_t row = 0; row < rows.front().count; ++row) {
        total.add(run(*m, rows, row));
        std::copy(m->network_input(), m->network_input() + beams, grid_in.out + row * beams);
        std::copy(m->network_output(), m->network_output() + beams, grid_out.out + row * beams);
      }
    }
    return py::make_tuple(results(rows), grid_in.result, grid_out.result, total);
  }

 private:
  // The arrays of one call, checked before any work: one Rows per laser, all with the same number of
  // scans, no output overlapping another laser's input or output.
  std::vector<Rows> checked(py::handle ranges, py::handle out) const {
    const Setup& s = setup();
    if (!s.several) return {checked_rows(ranges, out, count(), "ranges")};
    const std::size_t n = s.lasers.size();
    auto list_of = [&](py::handle x, const std::string& name) {
      if (py::isinstance<py::array>(x) || py::isinstance<py::str>(x) || py::isinstance<py::bytes>(x) ||
          !py::isinstance<py::sequence>(x))
        throw py::type_error(name + ": expected a list of " + std::to_string(n) +
                             " float32 arrays, one per laser, got " + type_name(x));
      py::sequence seq = py::reinterpret_borrow<py::sequence>(x);
      if (seq.size() != n)
        throw py::value_error(name + ": " + std::to_string(seq.size()) + " arrays given; this Hallucinator has " +
                              std::to_string(n) + " lasers");
      return seq;
    };
    const py::sequence in = list_of(ranges, "ranges");
    const py::object outs = out.is_none() ? py::object(py::none()) : py::object(list_of(out, "out"));
    std::vector<Rows> rows;
    for (std::size_t l = 0; l < n; ++l) {
      const std::string k = "[" + std::to_string(l) + "]";
      const py::object o = outs.is_none() ? py::object(py::none()) : py::object(outs[py::int_(l)]);
      if (!outs.is_none() && o.is_none())
        throw py::type_error("out" + k + ": expected a numpy.ndarray of float32, got NoneType");
      rows.push_back(checked_rows(in[l], o, s.lasers[l].geometry.count, "ranges" + k, "out" + k));
      const Rows& r = rows.back();
      if (r.ndim != rows.front().ndim || r.count != rows.front().count)
        throw py::value_error("ranges" + k + ": shape " + shape_text(py::reinterpret_borrow<py::array>(r.input)) +
                              " but ranges[0] " + shape_text(py::reinterpret_borrow<py::array>(rows.front().input)) +
                              ": every laser needs the same number of scans");
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const std::string oa = "out[" + std::to_string(a) + "]";
        if (a != b && overlap(rows[a].out, rows[a].bytes, rows[b].in, rows[b].bytes))
          throw py::value_error(oa + ": overlaps ranges[" + std::to_string(b) + "], another laser's input");
        if (a < b && overlap(rows[a].out, rows[a].bytes, rows[b].out, rows[b].bytes))
          throw py::value_error(oa + ": overlaps out[" + std::to_string(b) + "]");
      }
    return rows;
  }

  // One scan (row `row` of every laser's arrays) through an instance; no Python object is touched.
  scan::Report run(cli::Model& m, const std::vector<Rows>& rows, py::ssize_t row) const {
    const Setup& s = setup();
    if (!s.several) return m.process(rows[0].in + row * count(), rows[0].out + row * count());
    const float* in[cli::Model::max_lasers];
    float* out[cli::Model::max_lasers];
    for (std::size_t l = 0; l < rows.size() && l < std::size_t(cli::Model::max_lasers); ++l) {
      const py::ssize_t n = s.lasers[l].geometry.count;
      in[l] = rows[l].in + row * n;
      out[l] = rows[l].out + row * n;
    }
    return m.process_lasers(in, out);
  }

  // A new float32 array of `r`'s scans and `beams` beams.
  static Rows alike(const Rows& r, py::ssize_t beams) {
    Rows a;
    std::vector<py::ssize_t> shape{beams};
    if (r.ndim == 2) shape.insert(shape.begin(), r.count);
    a.result = py::array_t<float>(shape);
    a.out = static_cast<float*>(a.result.mutable_data());
    a.count = r.count;
    a.ndim = r.ndim;
    return a;
  }
  std::vector<Rows> alike(const std::vector<Rows>& rows) const {
    std::vector<Rows> a;
    for (std::size_t l = 0; l < rows.size(); ++l) a.push_back(alike(rows[l], setup().lasers[l].geometry.count));
    return a;
  }
  // What Python gets: the array for one laser, a list of them for lasers=[...].
  py::object results(const std::vector<Rows>& rows) const {
    if (!setup().several) return rows.front().result;
    py::list list;
    for (const Rows& r : rows) list.append(r.result);
    return std::move(list);
  }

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
      .def_property_readonly("default_far", [](const Model& m) -> py::object {
        const hallucinate::cli::RiskLevels& l = m.default_levels();
        if (!l.far()) return py::none();
        return py::make_tuple(l.far_from, l.far_risk); },
        "(D, B) of the file's metadata default_far: beyond D metres a Hallucinator given no risk\n"
        "fuses r at the level B; None when the file has none")
      .def_property_readonly("default_risk", &Model::default_risk,
                             "the risk level a Hallucinator uses when given none: the file's metadata\n"
                             "default_risk (chosen on the navigation benchmark), else 0.5 (the median)")
      .def_property_readonly("risk_calibration", &Model::risk_calibration,
                             "the file's map from an asked risk level to its belief's own (metadata risk_calibration,\n"
                             "fitted on validation scenes): [(asked, belief level), ...] as the float network holds them,\n"
                             "linear between them and "
                             "through (0, 0) and (1, 1); [] when the file has none (the levels are the belief's)")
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
                           "The LaserScan front end for one laser geometry, or for up to 3 lasers merged into one\n"
                           "360 deg ring (lasers=[...]): sanitising, resampling to the model's 0.5 deg, blended\n"
                           "windows, fusion. process() maps each laser's ranges to ranges of the same angles.\n"
                           "Raises ValueError for a geometry or option it cannot serve.")
      .def(py::init<const Model&, py::object, py::object, py::object, py::object, py::object, py::object, py::object,
                    const std::string&, py::object, float, const std::string&, const std::string&, const std::string&,
                    const std::string&, int, bool, py::object, double, const std::string&, float, py::object, py::object, float, bool>(),
           py::arg("model"), py::kw_only(), py::arg("angle_min") = py::none(), py::arg("angle_increment") = py::none(),
           py::arg("count") = py::none(), py::arg("range_min") = py::none(), py::arg("range_max") = py::none(),
           py::arg("angle_max") = py::none(), py::arg("lasers") = py::none(),
           py::arg("sanitising") = "rep117", py::arg("no_return_at") = py::none(),
           py::arg("sentinel_tolerance") = 5e-4f, py::arg("nan") = "no_return", py::arg("below_range_min") = "too_close",
           py::arg("fusion") = "conservative", py::arg("invalid_beams") = "keep_input", py::arg("overlap") = -1,
           py::arg("align_windows") = true, py::arg("ring") = py::none(), py::arg("ring_start") = -M_PI,
           py::arg("unseen") = "no_return", py::arg("horizon") = 0.0f, py::arg("risk") = py::none(),
           py::arg("far") = py::none(), py::arg("within_distance") = 0.0f, py::arg("calibrated_risk") = true)
      .def_property_readonly("count", &Hallucinator::count, "beams per scan, in and out (of the first laser)")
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
      .def_property_readonly("far", [](const Hallucinator& h) -> py::object {
        const auto& o = h.options();
        if (o.far_risk <= 0.0f) return py::none();
        return py::make_tuple(o.far_from, o.far_risk); },
        "(D, B): beyond D metres the fused range is r at the level B; None: risk everywhere")
      .def_property_readonly("calibrated_risk", [](const Hallucinator& h) { return h.options().calibrated_risk; },
                             "whether risk is read through the file's risk_calibration (and P(within) given through it)")
      .def_property_readonly("ring", [](const Hallucinator& h) { return h.options().ring; },
                             "whether the beams are merged into a 360 deg ring that wraps round")
      .def_property_readonly("grid_beams", [](const Hallucinator& h) { return h.grid().beams; },
                             "beams of the model's grid the lasers are merged on (720 for a ring at 0.5 deg)")
      .def_property_readonly("grid_start", [](const Hallucinator& h) { return h.grid().start; },
                             "[rad] robot-frame angle of grid beam 0 (ring_start for a ring)")
      .def_property_readonly("grid_increment", [](const Hallucinator& h) { return h.grid().increment; },
                             "[rad] between grid beams: the model's training resolution")
      .def_property_readonly("_several", [](const Hallucinator& h) { return h.setup().several; })
      .def_property_readonly("_lasers", [](const Hallucinator& h) {
        py::list list;
        for (const hallucinate::scan::Laser& l : h.setup().lasers) {
          const ScanGeometry& g = l.geometry;
          list.append(py::dict(py::arg("angle_min") = g.angle_min, py::arg("angle_increment") = g.angle_increment,
                               py::arg("count") = g.count, py::arg("range_min") = g.range_min,
                               py::arg("range_max") = g.range_max, py::arg("angle_max") = g.angle_max,
                               py::arg("yaw") = l.yaw));
        }
        return list; })
      .def("_process", &Hallucinator::process, py::arg("ranges"), py::arg("out") = py::none())
      .def("_process_belief", &Hallucinator::process_belief, py::arg("ranges"))
      .def("_process_grid", &Hallucinator::process_grid, py::arg("ranges"));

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
