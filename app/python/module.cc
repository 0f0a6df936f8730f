// The extension module softik._softik: the error types, the array helpers
// shared by the bindings, and the registration of every binding file. The
// package's __init__.py builds the documented API on it.
#include <cmath>
#include <cstring>
#include <string>

#include "app/python/bindings.h"
#include "core/error.h"
#include "core/version.h"

namespace softik::python {

void CheckRows(const InArray& a, const std::string& what) {
  const bool one_row = a.ndim() == 1 && a.shape(0) == 3;
  if (!one_row && !(a.ndim() == 2 && a.shape(1) == 3)) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    }
    shape += a.ndim() == 1 ? ",)" : ")";
    throw InputError(what + ": expected an (N, 3) array of float, got shape " + shape);
  }
  const py::ssize_t n = one_row ? 1 : a.shape(0);
  const double* data = a.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(data[3 * i]) || !std::isfinite(data[3 * i + 1]) ||
        !std::isfinite(data[3 * i + 2])) {
      throw InputError(what + ": row " + std::to_string(i) +
                       " is not finite (DATA.md: every value is)");
    }
  }
}

std::vector<Vec3> ToVec3s(const InArray& a, const std::string& what) {
  CheckRows(a, what);
  const std::size_t n = a.ndim() == 1 ? 1 : static_cast<std::size_t>(a.shape(0));
  const double* data = a.data();
  std::vector<Vec3> rows(n);
  for (std::size_t i = 0; i < n; ++i) rows[i] = Vec3(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
  return rows;
}

InArray AsArray(const py::handle& obj, const std::string& what) {
  InArray a = InArray::ensure(obj);
  if (!a)
    throw InputError(what + ": expected an (N, 3) array of float, got " +
                     std::string(py::repr(obj)));
  return a;
}

py::array_t<double> FromVec3s(const std::vector<Vec3>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  double* data = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int k = 0; k < 3; ++k) data[3 * i + static_cast<std::size_t>(k)] = rows[i][k];
  }
  return out;
}

py::array_t<double> FromDoubles(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  if (!values.empty())
    std::memcpy(out.mutable_data(), values.data(), values.size() * sizeof(double));
  return out;
}

py::array StatusArray(const std::vector<PredictionStatus>& status) {
  constexpr std::size_t kWidth = 11;  // "unreachable"
  py::array out(py::dtype("<U11"),
                std::vector<py::ssize_t>{static_cast<py::ssize_t>(status.size())});
  auto* data = static_cast<char32_t*>(out.mutable_data());
  std::memset(data, 0, status.size() * kWidth * sizeof(char32_t));
  for (std::size_t i = 0; i < status.size(); ++i) {
    const std::string_view name = ToString(status[i]);
    for (std::size_t k = 0; k < name.size() && k < kWidth; ++k) {
      data[i * kWidth + k] = static_cast<char32_t>(name[k]);
    }
  }
  return out;
}

std::string PathArg(const py::object& path) {
  if (path.is_none()) return "";
  py::object os = py::module_::import("os");
  return py::str(os.attr("fspath")(path));
}

namespace {

// softik.InputError, a ValueError: bad input, with the CLI's message.
PyObject* g_input_error = nullptr;

}  // namespace

}  // namespace softik::python

PYBIND11_MODULE(_softik, m) {
  namespace py = pybind11;
  using namespace softik::python;
  m.doc() = "softik's C++ core (use the package softik)";
  g_input_error = PyErr_NewException("softik.InputError", PyExc_ValueError, nullptr);
  m.attr("InputError") = py::handle(g_input_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const softik::Error& e) {
      PyErr_SetString(e.kind() == softik::ErrorKind::kInput ? g_input_error : PyExc_RuntimeError,
                      e.what());
    }
  });
  m.attr("__version__") = std::string(softik::kVersion);
  BindData(m);
  BindModels(m);
  BindRigs(m);
}
