// DATA.md's files from Python: samples (and elongation runs), targets and
// drive runs as float64 arrays with their provenance comments; the writers
// write what the CLI writes (atomic, shortest round-trip numbers).
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "app/python/bindings.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"

namespace softik::python {
namespace {

py::dict SamplesDict(const SampleFile& f) {
  std::vector<Vec3> p, tip, measured;
  std::vector<double> t;
  std::vector<long> rep;
  bool has_rep = !f.rows.empty(), has_measured = !f.rows.empty(), has_t = !f.rows.empty();
  for (const auto& r : f.rows) {
    p.push_back(r.pressures_kpa);
    tip.push_back(r.tip_mm);
    has_rep = has_rep && r.rep.has_value();
    has_measured = has_measured && r.measured_kpa.has_value();
    has_t = has_t && r.t_s.has_value();
  }
  py::dict d;
  d["pressures"] = FromVec3s(p);
  d["tips"] = FromVec3s(tip);
  d["rep"] = py::none();
  d["measured"] = py::none();
  d["t"] = py::none();
  if (has_rep) {
    for (const auto& r : f.rows) rep.push_back(*r.rep);
    py::array_t<long> a(static_cast<py::ssize_t>(rep.size()));
    for (std::size_t i = 0; i < rep.size(); ++i) a.mutable_data()[i] = rep[i];
    d["rep"] = a;
  }
  if (has_measured) {
    for (const auto& r : f.rows) measured.push_back(*r.measured_kpa);
    d["measured"] = FromVec3s(measured);
  }
  if (has_t) {
    for (const auto& r : f.rows) t.push_back(*r.t_s);
    d["t"] = FromDoubles(t);
  }
  d["comments"] = f.comments;
  return d;
}

// The (N,) values of an optional column, or empty for None; an input Error
// when its length is not n.
std::vector<double> OptionalColumn(const py::object& values, std::size_t n,
                                   const std::string& what) {
  if (values.is_none()) return {};
  const InArray a = InArray::ensure(values);
  if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n) {
    throw InputError(
        what + ": expected an (N,) array with one value per row (N = " + std::to_string(n) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(a.data()[i]))
      throw InputError(what + ": row " + std::to_string(i) + " is not finite");
  }
  return std::vector<double>(a.data(), a.data() + n);
}

SampleFile MakeSampleFile(const py::object& pressures, const py::object& tips,
                          const py::object& rep, const py::object& measured, const py::object& t,
                          const std::vector<std::string>& comments) {
  const std::vector<Vec3> p = ToVec3s(AsArray(pressures, "pressures"), "pressures");
  const std::vector<Vec3> x = ToVec3s(AsArray(tips, "tips"), "tips");
  if (p.size() != x.size()) {
    throw InputError("samples: " + std::to_string(p.size()) + " pressure rows but " +
                     std::to_string(x.size()) + " tip rows");
  }
  const std::vector<double> reps = OptionalColumn(rep, p.size(), "rep");
  const std::vector<double> times = OptionalColumn(t, p.size(), "t");
  std::vector<Vec3> m;
  if (!measured.is_none()) {
    m = ToVec3s(AsArray(measured, "measured"), "measured");
    if (m.size() != p.size()) throw InputError("measured: expected one row per sample");
  }
  SampleFile f;
  f.comments = comments;
  for (std::size_t i = 0; i < p.size(); ++i) {
    SampleRow r;
    r.pressures_kpa = p[i];
    r.tip_mm = x[i];
    if (!reps.empty()) {
      if (reps[i] != std::floor(reps[i])) throw InputError("rep: expected whole numbers");
      r.rep = static_cast<long>(reps[i]);
    }
    if (!m.empty()) r.measured_kpa = m[i];
    if (!times.empty()) r.t_s = times[i];
    f.rows.push_back(r);
  }
  return f;
}

std::vector<Target> MakeTargets(const py::object& tips, const py::object& t) {
  const std::vector<Vec3> x = ToVec3s(AsArray(tips, "tips"), "tips");
  const std::vector<double> times = OptionalColumn(t, x.size(), "t");
  std::vector<Target> targets(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    targets[i].tip_mm = x[i];
    if (!times.empty()) targets[i].t_s = times[i];
  }
  return targets;
}

py::dict TargetsDict(const std::vector<Target>& targets, const std::vector<std::string>& comments) {
  std::vector<Vec3> tips;
  std::vector<double> t;
  bool has_t = !targets.empty();
  for (const auto& x : targets) {
    tips.push_back(x.tip_mm);
    has_t = has_t && x.t_s.has_value();
    t.push_back(x.t_s.value_or(std::nan("")));
  }
  py::dict d;
  d["tips"] = FromVec3s(tips);
  d["t"] = has_t ? py::object(FromDoubles(t)) : py::object(py::none());
  d["comments"] = comments;
  return d;
}

}  // namespace

py::dict RunDict(const std::vector<RunRow>& run, const std::vector<std::string>& comments) {
  std::vector<Vec3> target, commanded, measured;
  std::vector<double> error;
  std::vector<PredictionStatus> status;
  for (const auto& r : run) {
    target.push_back(r.target_mm);
    commanded.push_back(r.commanded_kpa);
    measured.push_back(r.measured_mm);
    error.push_back(r.error_mm);
    status.push_back(r.status);
  }
  py::dict d;
  d["targets"] = FromVec3s(target);
  d["commanded"] = FromVec3s(commanded);
  d["measured"] = FromVec3s(measured);
  d["error_mm"] = FromDoubles(error);
  d["status"] = StatusArray(status);
  // The noise-free tip (the simulated rig knows it), else None.
  if (RunHasTrueTip(run)) {
    std::vector<Vec3> truth;
    std::vector<double> true_error;
    for (const auto& r : run) {
      truth.push_back(*r.true_mm);
      true_error.push_back(r.true_error_mm);
    }
    d["true_tips"] = FromVec3s(truth);
    d["true_error_mm"] = FromDoubles(true_error);
  } else {
    d["true_tips"] = py::none();
    d["true_error_mm"] = py::none();
  }
  d["comments"] = comments;
  return d;
}

py::dict SamplesToDict(const SampleFile& f) { return SamplesDict(f); }

void BindData(py::module_& m) {
  m.def(
      "read_samples",
      [](const py::object& path) { return SamplesDict(ReadSamples(PathArg(path))); },
      py::arg("path"));
  m.def(
      "read_elongation",
      [](const py::object& path) { return SamplesDict(ReadElongation(PathArg(path))); },
      py::arg("path"));
  m.def(
      "write_samples",
      [](const py::object& path, const py::object& pressures, const py::object& tips,
         const py::object& rep, const py::object& measured, const py::object& t,
         const std::vector<std::string>& comments) {
        WriteSamples(PathArg(path), MakeSampleFile(pressures, tips, rep, measured, t, comments));
      },
      py::arg("path"), py::arg("pressures"), py::arg("tips"), py::arg("rep"), py::arg("measured"),
      py::arg("t"), py::arg("comments"));
  m.def(
      "read_targets",
      [](const py::object& path) {
        const std::string p = PathArg(path);
        const std::vector<Target> targets = ReadTargets(p);
        return TargetsDict(targets, CsvTable::Read(p).comments());
      },
      py::arg("path"));
  m.def(
      "write_targets",
      [](const py::object& path, const py::object& tips, const py::object& t,
         const std::vector<std::string>& comments) {
        WriteTargets(PathArg(path), MakeTargets(tips, t), comments);
      },
      py::arg("path"), py::arg("tips"), py::arg("t"), py::arg("comments"));
  m.def(
      "read_run",
      [](const py::object& path) {
        const std::string p = PathArg(path);
        const std::vector<RunRow> run = ReadRun(p);
        return RunDict(run, CsvTable::Read(p).comments());
      },
      py::arg("path"));
}

}  // namespace softik::python
