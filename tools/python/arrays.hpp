// Checking numpy arrays before C++ reads or writes them: float32, native byte order, C-contiguous,
// aligned, shape [beams] or [scans, beams]; `out` also writeable and either the input itself or
// apart from it. Every failure is a ValueError (TypeError for a non-array) naming what is wrong.
#pragma once

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace hallucinate::python {

namespace py = pybind11;

// Rows of `beams` floats, in and out, checked; `result` is the array returned to Python.
struct Rows {
  py::object input;  // held for the call: another thread may drop a list's item while the GIL is released
  const float* in = nullptr;
  float* out = nullptr;
  py::ssize_t count = 0;
  py::ssize_t bytes = 0;  // of `in`, and of `out`
  int ndim = 1;
  py::array result;
};

inline std::string shape_text(const py::array& a) {
  std::string t = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) t += (d ? ", " : "") + std::to_string(a.shape(d));
  return t + (a.ndim() == 1 ? ",)" : ")");
}

inline py::array checked_array(py::handle x, const char* name, int beams) {
  if (!py::isinstance<py::array>(x))
    throw py::type_error(std::string(name) + ": expected a numpy.ndarray of float32, got " +
                         std::string(py::str(py::type::of(x).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(x);
  if (!a.dtype().equal(py::dtype::of<float>()))
    throw py::value_error(std::string(name) + ": dtype is " + std::string(py::str(a.dtype())) +
                          ", expected float32 in native byte order (convert once with .astype(numpy.float32))");
  if (a.ndim() != 1 && a.ndim() != 2)
    throw py::value_error(std::string(name) + ": shape " + shape_text(a) + ", expected (" + std::to_string(beams) +
                          ",) or (scans, " + std::to_string(beams) + ")");
  if (a.shape(a.ndim() - 1) != beams)
    throw py::value_error(std::string(name) + ": shape " + shape_text(a) + ": the last axis must have " +
                          std::to_string(beams) + " beams");
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(std::string(name) + ": array is not C-contiguous (a slice or transpose?): "
                          "pass numpy.ascontiguousarray(x)");
  constexpr int aligned = 0x0100;  // NPY_ARRAY_ALIGNED
  if (!(a.flags() & aligned)) throw py::value_error(std::string(name) + ": array data is not aligned for float32");
  return a;
}

// Whether `bytes_a` bytes at `a` and `bytes_b` at `b` share an address.
inline bool overlap(const void* a, py::ssize_t bytes_a, const void* b, py::ssize_t bytes_b) {
  const char* a0 = static_cast<const char*>(a);
  const char* b0 = static_cast<const char*>(b);
  return bytes_a > 0 && bytes_b > 0 && a0 < b0 + bytes_b && b0 < a0 + bytes_a;
}

// `x` in, `out` (None: a new array) for the result; both [beams] or [scans, beams]. Messages call them
// `name` and `out_name`.
inline Rows checked_rows(py::handle x, py::handle out, int beams, const std::string& name,
                         const std::string& out_name = "out") {
  Rows r;
  py::array in = checked_array(x, name.c_str(), beams);
  r.ndim = int(in.ndim());
  r.count = in.ndim() == 1 ? 1 : in.shape(0);
  if (out.is_none()) {
    std::vector<py::ssize_t> shape{py::ssize_t(beams)};
    if (in.ndim() == 2) shape.insert(shape.begin(), r.count);
    r.result = py::array_t<float>(shape);
  } else {
    py::array o = checked_array(out, out_name.c_str(), beams);
    if (o.ndim() != in.ndim() || (o.ndim() == 2 && o.shape(0) != in.shape(0)))
      throw py::value_error(out_name + ": shape " + shape_text(o) + " differs from " + name + "'s " + shape_text(in));
    if (!o.writeable()) throw py::value_error(out_name + ": array is read-only");
    if (in.data() != o.data() && overlap(in.data(), in.nbytes(), o.data(), o.nbytes()))
      throw py::value_error(out_name + ": overlaps " + name + " without being the same array");
    r.result = o;
  }
  r.input = in;
  r.in = static_cast<const float*>(in.data());
  r.bytes = in.nbytes();
  r.out = static_cast<float*>(r.result.mutable_data());
  return r;
}

}  // namespace hallucinate::python
