// Shared pieces of the Python module's bindings (app/python/*.cc): array
// conversions, the error types, and running long work with the GIL released.
// Private to app/python/.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "models/inverse_model.h"

namespace softik::python {

namespace py = pybind11;

// A float64 array the C++ side reads as rows of three (C order, converted
// from any array-like).
using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Rows of an (N, 3) array, or one row of a (3,) array; throws an input Error
// "`what`: expected an (N, 3) array of float, got shape (...)" otherwise, and
// one naming the row when a value is not finite.
std::vector<Vec3> ToVec3s(const InArray& a, const std::string& what);
// The same checks without the copy.
void CheckRows(const InArray& a, const std::string& what);
// Any array-like as a float64 array; an input Error naming `what` when it
// cannot be one.
InArray AsArray(const py::handle& obj, const std::string& what);
// A fresh (N, 3) float64 array.
py::array_t<double> FromVec3s(const std::vector<Vec3>& rows);
// A fresh (N,) float64 array.
py::array_t<double> FromDoubles(const std::vector<double>& values);
// A fresh (N,) numpy array of status names ("ok", "clamped", "unreachable").
py::array StatusArray(const std::vector<PredictionStatus>& status);
// An optional text argument: "" for None, else str() of a str or os.PathLike.
std::string PathArg(const py::object& path);

// Runs work() on a worker thread with the GIL released, checking for Ctrl-C
// (PyErr_CheckSignals, with the GIL held) every 50 ms. On a signal it sets
// *stop (when non-null), waits for the worker to end, and raises the
// signal's Python exception (KeyboardInterrupt); otherwise returns work()'s
// result or rethrows its exception on the calling thread.
template <typename Work>
auto RunInterruptible(Work&& work, std::atomic<bool>* stop) -> decltype(work()) {
  using Result = decltype(work());
  Result result{};
  std::exception_ptr error;
  std::atomic<bool> done{false};
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        result = work();
      } catch (...) {
        error = std::current_exception();
      }
      done = true;
    });
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (interrupted || done.load()) continue;
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        if (stop != nullptr) *stop = true;
      }
    }
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return result;
}

// A samples file, a drive run and a targets list as the dicts the package's
// Samples, Run and Targets classes are made from (app/python/bind_data.cc).
py::dict SamplesToDict(const SampleFile& file);
py::dict RunDict(const std::vector<RunRow>& run, const std::vector<std::string>& comments);

// The inverse model of a softik.Model (app/python/bind_models.cc).
std::shared_ptr<const InverseModel> ModelOf(const py::object& model);

void BindData(py::module_& m);
void BindModels(py::module_& m);
void BindRigs(py::module_& m);

}  // namespace softik::python
