// The JSON of the paper study: metrics.json (after the report's options and
// the simulated rig's parameters), the options, and the sweeps' choices.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/version.h"
#include "studies/internal/paper_study.h"

namespace softik::paper_study {
namespace {

using ojson = nlohmann::ordered_json;

ojson CalibrationJson(const PaperStudy& s) {
  return {{"k_per_mpa", s.cal.parameters.k_per_mpa},
          {"k_stderr", JsonDouble(s.cal.k_stderr_per_mpa)},
          {"l0_mm", s.cal.parameters.l0_mm},
          {"l0_stderr", JsonDouble(s.cal.l0_stderr_mm)},
          {"mu0_mpa", JsonDouble(s.cal.mu0_mpa)},
          {"mu0_stderr", JsonDouble(s.cal.mu0_stderr_mpa)},
          {"rms_residual_kpa", JsonDouble(s.cal.rms_residual_kpa)},
          {"n", s.cal.n},
          {"d_mm", s.cal.parameters.d_mm},
          {"cap_mm", s.cal.parameters.cap_mm},
          {"rotation_deg", s.cal.parameters.rotation_deg},
          {"chamber_area_mm2", s.cal.parameters.chamber_area_mm2},
          {"projected_area_mm2", s.cal.parameters.projected_area_mm2},
          {"geometry_source", s.geometry.source},
          {"d_fitted", s.offset_fit.has_value()},
          {"d_fit_rms_tip_error_mm", s.offset_fit ? JsonDouble(s.offset_fit->rms_tip_error_mm) : ojson()}};
}

ojson Figure8Json(const PaperStudy& s) {
  return {{"waypoints", s.figure8.targets_mm.size()},
          {"max_reach_residual_mm", s.figure8.max_residual_mm},
          {"half_width_x_mm", s.figure8.half_width_x_mm},
          {"half_width_y_mm", s.figure8.half_width_y_mm},
          {"centre_mm", {s.figure8.centre_x_mm, s.figure8.centre_y_mm}},
          {"sized_from_workspace", s.figure8.sized_from_workspace},
          {"workspace_half_width_mm", JsonDouble(s.figure8.workspace_half_width_mm)},
          {"min_pressure_kpa", s.figure8.min_pressure_kpa.minCoeff()},
          {"max_pressure_kpa", s.figure8.max_pressure_kpa.maxCoeff()},
          {"checked_on", s.oracle_name}};
}

ojson Table1Json(const std::vector<Table1Row>& table1) {
  ojson a = ojson::array();
  for (const auto& r : table1) {
    a.push_back({{"model", r.model},
                 {"mean_mm", JsonDouble(r.position.mean_mm)},
                 {"max_mm", JsonDouble(r.position.max_mm)},
                 {"std_mm", JsonDouble(r.position.std_mm)},
                 {"mean_pct_length", JsonDouble(r.position.mean_pct_length)},
                 {"mape_pct", JsonDouble(r.pressure.mape_pct)},
                 {"n_zero_excluded", r.pressure.n_zero_excluded},
                 {"max_ape_pct", JsonDouble(r.pressure.max_ape_pct)},
                 {"r2", JsonDouble(r.pressure.r2)},
                 {"rmse_kpa", JsonDouble(r.pressure.rmse_kpa)},
                 {"rmse_pct_span", JsonDouble(r.pressure.rmse_pct_span)}});
    if (r.true_position) {
      a.back()["true_mean_mm"] = JsonDouble(r.true_position->mean_mm);
      a.back()["true_max_mm"] = JsonDouble(r.true_position->max_mm);
      a.back()["true_std_mm"] = JsonDouble(r.true_position->std_mm);
    }
  }
  return a;
}

ojson PaperJson() {
  ojson a = ojson::array();
  for (const auto& v : PaperTable1()) {
    a.push_back({{"model", v.model},
                 {"mean_mm", v.mean_mm},
                 {"max_mm", v.max_mm},
                 {"mean_pct_length", v.mean_pct_length},
                 {"mape_pct_below", JsonDouble(v.mape_pct_bound)},
                 {"max_ape_pct_below", JsonDouble(v.max_ape_pct_bound)},
                 {"r2", JsonDouble(v.r2)}});
  }
  return a;
}

}  // namespace

void AddMetrics(const PaperStudy& s, ojson* metrics) {
  ojson& j = *metrics;
  j["softik_version"] = kVersion;
  j["git_revision"] = GitRevision();
  j["seed"] = s.options.seed;
  j["rig"] = s.rig->Describe();
  j["length_at_rest_mm"] = s.rig->length_at_rest_mm();
  j["data_source"] = s.data_source;
  j["inputs"] = ojson::array();
  for (const auto& in : s.inputs)
    j["inputs"].push_back({{"role", in.role}, {"path", in.path}, {"sha256", in.sha256}});
  j["calibration"] = CalibrationJson(s);
  j["split"] = {{"pairs", s.pairs.size()},
                {"fit", s.data.fit.size()},
                {"validation", s.data.validation.size()},
                {"test", s.data.test.size()}};
  j["sweep_hidden"] = {{"runs", s.hidden_runs.size()}, {"best", HiddenBestJson(s)}};
  j["sweep_lr"] = {{"runs", s.lr_runs.size()}, {"best", LrBestJson(s)}};
  j["figure8"] = Figure8Json(s);
  j["table1"] = Table1Json(s.table1);
  j["paper"] = PaperJson();
  j["bp_ahead_of_analytical"] = BpAhead(s);
  j["best_model"] = s.best_model();
  for (std::size_t m = 0; m < s.models.size(); ++m) {
    j["best_model_validation_mean_mm"][s.models[m].name] = JsonDouble(s.validation_mean_mm[m]);
  }
  j["best_file"] = "best.json";
  j["beyond"] = s.beyond.metrics;
}

ojson OptionsJson(const PaperStudy& s) {
  ojson o;
  o["rig"] = s.options.rig.spec;
  o["rig_config"] = s.options.rig.config_path;
  o["limits_kpa"] = s.limits.ToString();
  o["limits_requested_kpa"] = s.options.rig.limits.ToString();
  o["seed"] = s.options.seed;
  o["grid_levels_kpa"] = s.grid_levels;
  o["grid_repeats"] = s.options.grid_repeats;
  o["elongation_repeats"] = s.options.elongation_repeats;
  o["hidden"] = {{"from", s.options.hidden.from},
                 {"to", s.options.hidden.to},
                 {"repeats", s.options.hidden.repeats},
                 {"trainers", s.options.hidden.trainers},
                 {"lr", s.options.hidden.lr}};
  o["lr"] = {{"lrs", s.options.lr.lrs},
             {"repeats", s.options.lr.repeats},
             {"trainers", s.options.lr.trainers}};
  o["training"] = ojson::parse(s.options.training.ToJsonString());
  o["validation_fraction"] = s.options.validation_fraction;
  o["analytical_cap_mm"] = s.options.cap_mm;
  o["fit_chamber_offset"] = s.options.fit_chamber_offset;
  o["figure8"] = {
      {"waypoints", s.options.figure8.waypoints},
      {"half_width_x_mm", JsonDouble(s.options.figure8.half_width_x_mm)},
      {"half_width_y_mm", JsonDouble(s.options.figure8.half_width_y_mm)},
      {"centre_mm", {JsonDouble(s.options.figure8.centre_x_mm), JsonDouble(s.options.figure8.centre_y_mm)}},
      {"workspace_fill", s.options.figure8.workspace_fill},
      {"mean_pressure_kpa", JsonDouble(s.options.figure8.mean_pressure_kpa)},
      {"margin_pct", s.options.figure8.margin_pct}};
  o["measurements_per_waypoint"] = s.options.drive.measurements_per_waypoint;
  return o;
}

ojson HiddenBestJson(const PaperStudy& s) {
  const HiddenChoice& c = s.hidden_choice;
  return {{"trainer", c.trainer},
          {"hidden", c.hidden},
          {"run", c.run},
          {"median_validation_r2", JsonDouble(c.median_validation_r2)},
          {"mean_validation_r2", JsonDouble(c.mean_validation_r2)},
          {"test_r2", JsonDouble(s.chosen().test.r2)},
          {"rule", "highest median validation R^2"}};
}

ojson LrBestJson(const PaperStudy& s) {
  const LrChoice& c = s.lr_choice;
  return {{"trainer", c.trainer},
          {"lr", c.lr},
          {"run", c.run},
          {"mean_validation_loss", JsonDouble(c.mean_validation_loss)},
          {"test_r2", JsonDouble(s.lr_runs[c.run].test.r2)},
          {"rule", "lowest mean final validation loss"}};
}

}  // namespace softik::paper_study
