// `softik train --model inversion`: the NLopt forward-model inversion baseline.
// --forward bp trains a BP network pressures -> tip on the split's training
// rows (solvers/train_bp.h); --forward analytical takes the calibrated
// analytical model (--calibration, from `softik calibrate`); --forward spline
// fits a smoothing tensor-product spline to the training rows
// (solvers/spline_fit.h). Each is wrapped in an InversionModel and written as
// kind "inversion".
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "app/cli_common.h"
#include "app/train_command.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "solvers/spline_fit.h"
#include "solvers/train_bp.h"

namespace softik::app {
namespace {

// Root mean square tip error (mm) of a forward model over pairs.
double ForwardRmsMm(const ForwardModel& forward, const Pairs& pairs) {
  if (pairs.size() == 0) return std::nan("");
  double ss = 0.0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    ss += (forward.Tip(pairs.pressures_kpa[i]) - pairs.tips_mm[i]).squaredNorm();
  }
  return std::sqrt(ss / pairs.size());
}

}  // namespace

TrainOutcome TrainInversion(const TrainArgs& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const PressureLimits limits = ParseLimits(args.limits);
  const SplitKind split_kind = ParseSplit(args.split);
  if (args.forward != "bp" && args.forward != "analytical" && args.forward != "spline") {
    throw InputError("--forward: unknown forward model '" + args.forward +
                     "' (expected bp|analytical|spline)");
  }
  if (args.forward == "analytical" && args.calibration_path.empty()) {
    throw InputError("--forward analytical needs --calibration analytical.json (softik calibrate)");
  }
  if (args.forward != "analytical" && !args.calibration_path.empty()) {
    throw InputError("--calibration is only for --forward analytical");
  }
  // Validate the trainer and inversion options up front even for the
  // analytical forward model, so a bad option never passes silently.
  const NetworkTraining training = MakeNetworkTraining(args);
  const TrainerOptions& trainer_options = training.options;
  InversionOptions inversion_options;
  if (args.tolerance_mm) {
    inversion_options.tolerance_mm = *args.tolerance_mm;
    inversion_options.early_exit_mm = std::min(inversion_options.early_exit_mm, *args.tolerance_mm);
  }
  if (std::string why; !inversion_options.IsValid(&why)) throw InputError("--tolerance-mm: " + why);
  const SampleFile samples = ReadSamples(args.data_path);
  const Pairs pairs = AverageRepetitions(samples);
  const Split split = MakeSplit(pairs, split_kind);
  const Pairs train = Subset(pairs, split.train);
  const Pairs test = Subset(pairs, split.test);

  std::unique_ptr<ForwardModel> forward;
  TrainOutcome out;
  auto& j = out.json;
  j["kind"] = "inversion";
  nlohmann::ordered_json opts;
  std::ostringstream text;
  if (args.forward == "bp") {
    TrainingSummary s;
    RecipeChoice choice;
    forward = WithProgress("train", [&]() -> std::unique_ptr<ForwardModel> {
      if (training.recipe == RecipeKind::kPaper) return TrainBpForward(train, trainer_options, &s);
      return std::make_unique<BpForwardModel>(
          TrainNetwork(training, train.pressures_kpa, train.tips_mm, nullptr, &s, &choice));
    });
    j["iterations"] = s.iterations;
    j["train_loss"] = JsonDouble(s.final_mse);
    j["train_loss_units"] = "standardised MSE of the forward network";
    j["termination"] = s.termination;
    j["goal_reached"] = s.goal_reached;
    j["solver"] = s.solver;
    j["hidden"] = s.hidden;
    opts = TrainingOptionsJson(training, &choice);
    j["recipe"] = std::string(ToString(training.recipe));
    text << "forward BP network (pressures -> tip): " << s.BriefReport() << "\n";
  } else if (args.forward == "spline") {
    SplineFitOptions so;
    so.threads = args.threads;
    SplineFitReport report;
    const std::vector<SampleRow> rows = SelectRows(samples, RowsOf(samples, train));
    forward = WithProgress("fit", [&]() -> std::unique_ptr<ForwardModel> {
      return FitSplineForward(rows, limits, so, &report);
    });
    j["iterations"] = 0;
    j["train_loss"] = JsonDouble(report.fit_rms_mm * report.fit_rms_mm);
    j["train_loss_units"] = "mm^2, mean squared tip error of the spline over the averaged training pairs";
    j["termination"] = "penalised least squares, smoothing by cross-validation over " + report.cross_validation;
    j["spline_intervals"] = report.box.intervals;
    j["spline_smoothing"] = report.smoothing;
    j["spline_cv_rms_mm"] = JsonDouble(*std::min_element(report.cv_rms_mm.begin(), report.cv_rms_mm.end()));
    opts["spline_intervals"] = report.box.intervals;
    opts["spline_smoothing"] = report.smoothing;
    opts["spline_cross_validation"] = report.cross_validation;
    text << "forward spline (pressures -> tip): " << report.box.intervals << " knot spans per chamber, "
         << report.box.coefficients() << " coefficients per axis, smoothing " << FormatDouble(report.smoothing)
         << " chosen by cross-validation over " << report.cross_validation << " (RMS "
         << *std::min_element(report.cv_rms_mm.begin(), report.cv_rms_mm.end()) << " mm)\n";
  } else {
    const LoadedModel cal = LoadModel(args.calibration_path);
    const auto* analytical = dynamic_cast<const AnalyticalInverseModel*>(cal.model.get());
    if (analytical == nullptr) {
      throw FileError(args.calibration_path, 0, 0,
                      "--calibration: expected an analytical model file (kind 'analytical'), "
                      "got kind '" +
                          std::string(cal.model->kind()) + "'");
    }
    forward = std::make_unique<AnalyticalForwardModel>(analytical->parameters());
    // Nothing is fitted here: the forward model's loss on the training rows.
    const double rms = ForwardRmsMm(*forward, train);
    j["iterations"] = 0;
    j["train_loss"] = JsonDouble(rms * rms);
    j["train_loss_units"] = "mm^2, mean squared tip error of the forward model";
    j["termination"] = "calibrated analytical forward model (no training)";
    opts["calibration"] = args.calibration_path;
    opts["calibration_sha256"] = Sha256OfFile(args.calibration_path);
    text << "forward model: " << analytical->name() << " from " << args.calibration_path << "\n";
  }
  InversionModel model(std::move(forward), inversion_options, limits);
  const double train_rms = ForwardRmsMm(model.forward(), train);
  const double test_rms = ForwardRmsMm(model.forward(), test);

  nlohmann::json inv_opts;
  model.options().ToJson(&inv_opts);
  opts["forward"] = args.forward;
  opts["split"] = std::string(ToString(split_kind));
  opts["limits"] = limits.ToString();
  opts["inversion"] = inv_opts;
  Provenance prov;
  prov.data_path = args.data_path;
  prov.data_sha256 = Sha256OfFile(args.data_path);
  prov.options_json = opts.dump();
  prov.seed = args.seed;
  SaveModel(args.out_path, model, prov);

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["seconds"] = seconds;
  j["forward"] = args.forward;
  j["forward_rms_train_mm"] = JsonDouble(train_rms);
  j["forward_rms_test_mm"] = JsonDouble(test_rms);
  j["tolerance_mm"] = model.options().tolerance_mm;
  j["algorithm"] = std::string(ToString(model.options().algorithm));
  j["n_train"] = train.size();
  j["n_test"] = test.size();
  j["out"] = args.out_path;
  text << "forward tip RMS error " << train_rms << " mm on " << train.size() << " training rows, "
       << test_rms << " mm on " << test.size() << " test rows\n"
       << model.name() << ", unreachable beyond " << model.options().tolerance_mm << " mm\n"
       << "wrote " << args.out_path << "\n";
  out.text = text.str();
  return out;
}

}  // namespace softik::app
