// Model files, training and calibration from Python. A Model wraps any
// model file's inverse model (predict, predict_path, save); inversion and
// analytical models also carry a forward model (tip, jacobian). Training goes
// through the CLI's own code (app/train_command.h Train), so a model trained
// here is the one `softik train` writes for the same data, options and seed.
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/python/bindings.h"
#include "app/train_command.h"
#include "calibration/elongation_fit.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/parallel.h"
#include "models/analytical_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "studies/analytical_geometry.h"

namespace softik::python {
namespace {

struct PyForward {
  std::shared_ptr<const ForwardModel> forward;
};

struct PyModel {
  std::shared_ptr<const InverseModel> model;
  Provenance provenance;
  std::string path;                  // the file it was loaded from ("" when made in memory)
  py::object training = py::none();  // train()'s report, a dict
};

std::shared_ptr<PyModel> Wrap(LoadedModel loaded, const std::string& path) {
  auto m = std::make_shared<PyModel>();
  m->model = std::shared_ptr<const InverseModel>(std::move(loaded.model));
  m->provenance = loaded.provenance;
  m->path = path;
  return m;
}

// The forward model of an inversion model (sharing its ownership) or of an
// analytical model's parameters; null for other kinds.
std::shared_ptr<const ForwardModel> ForwardOf(const std::shared_ptr<const InverseModel>& model) {
  if (const auto* inv = dynamic_cast<const InversionModel*>(model.get())) {
    return std::shared_ptr<const ForwardModel>(model, &inv->forward());
  }
  if (const auto* an = dynamic_cast<const AnalyticalInverseModel*>(model.get())) {
    return std::make_shared<AnalyticalForwardModel>(an->parameters());
  }
  return nullptr;
}

std::shared_ptr<const ForwardModel> RequireForward(const PyModel& m) {
  auto f = ForwardOf(m.model);
  if (!f) {
    throw py::type_error("model kind '" + std::string(m.model->kind()) +
                         "' has no forward model (inversion and analytical models have one)");
  }
  return f;
}

py::object Json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// Pressures and status for `tips`, in the shape asked: (N, 3) and (N,), or
// (3,) and a str for one (3,) row.
py::tuple PredictionsOut(const std::vector<Prediction>& predictions, bool one_row) {
  std::vector<Vec3> p(predictions.size());
  std::vector<PredictionStatus> s(predictions.size());
  for (std::size_t i = 0; i < predictions.size(); ++i) {
    p[i] = predictions[i].pressures_kpa;
    s[i] = predictions[i].status;
  }
  if (one_row) {
    py::array_t<double> row(3);
    for (int k = 0; k < 3; ++k) row.mutable_data()[k] = p[0][k];
    return py::make_tuple(row, std::string(ToString(s[0])));
  }
  return py::make_tuple(FromVec3s(p), StatusArray(s));
}

bool OneRow(const InArray& a) { return a.ndim() == 1; }

// Independent predictions on up to `threads` threads (0: all cores), read
// from the caller's array and written straight into the result arrays; the
// GIL is released meanwhile.
py::tuple Predict(const PyModel& m, const py::object& tips_obj, int threads) {
  if (threads < 0) throw InputError("threads: must be >= 0 (0: all cores)");
  const InArray tips_in = AsArray(tips_obj, "tips");
  if (OneRow(tips_in)) return PredictionsOut({m.model->Predict(ToVec3s(tips_in, "tips")[0])}, true);
  CheckRows(tips_in, "tips");
  const std::size_t n = static_cast<std::size_t>(tips_in.shape(0));
  const double* tips = tips_in.data();
  py::array_t<double> pressures({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  std::vector<PredictionStatus> status(n);
  double* out = pressures.mutable_data();
  {
    py::gil_scoped_release release;
    const InverseModel& model = *m.model;
    const auto one = [&](std::size_t i) {
      const Prediction p = model.Predict(Vec3(tips[3 * i], tips[3 * i + 1], tips[3 * i + 2]));
      out[3 * i] = p.pressures_kpa[0];
      out[3 * i + 1] = p.pressures_kpa[1];
      out[3 * i + 2] = p.pressures_kpa[2];
      status[i] = p.status;
    };
    if (threads == 1 || n < 2) {
      for (std::size_t i = 0; i < n; ++i) one(i);
    } else {
      ParallelFor(n, threads, one);
    }
  }
  return py::make_tuple(pressures, StatusArray(status));
}

py::tuple PredictPath(const PyModel& m, const py::object& tips_obj) {
  const InArray tips_in = AsArray(tips_obj, "tips");
  const std::vector<Vec3> tips = ToVec3s(tips_in, "tips");
  std::vector<Prediction> predictions;
  {
    py::gil_scoped_release release;
    predictions = m.model->PredictPath(tips);
  }
  return PredictionsOut(predictions, OneRow(tips_in));
}

// Tips (and Jacobians) of a forward model for (N, 3) or (3,) pressures.
py::object ForwardTip(const ForwardModel& f, const py::object& p_obj) {
  const InArray p_in = AsArray(p_obj, "pressures");
  const std::vector<Vec3> p = ToVec3s(p_in, "pressures");
  std::vector<Vec3> tips(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) tips[i] = f.Tip(p[i]);
  py::array_t<double> out = FromVec3s(tips);
  if (OneRow(p_in)) return out.attr("reshape")(3);
  return out;
}

py::object ForwardJacobian(const ForwardModel& f, const py::object& p_obj) {
  const InArray p_in = AsArray(p_obj, "pressures");
  const std::vector<Vec3> p = ToVec3s(p_in, "pressures");
  py::array_t<double> out({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}, py::ssize_t{3}});
  double* data = out.mutable_data();
  for (std::size_t i = 0; i < p.size(); ++i) {
    Mat3 j;
    f.Tip(p[i], &j);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) data[9 * i + static_cast<std::size_t>(3 * r + c)] = j(r, c);
    }
  }
  if (OneRow(p_in)) return out.attr("reshape")(3, 3);
  return out;
}

py::dict ProvenanceDict(const Provenance& p) {
  py::dict d;
  d["data_path"] = p.data_path;
  d["data_sha256"] = p.data_sha256;
  d["options"] = p.options_json.empty() ? py::object(py::dict()) : Json(p.options_json);
  d["seed"] = p.seed;
  d["softik_version"] = p.softik_version;
  d["git_revision"] = p.git_revision;
  return d;
}

// ---- options as the CLI spells them ----------------------------------------

std::string Key(const py::handle& k) {
  std::string s = py::str(k);
  for (char& c : s) c = c == '-' ? '_' : c;
  return s;
}

std::string Flag(const std::string& key) {
  std::string s = "--" + key;
  for (char& c : s) c = c == '_' ? '-' : c;
  return s;
}

template <typename T>
T Cast(const py::handle& v, const std::string& key, const char* expected) {
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
    if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
      throw InputError(Flag(key) + ": expected " + expected + ", got " + std::string(py::repr(v)));
    }
  }
  try {
    return v.cast<T>();
  } catch (const py::cast_error&) {
    throw InputError(Flag(key) + ": expected " + expected + ", got " + std::string(py::repr(v)));
  }
}

// "MIN:MAX" from a str or a (min, max) pair of numbers.
std::string LimitsText(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  try {
    const auto pair = v.cast<std::vector<double>>();
    if (pair.size() == 2) return FormatDouble(pair[0]) + ":" + FormatDouble(pair[1]);
  } catch (const py::cast_error&) {
  }
  throw InputError(Flag(key) + ": expected \"MIN:MAX\" or (min, max) in kPa, got " +
                   std::string(py::repr(v)));
}

std::string PathText(const py::handle& v, const std::string& key) {
  try {
    return PathArg(py::reinterpret_borrow<py::object>(v));
  } catch (const py::error_already_set&) {
    throw InputError(Flag(key) + ": expected a path, got " + std::string(py::repr(v)));
  }
}

app::TrainArgs MakeTrainArgs(const std::string& kind, std::uint64_t seed, const py::dict& options) {
  app::TrainArgs a;
  a.model = kind;
  a.seed = seed;
  for (const auto& [k, v] : options) {
    const std::string key = Key(k);
    if (key == "hidden")
      a.hidden = Cast<int>(v, key, "an integer");
    else if (key == "solver")
      a.solver = Cast<std::string>(v, key, "lm or gd");
    else if (key == "lr")
      a.learning_rate = Cast<double>(v, key, "a number");
    else if (key == "epochs")
      a.epochs = Cast<int>(v, key, "an integer");
    else if (key == "goal")
      a.goal = Cast<double>(v, key, "a number");
    else if (key == "gd_mode")
      a.gd_mode = Cast<std::string>(v, key, "batch or online");
    else if (key == "restarts")
      a.restarts = Cast<int>(v, key, "an integer");
    else if (key == "input_decay")
      a.input_decay = Cast<double>(v, key, "a number");
    else if (key == "recipe")
      a.recipe = Cast<std::string>(v, key, "softik or paper");
    else if (key == "patience")
      a.patience = Cast<int>(v, key, "an integer");
    else if (key == "validation")
      a.validation = Cast<double>(v, key, "a number");
    else if (key == "members")
      a.members = Cast<int>(v, key, "an integer");
    else if (key == "bootstrap")
      a.bootstrap = Cast<bool>(v, key, "True or False");
    else if (key == "split")
      a.split = Cast<std::string>(v, key, "paper or all");
    else if (key == "limits")
      a.limits = LimitsText(v, key);
    else if (key == "threads")
      a.threads = Cast<int>(v, key, "an integer");
    else if (key == "forward")
      a.forward = Cast<std::string>(v, key, "bp, analytical or spline");
    else if (key == "calibration")
      a.calibration_path = PathText(v, key);
    else if (key == "tolerance_mm") {
      if (!v.is_none()) a.tolerance_mm = Cast<double>(v, key, "a number");
    } else {
      throw InputError("train: unknown option '" + key +
                       "' (expected recipe, hidden, solver, lr, epochs, goal, gd_mode, restarts, "
                       "input_decay, patience, validation, members, bootstrap, split, limits, threads, "
                       "forward, calibration, tolerance_mm)");
    }
  }
  if (a.threads < 0) throw InputError("--threads: must be >= 0 (0: all cores)");
  return a;
}

// Trains as `softik train --data DATA --model KIND --out OUT --seed SEED ...`
// does, with the GIL released and Ctrl-C stopping the trainer. With a
// `data_label`, the model file's provenance names it instead of `data` (a
// temporary file the package wrote from arrays).
std::shared_ptr<PyModel> Train(const std::string& data, const std::string& out,
                               const std::string& kind, std::uint64_t seed, const py::dict& options,
                               const std::string& data_label) {
  app::TrainArgs args = MakeTrainArgs(kind, seed, options);
  args.data_path = data;
  args.out_path = out;
  std::atomic<bool> stop{false};
  args.stop = &stop;
  const app::TrainOutcome outcome = RunInterruptible([&] { return app::Train(args); }, &stop);
  LoadedModel loaded = LoadModel(out);
  if (!data_label.empty()) {
    loaded.provenance.data_path = data_label;
    SaveModel(out, *loaded.model, loaded.provenance);
  }
  auto m = Wrap(std::move(loaded), out);
  m->training = Json(outcome.json.dump());
  return m;
}

// `softik calibrate --data ELONG --out OUT` with the options as the CLI
// spells them (limits, loss, loss_scale, cap_mm, fixed_l0, rig_config).
py::dict Calibrate(const std::string& data, const std::string& out, const py::dict& options,
                   const std::string& data_label) {
  std::string limits_text = "0:200", loss = "huber", rig_config;
  double loss_scale = CalibrationOptions{}.loss_scale_kpa, cap_mm = 0.0;
  bool fixed_l0 = false;
  for (const auto& [k, v] : options) {
    const std::string key = Key(k);
    if (key == "limits")
      limits_text = LimitsText(v, key);
    else if (key == "loss")
      loss = Cast<std::string>(v, key, "huber, cauchy or none");
    else if (key == "loss_scale")
      loss_scale = Cast<double>(v, key, "a number");
    else if (key == "cap_mm")
      cap_mm = Cast<double>(v, key, "a number");
    else if (key == "fixed_l0")
      fixed_l0 = Cast<bool>(v, key, "True or False");
    else if (key == "rig_config")
      rig_config = PathText(v, key);
    else {
      throw InputError("calibrate: unknown option '" + key +
                       "' (expected limits, loss, loss_scale, cap_mm, fixed_l0, rig_config)");
    }
  }
  const PressureLimits limits = ParseLimits(limits_text);
  CalibrationOptions o;
  o.loss = ParseLoss(loss, "--loss");
  o.loss_scale_kpa = loss_scale;
  o.fit_l0 = !fixed_l0;
  o.geometry = ResolveAnalyticalGeometry("sim", rig_config, cap_mm).parameters;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(why);
  const SampleFile run = ReadElongation(data);
  CalibrationResult r;
  {
    py::gil_scoped_release release;
    try {
      r = CalibrateElongation(run, o);
    } catch (const Error& e) {
      throw Error(e.kind(), (data_label.empty() ? data : data_label) + ": " + e.what());
    }
  }
  auto model = std::make_unique<AnalyticalInverseModel>(r.parameters, limits);
  nlohmann::ordered_json opts;
  opts["loss"] = ToString(o.loss);
  opts["loss_scale_kpa"] = o.loss_scale_kpa;
  opts["fit_l0"] = o.fit_l0;
  opts["cap_mm"] = o.geometry.cap_mm;
  opts["d_mm"] = r.parameters.d_mm;
  opts["chamber_area_mm2"] = o.geometry.chamber_area_mm2;
  opts["projected_area_mm2"] = o.geometry.projected_area_mm2;
  opts["rig_config"] = rig_config;
  opts["k_stderr"] = r.k_stderr_per_mpa;
  opts["l0_stderr"] = r.l0_stderr_mm;
  opts["rms_residual_kpa"] = r.rms_residual_kpa;
  opts["n"] = r.n;
  LoadedModel loaded;
  loaded.provenance.data_path = data_label.empty() ? data : data_label;
  loaded.provenance.data_sha256 = Sha256OfFile(data);
  loaded.provenance.options_json = opts.dump();
  if (!out.empty()) SaveModel(out, *model, loaded.provenance);
  loaded.model = std::move(model);
  py::dict d;
  d["k_per_mpa"] = r.parameters.k_per_mpa;
  d["k_stderr"] = r.k_stderr_per_mpa;
  d["l0_mm"] = r.parameters.l0_mm;
  d["l0_stderr"] = r.l0_stderr_mm;
  d["mu0_mpa"] = r.mu0_mpa;
  d["mu0_stderr"] = r.mu0_stderr_mpa;
  d["rms_residual_kpa"] = r.rms_residual_kpa;
  d["n"] = r.n;
  d["iterations"] = r.iterations;
  d["termination"] = r.termination;
  d["d_mm"] = r.parameters.d_mm;
  d["model"] = Wrap(std::move(loaded), out);
  return d;
}

}  // namespace

std::shared_ptr<const InverseModel> ModelOf(const py::object& model) {
  return model.cast<const PyModel&>().model;
}

void BindModels(py::module_& m) {
  py::class_<PyForward>(m, "ForwardModel",
                        "pressures (kPa) -> tip (mm): tip(p) and jacobian(p) (d tip / d p, mm/kPa)")
      .def_property_readonly("kind",
                             [](const PyForward& f) { return std::string(f.forward->kind()); })
      .def(
          "tip", [](const PyForward& f, const py::object& p) { return ForwardTip(*f.forward, p); },
          py::arg("pressures"))
      .def(
          "jacobian",
          [](const PyForward& f, const py::object& p) { return ForwardJacobian(*f.forward, p); },
          py::arg("pressures"));

  py::class_<PyModel, std::shared_ptr<PyModel>>(m, "Model",
                                                "a model file's inverse model (tip -> pressures)")
      .def_property_readonly("kind", [](const PyModel& x) { return std::string(x.model->kind()); })
      .def_property_readonly("name", [](const PyModel& x) { return x.model->name(); })
      .def_property_readonly("limits",
                             [](const PyModel& x) {
                               return py::make_tuple(x.model->limits().min_kpa,
                                                     x.model->limits().max_kpa);
                             })
      .def_property_readonly("path", [](const PyModel& x) { return x.path; })
      .def_property_readonly("provenance",
                             [](const PyModel& x) { return ProvenanceDict(x.provenance); })
      .def_readonly("training", &PyModel::training)
      .def_property_readonly("forward",
                             [](const PyModel& x) -> py::object {
                               auto f = ForwardOf(x.model);
                               if (!f) return py::none();
                               return py::cast(PyForward{f});
                             })
      .def(
          "predict", &Predict, py::arg("tips"), py::arg("threads") = 0,
          "pressures (N, 3) kPa and status (N,) for independent tips (N, 3) mm, as `softik predict "
          "--independent`; threads=0: all cores, the result is the same for any count")
      .def("predict_path", &PredictPath, py::arg("tips"),
           "pressures and status for tips along a path, each solve warm-started from the previous "
           "answer (`softik predict` on timed targets)")
      .def(
          "tip",
          [](const PyModel& x, const py::object& p) { return ForwardTip(*RequireForward(x), p); },
          py::arg("pressures"), "the forward model's tips (N, 3) mm for pressures (N, 3) kPa")
      .def(
          "jacobian",
          [](const PyModel& x, const py::object& p) {
            return ForwardJacobian(*RequireForward(x), p);
          },
          py::arg("pressures"), "the forward model's d tip / d p (N, 3, 3) mm/kPa")
      .def(
          "save",
          [](const PyModel& x, const py::object& path) {
            SaveModel(PathArg(path), *x.model, x.provenance);
          },
          py::arg("path"), "writes the model file (atomically), byte for byte what the CLI writes")
      .def("_forget_path", [](PyModel& x) { x.path.clear(); })
      .def("__repr__", [](const PyModel& x) {
        return "<softik.Model kind=" + std::string(x.model->kind()) + " name='" + x.model->name() +
               "' limits=" + x.model->limits().ToString() + ">";
      });

  m.def(
      "load_model",
      [](const py::object& path) {
        const std::string p = PathArg(path);
        return Wrap(LoadModel(p), p);
      },
      py::arg("path"));
  m.def("train", &Train, py::arg("data"), py::arg("out"), py::arg("model"), py::arg("seed"),
        py::arg("options"), py::arg("data_label"));
  m.def("calibrate", &Calibrate, py::arg("data"), py::arg("out"), py::arg("options"),
        py::arg("data_label"));
}

}  // namespace softik::python
