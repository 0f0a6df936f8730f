// `softik calibrate`: fits k and l0 of the analytical model (eqs. 19-21) to an
// elongation run with Ceres, derives mu0 (eq. 22), prints them with their
// standard errors and the RMS residual, and writes the analytical model file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli_common.h"
#include "app/commands.h"
#include "calibration/elongation_fit.h"
#include "calibration/offset_fit.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "models/analytical_model.h"
#include "models/model_file.h"
#include "studies/analytical_geometry.h"

namespace softik::app {
namespace {

struct CalibrateArgs {
  std::string data_path;
  std::string out_path;
  std::string limits = "0:200";
  std::string loss = "huber";
  double loss_scale_kpa = CalibrationOptions{}.loss_scale_kpa;
  double cap_mm = 0.0;
  bool fixed_l0 = false;
  std::string rig_config_path;
  std::string grid_path;  // --grid: fit d to these samples' training rows
  std::string curve_path;
  bool json = false;
};

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Fig. 9's data as CSV: series (data|fit), pressure_kpa, length_mm.
std::string FormatCurve(const ElongationCurve& c, const std::string& data_path) {
  std::string s = "# softik calibrate: elongation fit (Fig. 9) of " + data_path + "\n";
  s += "series,pressure_kpa,length_mm\n";
  for (std::size_t i = 0; i < c.data_pressure_kpa.size(); ++i) {
    s += "data," + Num(c.data_pressure_kpa[i]) + "," + Num(c.data_length_mm[i]) + "\n";
  }
  for (std::size_t i = 0; i < c.curve_pressure_kpa.size(); ++i) {
    s += "fit," + Num(c.curve_pressure_kpa[i]) + "," + Num(c.curve_length_mm[i]) + "\n";
  }
  return s;
}

void RunCalibrate(const CalibrateArgs& args) {
  const PressureLimits limits = ParseLimits(args.limits);
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"--data", args.data_path}, {"--grid", args.grid_path}, {"--rig-config", args.rig_config_path}};
  CheckOutputFile("--out", args.out_path, inputs);
  CheckOutputFile("--curve", args.curve_path, inputs);
  if (!args.curve_path.empty()) CheckOutputFile("--curve", args.curve_path, {{"--out", args.out_path}});
  CalibrationOptions options;
  options.loss = ParseLoss(args.loss, "--loss");
  options.loss_scale_kpa = args.loss_scale_kpa;
  options.fit_l0 = !args.fixed_l0;
  // Geometry and eq. (22)'s areas from the simulated rig's configuration, the
  // source `softik study paper` takes them from (studies/analytical_geometry.h).
  options.geometry = ResolveAnalyticalGeometry("sim", args.rig_config_path, args.cap_mm).parameters;
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);

  const SampleFile run = ReadElongation(args.data_path);
  CalibrationResult result;
  try {
    result = CalibrateElongation(run, options);
  } catch (const Error& e) {
    // Data the fit cannot use (too few rows, lengths <= 0, all lengths equal)
    // or a fit that fails on it: name the file (unless the message names
    // its line already), keep the exit status.
    const std::string what = e.what();
    if (what.rfind(args.data_path + ":", 0) == 0) throw;
    throw Error(e.kind(), args.data_path + ": " + what);
  }
  // d from grid data, as `softik study paper` does on rigs without a
  // configuration: the training rows of the paper split (test rows unseen).
  OffsetFitResult offset;
  if (!args.grid_path.empty()) {
    const Pairs pairs = AverageRepetitions(ReadSamples(args.grid_path));
    const Pairs train = Subset(pairs, MakeSplit(pairs, SplitKind::kPaper).train);
    try {
      offset = FitChamberOffset(train.pressures_kpa, train.tips_mm, result.parameters);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kInput) throw;
      throw FileError(args.grid_path, 0, 0, e.what());
    }
    result.parameters.d_mm = offset.d_mm;
    result.parameters.rotation_deg = offset.rotation_deg;
  }
  AnalyticalInverseModel model(result.parameters, limits);

  nlohmann::ordered_json opts;
  opts["loss"] = ToString(options.loss);
  opts["loss_scale_kpa"] = options.loss_scale_kpa;
  opts["fit_l0"] = options.fit_l0;
  opts["cap_mm"] = options.geometry.cap_mm;
  opts["d_mm"] = result.parameters.d_mm;
  opts["chamber_area_mm2"] = options.geometry.chamber_area_mm2;
  opts["projected_area_mm2"] = options.geometry.projected_area_mm2;
  opts["rig_config"] = args.rig_config_path;
  if (!args.grid_path.empty()) {
    opts["grid"] = args.grid_path;
    opts["grid_sha256"] = Sha256OfFile(args.grid_path);
    opts["d_fit_rms_tip_error_mm"] = offset.rms_tip_error_mm;
  }
  opts["k_stderr"] = result.k_stderr_per_mpa;
  opts["l0_stderr"] = result.l0_stderr_mm;
  opts["rms_residual_kpa"] = result.rms_residual_kpa;
  opts["n"] = result.n;
  Provenance provenance;
  provenance.data_path = args.data_path;
  provenance.data_sha256 = Sha256OfFile(args.data_path);
  provenance.options_json = opts.dump();

  // Everything is computed before anything is written; each file is atomic.
  const std::string model_text = FormatModel(model, provenance);
  std::string curve_text;
  if (!args.curve_path.empty()) {
    curve_text = FormatCurve(MakeElongationCurve(result), args.data_path);
  }
  WriteFileAtomic(args.out_path, model_text);
  if (!args.curve_path.empty()) WriteFileAtomic(args.curve_path, curve_text);

  if (args.json) {
    nlohmann::ordered_json j;
    j["kind"] = "analytical";
    j["k_per_mpa"] = JsonDouble(result.parameters.k_per_mpa);
    j["k_stderr"] = JsonDouble(result.k_stderr_per_mpa);
    j["l0_mm"] = JsonDouble(result.parameters.l0_mm);
    j["l0_stderr"] = JsonDouble(result.l0_stderr_mm);
    j["mu0_mpa"] = JsonDouble(result.mu0_mpa);
    j["mu0_stderr"] = JsonDouble(result.mu0_stderr_mpa);
    j["rms_residual_kpa"] = JsonDouble(result.rms_residual_kpa);
    j["n"] = result.n;
    j["d_mm"] = result.parameters.d_mm;
    j["d_fitted"] = !args.grid_path.empty();
    if (!args.grid_path.empty()) j["d_fit_rms_tip_error_mm"] = JsonDouble(offset.rms_tip_error_mm);
    j["rotation_deg"] = result.parameters.rotation_deg;
    j["cap_mm"] = result.parameters.cap_mm;
    j["chamber_area_mm2"] = result.parameters.chamber_area_mm2;
    j["projected_area_mm2"] = result.parameters.projected_area_mm2;
    j["loss"] = ToString(options.loss);
    j["iterations"] = result.iterations;
    j["termination"] = result.termination;
    j["seconds"] = JsonDouble(result.seconds);
    j["out"] = args.out_path;
    PrintJson(j);
  } else {
    std::cout << "calibrated the analytical model on " << args.data_path << "\n"
              << result.BriefReport() << "wrote " << args.out_path << "\n";
    if (!args.curve_path.empty()) std::cout << "wrote " << args.curve_path << "\n";
  }
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "fit k (and l0) of the analytical model to an elongation run with Ceres; mu0 by eq. (22)");
  cmd->add_option("--data", args->data_path, "elongation run (samples CSV, p1 = p2 = p3)")
      ->required();
  cmd->add_option("--out", args->out_path, "analytical model file to write")->required();
  AddLimitsOption(cmd, &args->limits);
  AddJsonFlag(cmd, &args->json);
  cmd->add_option("--loss", args->loss, "robust loss: huber, cauchy or none")->capture_default_str();
  cmd->add_option("--loss-scale", args->loss_scale_kpa, "scale of the robust loss, kPa")
      ->capture_default_str();
  cmd->add_option("--cap-mm", args->cap_mm,
                  "rigid tip cap between the bending body and the marker, mm (0: the paper's "
                  "model, lengths from z_mm itself; the rig's cap is 20 mm)")
      ->capture_default_str();
  cmd->add_flag("--fixed-l0", args->fixed_l0,
                "fit k only; l0 = the rig's length at rest minus --cap-mm");
  cmd->add_option("--rig-config", args->rig_config_path,
                  "rig configuration (JSON) giving d and eq. (22)'s areas A and A'");
  cmd->add_option("--grid", args->grid_path,
                  "grid samples (CSV): fit d to their training rows (paper split), as `study paper` does "
                  "for rigs without a configuration; the areas stay --rig-config's");
  cmd->add_option("--curve", args->curve_path,
                  "also write the elongation fit's data and curve (Fig. 9) as CSV");
  cmd->callback([args] { RunCalibrate(*args); });
}

}  // namespace softik::app
