// Rigs, collection, the figure-8, driving and the paper's study from Python,
// the same library calls as `softik collect`, `trajectory figure8`, `drive`
// and `study paper`. Long work runs with the GIL released.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "app/cli_common.h"
#include "app/python/bindings.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/seed.h"
#include "hw/collect.h"
#include "hw/rig_factory.h"
#include "hw/sim_rig.h"
#include "studies/bp_training.h"
#include "studies/drive.h"
#include "studies/figure8.h"
#include "studies/study_paper.h"
#include "studies/sweep.h"

namespace softik::python {
namespace {

// A rig and the lock that keeps Python threads from using it at once.
struct PyRig {
  std::unique_ptr<Rig> rig;
  std::unique_ptr<std::mutex> lock = std::make_unique<std::mutex>();
};

Vec3 One(const py::object& obj, const std::string& what) {
  const InArray a = AsArray(obj, what);
  if (a.ndim() != 1) throw InputError(what + ": expected 3 values");
  return ToVec3s(a, what)[0];
}

py::array_t<double> Vec(const Vec3& v) {
  py::array_t<double> out(3);
  for (int k = 0; k < 3; ++k) out.mutable_data()[k] = v[k];
  return out;
}

std::shared_ptr<PyRig> MakePyRig(const std::string& spec, const std::string& config,
                                 std::uint64_t seed, bool ideal, const std::string& limits,
                                 const std::string& cameras) {
  app::RigArgs a;
  a.rig = spec;
  a.rig_config = config;
  a.cameras = cameras;
  a.ideal = ideal;
  a.limits = limits;
  auto r = std::make_shared<PyRig>();
  r->rig = MakeRig(app::MakeRigOptions(a, seed));
  return r;
}

SimRig& RequireSim(PyRig& r, const char* what) {
  auto* sim = dynamic_cast<SimRig*>(r.rig.get());
  if (sim == nullptr) throw InputError(std::string(what) + " needs the simulated rig's model");
  return *sim;
}

// work() with the rig locked: Guarded on a worker thread (no GIL held),
// Locked from the calling thread (releases the GIL meanwhile).
template <typename Work>
auto Guarded(PyRig& r, Work&& work) -> decltype(work()) {
  std::lock_guard<std::mutex> guard(*r.lock);
  return work();
}
template <typename Work>
auto Locked(PyRig& r, Work&& work) -> decltype(work()) {
  py::gil_scoped_release release;
  return Guarded(r, work);
}

py::dict GridOn(PyRig& r, const py::object& levels, int level_count, int repeats) {
  GridProtocol g;
  if (py::isinstance<py::str>(levels)) {
    g.levels_kpa = ParseLevels(levels.cast<std::string>(), "levels");
  } else if (!levels.is_none()) {
    g.levels_kpa = levels.cast<std::vector<double>>();
  }
  g.level_count = level_count;
  g.repeats = repeats;
  const SampleFile f = RunInterruptible(
      [&] { return Guarded(r, [&] { return softik::CollectGrid(*r.rig, g); }); }, nullptr);
  return SamplesToDict(f);
}

py::dict ElongationOn(PyRig& r, double step_kpa, int repeats) {
  ElongationProtocol e;
  e.step_kpa = step_kpa;
  e.repeats = repeats;
  const SampleFile f = RunInterruptible(
      [&] { return Guarded(r, [&] { return softik::CollectElongation(*r.rig, e); }); }, nullptr);
  return SamplesToDict(f);
}

py::dict Figure8Targets(PyRig& r, int waypoints, double half_width_x, double half_width_y,
                        double centre_x, double centre_y, double fill, double mean_pressure,
                        double margin) {
  Figure8Options o;
  o.waypoints = waypoints;
  o.half_width_x_mm = half_width_x;
  o.half_width_y_mm = half_width_y;
  o.centre_x_mm = centre_x;
  o.centre_y_mm = centre_y;
  o.workspace_fill = fill;
  o.mean_pressure_kpa = mean_pressure;
  o.margin_pct = margin;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(why);
  SimRig& sim = RequireSim(r, "figure8");
  const Figure8 f = Locked(r, [&] {
    return MakeFigure8(
        o, [&sim](const Vec3& p) { return sim.EquilibriumTip(p); }, sim.limits());
  });
  std::vector<std::string> comments = f.comments;
  comments.push_back("checked on simulated rig " + sim.Describe());
  py::dict d;
  d["tips"] = FromVec3s(f.targets_mm);
  std::vector<double> t;
  bool has_t = true;
  for (const Target& x : ToTargets(f)) {
    has_t = has_t && x.t_s.has_value();
    t.push_back(x.t_s.value_or(0.0));
  }
  d["t"] = has_t ? py::object(FromDoubles(t)) : py::object(py::none());
  d["comments"] = comments;
  return d;
}

py::dict DriveRun(const py::object& model_obj, const py::object& targets_in, PyRig& r,
                  int measurements, const std::string& out) {
  const std::shared_ptr<const InverseModel> model = ModelOf(model_obj);
  const std::vector<Vec3> targets = ToVec3s(AsArray(targets_in, "targets"), "targets");
  DriveOptions o;
  o.measurements_per_waypoint = measurements;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(why);
  const std::vector<RunRow> run = RunInterruptible(
      [&] { return Guarded(r, [&] { return Drive(*model, *r.rig, targets, o); }); }, nullptr);
  const std::vector<std::string> comments = DriveComments(*model, *r.rig);
  if (!out.empty()) WriteRun(out, run, comments);
  py::dict d = RunDict(run, comments);
  d["length_at_rest_mm"] = r.rig->length_at_rest_mm();
  return d;
}

// `softik sweep hidden|lr --data DATA --json ...` (Figs. 5 and 6): the
// --json object, as a JSON text. Options as the CLI spells them.
std::string Sweep(const std::string& kind, const std::string& data, std::uint64_t seed, int threads,
                  const py::dict& options) {
  if (kind != "hidden" && kind != "lr")
    throw InputError("sweep: unknown kind '" + kind + "' (expected hidden|lr)");
  if (threads < 0) throw InputError("--threads: must be >= 0 (0: all cores)");
  BpTrainSettings training;
  HiddenSweepOptions hidden;
  LrSweepOptions lr;
  std::string limits = "0:200", split = "paper";
  double validation = 0.2;
  for (const auto& [k, v] : options) {
    std::string key = py::str(k);
    for (char& c : key) c = c == '_' ? '-' : c;
    if (key == "from-") key = "from";
    try {
      if (key == "epochs")
        training.max_iterations = v.cast<int>();
      else if (key == "goal")
        training.goal_mse = v.cast<double>();
      else if (key == "gd-mode")
        training.gd_mode = v.cast<std::string>();
      else if (key == "input-decay")
        training.input_decay = v.cast<double>();
      else if (key == "validation")
        validation = v.cast<double>();
      else if (key == "split")
        split = v.cast<std::string>();
      else if (key == "limits")
        limits = v.cast<std::string>();
      else if (key == "repeats")
        hidden.repeats = lr.repeats = v.cast<int>();
      else if (key == "trainers")
        hidden.trainers = lr.trainers = v.cast<std::vector<std::string>>();
      else if (kind == "hidden" && key == "from")
        hidden.from = v.cast<int>();
      else if (kind == "hidden" && key == "to")
        hidden.to = v.cast<int>();
      else if (kind == "hidden" && key == "lr")
        hidden.lr = v.cast<double>();
      else if (kind == "lr" && key == "lrs")
        lr.lrs = v.cast<std::vector<double>>();
      else if (kind == "lr" && key == "hidden")
        lr.hidden = v.cast<int>();
      else
        throw InputError("sweep " + kind + ": unknown option '" + std::string(py::str(k)) + "'");
    } catch (const py::cast_error&) {
      throw InputError("--" + key + ": wrong type " + std::string(py::repr(v)));
    }
  }
  if (kind == "lr" &&
      std::find(lr.trainers.begin(), lr.trainers.end(), "gd") == lr.trainers.end()) {
    throw InputError("--trainers: the learning-rate sweep needs gd");
  }
  const auto specs = kind == "hidden" ? HiddenSweepSpecs(hidden, DeriveSeed(seed, 101))
                                      : LrSweepSpecs(lr, DeriveSeed(seed, 102));
  const PressureLimits lim = ParseLimits(limits, "--limits");
  const Pairs pairs = AverageRepetitions(ReadSamples(data));
  const SweepData sweep_data =
      MakeSweepData(pairs, ParseSplit(split), validation, DeriveSeed(seed, 100), lim);
  const TrainCallback train = MakeBpTrainCallback(training, lim);
  const auto runs = RunInterruptible(
      [&] { return RunSweep(specs, sweep_data, train, threads, "sweep " + kind); }, nullptr);
  nlohmann::ordered_json best;
  if (kind == "hidden") {
    const HiddenChoice c = ChooseHidden(runs);
    best = {{"trainer", c.trainer},
            {"hidden", c.hidden},
            {"run", c.run},
            {"median_validation_r2", JsonDouble(c.median_validation_r2)},
            {"test_r2", JsonDouble(runs[c.run].test.r2)},
            {"rule", "highest median validation R^2"}};
  } else {
    const LrChoice c = ChooseLr(runs, "gd");
    best = {{"trainer", c.trainer},
            {"lr", c.lr},
            {"run", c.run},
            {"mean_validation_loss", JsonDouble(c.mean_validation_loss)},
            {"test_r2", JsonDouble(runs[c.run].test.r2)},
            {"rule", "lowest mean final validation loss"}};
  }
  return SweepJson(kind, runs, best, true).dump();
}

// `softik study paper --out OUT ...` with the options as the CLI spells them.
py::dict StudyPaper(const std::string& out, const py::dict& options) {
  PaperStudyOptions o;
  o.out_dir = out;
  app::RigArgs rig;
  bool quick = false, no_pointer = false;
  std::string levels;
  int repeats = -1, from = -1, to = -1, epochs = -1, waypoints = -1, grid_repeats = -1;
  std::vector<double> lrs;
  std::vector<std::string> trainers;
  const auto num = [](const py::handle& v, const std::string& key) {
    try {
      return v.cast<double>();
    } catch (const py::cast_error&) {
      throw InputError("--" + key + ": expected a number");
    }
  };
  const auto count = [](const py::handle& v, const std::string& key) {
    if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v) || v.cast<long>() < 0) {
      throw InputError("--" + key + ": expected a non-negative integer");
    }
    return v.cast<int>();
  };
  const auto text = [](const py::handle& v, const std::string& key) {
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    try {
      return PathArg(py::reinterpret_borrow<py::object>(v));
    } catch (const py::error_already_set&) {
      throw InputError("--" + key + ": expected a string");
    }
  };
  for (const auto& [k, v] : options) {
    std::string key = py::str(k);
    for (char& c : key) c = c == '_' ? '-' : c;
    if (key == "from-") key = "from";
    try {
      if (key == "seed")
        o.seed = v.cast<std::uint64_t>();
      else if (key == "threads")
        o.threads = count(v, key);
      else if (key == "quick")
        quick = v.cast<bool>();
      else if (key == "no-pointer")
        no_pointer = v.cast<bool>();
      else if (key == "data")
        o.samples_path = text(v, key);
      else if (key == "elongation")
        o.elongation_path = text(v, key);
      else if (key == "rig")
        rig.rig = text(v, key);
      else if (key == "rig-config")
        rig.rig_config = text(v, key);
      else if (key == "cameras")
        rig.cameras = text(v, key);
      else if (key == "limits")
        rig.limits = text(v, key);
      else if (key == "repeats")
        repeats = count(v, key);
      else if (key == "from")
        from = count(v, key);
      else if (key == "to")
        to = count(v, key);
      else if (key == "trainers")
        trainers = v.cast<std::vector<std::string>>();
      else if (key == "lrs")
        lrs = v.cast<std::vector<double>>();
      else if (key == "epochs")
        epochs = count(v, key);
      else if (key == "goal")
        o.training.goal_mse = num(v, key);
      else if (key == "waypoints")
        waypoints = count(v, key);
      else if (key == "levels")
        levels = text(v, key);
      else if (key == "grid-repeats")
        grid_repeats = count(v, key);
      else if (key == "validation")
        o.validation_fraction = num(v, key);
      else if (key == "cap-mm")
        o.cap_mm = num(v, key);
      else if (key == "fit-d")
        o.fit_chamber_offset = v.cast<bool>();
      else if (key == "gd-mode")
        o.training.gd_mode = text(v, key);
      else if (key == "input-decay")
        o.training.input_decay = num(v, key);
      else if (key == "gnuplot")
        o.gnuplot = text(v, key);
      else
        throw InputError("study_paper: unknown option '" + std::string(py::str(k)) + "'");
    } catch (const py::cast_error&) {
      throw InputError("--" + key + ": wrong type " + std::string(py::repr(v)));
    }
  }
  if (quick) o.MakeQuick();
  if (repeats >= 0) o.hidden.repeats = repeats;
  if (from >= 0) o.hidden.from = from;
  if (to >= 0) o.hidden.to = to;
  if (!trainers.empty()) o.hidden.trainers = trainers;
  if (!lrs.empty()) o.lr.lrs = lrs;
  if (epochs >= 0) o.training.max_iterations = epochs;
  if (waypoints >= 0) o.figure8.waypoints = waypoints;
  if (grid_repeats >= 0) o.grid_repeats = o.elongation_repeats = grid_repeats;
  if (!levels.empty()) o.grid_levels_kpa = ParseLevels(levels, "--levels");
  o.rig = app::MakeRigOptions(rig, o.seed);
  o.pointer_path = no_pointer ? "" : DefaultPointerPath();
  const PaperStudyResult r = RunInterruptible([&] { return RunPaperStudy(o); }, nullptr);
  py::list table;
  for (const Table1Row& row : r.table1) {
    py::dict d;
    d["model"] = row.model;
    d["mean_mm"] = row.position.mean_mm;
    d["max_mm"] = row.position.max_mm;
    d["std_mm"] = row.position.std_mm;
    d["mean_pct_length"] = row.position.mean_pct_length;
    d["mape_pct"] = row.pressure.mape_pct;
    d["max_ape_pct"] = row.pressure.max_ape_pct;
    d["r2"] = row.pressure.r2;
    table.append(d);
  }
  py::dict d;
  d["out_dir"] = r.out_dir;
  d["table1"] = table;
  d["best_model"] = r.best_model;
  d["best_path"] = r.best_path;
  d["seconds"] = r.seconds;
  d["pointer_error"] = r.pointer_error;
  return d;
}

}  // namespace

void BindRigs(py::module_& m) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::class_<PyRig, std::shared_ptr<PyRig>>(
      m, "Rig", "a rig: the simulated one, or one named by --rig's spec")
      .def(py::init(&MakePyRig), py::arg("spec"), py::arg("config"), py::arg("seed"),
           py::arg("ideal"), py::arg("limits"), py::arg("cameras"))
      .def_property_readonly("limits",
                             [](const PyRig& r) {
                               return py::make_tuple(r.rig->limits().min_kpa,
                                                     r.rig->limits().max_kpa);
                             })
      .def_property_readonly("length_at_rest_mm",
                             [](const PyRig& r) { return r.rig->length_at_rest_mm(); })
      .def_property_readonly("description", [](const PyRig& r) { return r.rig->Describe(); })
      .def_property_readonly("elapsed_s", [](const PyRig& r) { return r.rig->ElapsedSeconds(); })
      .def(
          "command",
          [](PyRig& r, const py::object& p) {
            const Vec3 v = One(p, "pressures");
            Locked(r, [&] {
              r.rig->SetPressures(v);
              return 0;
            });
          },
          py::arg("pressures"))
      .def("measure", [](PyRig& r) { return Vec(Locked(r, [&] { return r.rig->MeasureTip(); })); })
      .def("read_pressures",
           [](PyRig& r) { return Vec(Locked(r, [&] { return r.rig->ReadPressures(); })); })
      .def("vent",
           [](PyRig& r) {
             Locked(r, [&] {
               r.rig->Vent();
               return 0;
             });
           })
      .def(
          "equilibrium_tip",
          [](PyRig& r, const py::object& p) {
            const Vec3 v = One(p, "pressures");
            SimRig& sim = RequireSim(r, "equilibrium_tip");
            return Vec(Locked(r, [&] { return sim.EquilibriumTip(v); }));
          },
          py::arg("pressures"))
      .def("collect_grid", &GridOn, py::arg("levels"), py::arg("level_count"), py::arg("repeats"))
      .def("collect_elongation", &ElongationOn, py::arg("step_kpa"), py::arg("repeats"))
      .def("figure8", &Figure8Targets, py::arg("waypoints") = 41, py::arg("half_width_x") = nan,
           py::arg("half_width_y") = nan, py::arg("centre_x") = nan, py::arg("centre_y") = nan,
           py::arg("fill") = Figure8Options{}.workspace_fill, py::arg("mean_pressure") = nan,
           py::arg("margin") = Figure8Options{}.margin_pct);
  m.def("drive", &DriveRun, py::arg("model"), py::arg("targets"), py::arg("rig"),
        py::arg("measurements"), py::arg("out"));
  m.def("study_paper", &StudyPaper, py::arg("out"), py::arg("options"));
  m.def("sweep", &Sweep, py::arg("kind"), py::arg("data"), py::arg("seed"), py::arg("threads"),
        py::arg("options"));
}

}  // namespace softik::python
