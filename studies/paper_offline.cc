// The paper study on recorded data without a rig (PaperStudyOptions::offline):
// the report's section on the offline estimates (what stood in for the rig,
// how accurate it is on rows it did not see, the workspace the figure-8 was
// placed in) and its part of metrics.json.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/csv.h"
#include "studies/internal/paper_study.h"
#include "studies/report.h"

namespace softik::paper_study {
namespace {

using ojson = nlohmann::ordered_json;

std::string Range(double lo, double hi) { return "[" + Fixed(lo, 1) + ", " + Fixed(hi, 1) + "]"; }

std::string Extent(const Vec3& lo, const Vec3& hi) {
  return "x " + Range(lo[0], hi[0]) + ", y " + Range(lo[1], hi[1]) + ", z " + Range(lo[2], hi[2]) + " mm";
}

void FigureEightExtent(const PaperStudy& s, Vec3* lo, Vec3* hi) {
  *lo = *hi = s.figure8.targets_mm.front();
  for (const Vec3& t : s.figure8.targets_mm) {
    *lo = lo->cwiseMin(t);
    *hi = hi->cwiseMax(t);
  }
}

std::string SurrogateText(const SurrogateFit& f) {
  std::string text =
      f.form == "play + spline"
          ? "play operators per chamber (Prandtl-Ishlinskii, commanded -> sensed pressure along the command "
            "history: the valves' hysteresis; " + Fixed(f.play_rms_kpa, 2) + " kPa RMS of the sensed pressures "
            "left unexplained, " + Fixed(f.plain_rms_kpa, 2) + " kPa by the commands alone), then a smoothing "
            "tensor-product cubic spline from the operators' output to the tip"
          : "a smoothing tensor-product cubic spline from the commanded pressures to the tip (the samples carry "
            "no sensed pressures, so the surrogate has no hysteresis)";
  text += "; smoothing " + FormatDouble(f.smoothing) + " chosen by cross-validation over " + f.cross_validation +
          " (" + Fixed(f.cv_rms_mm, 3) + " mm RMS on the left-out rows)";
  return text;
}

}  // namespace

double OfflineResolutionMm(const PaperStudy& s) {
  const double rms = s.test_accuracy.rms_mm, noise = s.surrogate->fit().noise_sd_mm.norm();
  return std::sqrt(std::max(0.0, rms * rms - noise * noise));
}

ReportSection OfflineSection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "Offline estimates: no rig was driven";
  const SurrogateFit& f = s.surrogate->fit();
  sec.Paragraph(
      "This study ran on recorded data (`--data`) with no rig named, so nothing was commanded and no other "
      "actuator stood in for the one the data came from. Every position error in this report (Table 1, the "
      "validation drives that chose `best.json`, Figs. 10 and 11, the beyond-the-paper section) is an "
      "**offline estimate**: each model's pressures, commanded in order, were taken through a forward "
      "surrogate fitted to the recorded samples instead of an actuator. To measure them, run the study with "
      "`--rig` (and `--rig-config` or `--cameras`) naming the actuator the data came from.");
  sec.Paragraph("The surrogate: " + SurrogateText(f) +
                ". Its measured tips add Gaussian noise with the spread of the tips recorded for one command "
                "(sd " + Fixed(f.noise_sd_mm[0], 3) + " / " + Fixed(f.noise_sd_mm[1], 3) + " / " +
                Fixed(f.noise_sd_mm[2], 3) + " mm in x / y / z, pooled over " + std::to_string(f.noise_points) +
                " commands with repetitions); the true columns are its tip without that noise.");
  ReportTable t;
  t.header = {"surrogate", "fitted to", "scores", "rows left out", "RMS (mm)", "mean (mm)", "max (mm)"};
  t.rows.push_back({"figure-8", "every row (" + std::to_string(f.rows) + ")", "Table 1's figure-8, Figs. 10, 11",
                    "none", "-", "-", "-"});
  const auto row = [&](const std::string& name, const SurrogateRig& r, const std::string& scores,
                       const SurrogateAccuracy& a) {
    t.rows.push_back({name, "the " + std::string(name == "validation" ? "fit" : "training") + " rows (" +
                                std::to_string(r.fit().rows) + ")",
                      scores, std::to_string(a.rows), Fixed(a.rms_mm, 3), Fixed(a.mean_mm, 3), Fixed(a.max_mm, 3)});
  };
  row("validation", *s.validation_surrogate, "the choice of best.json", s.validation_accuracy);
  row("test", *s.test_surrogate, "Table 1's test tip columns", s.test_accuracy);
  sec.Paragraph(
      "Each surrogate is fitted without the rows it scores. Their accuracy on the rows they left out (the "
      "distance between the surrogate's tip and the measured one, the command history being the recorded "
      "one) bounds how far the estimates can be trusted; the figure-8's surrogate, fitted to every row, has "
      "no rows left out and is at least as accurate as the others:");
  sec.Table(std::move(t));
  sec.Paragraph(
      "Part of that distance is the recorded tips' own noise (" + Fixed(f.noise_sd_mm.norm(), 3) +
      " mm RMS in 3D, from the repetitions); the rest, about " + Fixed(OfflineResolutionMm(s), 2) +
      " mm RMS, is the surrogate's own error. Differences between models' estimated position errors "
      "smaller than that are not resolved by these estimates, and a model whose error is below it may "
      "drive the actuator noticeably better or worse than estimated.");
  sec.Paragraph(
      "The surrogate is none of the models scored: its play operators take a wider grid of widths than "
      "softik-bp-hysteresis's valve model and are followed by a spline of their output, where the models map "
      "tips to commands." +
      std::string(f.form == "spline"
                      ? " Without sensed pressures it is, however, a spline of the commands like the one "
                        "softik-inversion-spline inverts (fitted to fewer rows), so that row's estimate is likely "
                        "optimistic."
                      : ""));
  Vec3 lo, hi;
  FigureEightExtent(s, &lo, &hi);
  const bool inside = (lo.array() >= s.data_tip_min_mm.array()).all() && (hi.array() <= s.data_tip_max_mm.array()).all();
  sec.Paragraph("The workspace is the recorded data's: the figure-8 was sized and placed through " + s.oracle_name +
                " within the limits " + s.limits.ToString() +
                " kPa, never through a built-in rig. The recorded tips span " +
                Extent(s.data_tip_min_mm, s.data_tip_max_mm) + "; the figure-8 spans " + Extent(lo, hi) +
                (inside ? ", inside them." : ", NOT inside them on every axis."));
  sec.Paragraph(
      "Test tip mean and max (Table 1): the test rows' measured tips driven as one path, in collection order, "
      "on the test surrogate; the distance of its noise-free tip from each. Beside the pressure metrics of "
      "the same rows, they say where each model's pressures would have put the tip.");
  return sec;
}

void AddOfflineMetrics(const PaperStudy& s, ojson* metrics) {
  const SurrogateFit& f = s.surrogate->fit();
  ojson o;
  o["note"] = "no rig was driven: every position error is an offline estimate through a surrogate";
  o["form"] = f.form;
  o["rows"] = f.rows;
  o["smoothing"] = f.smoothing;
  o["cross_validation"] = f.cross_validation;
  o["cv_rms_mm"] = f.cv_rms_mm;
  o["noise_sd_mm"] = {f.noise_sd_mm[0], f.noise_sd_mm[1], f.noise_sd_mm[2]};
  const auto accuracy = [](const SurrogateRig& r, const SurrogateAccuracy& a) {
    ojson j;
    j["fitted_rows"] = r.fit().rows;
    j["scored_rows"] = a.rows;
    j["rms_mm"] = a.rms_mm;
    j["mean_mm"] = a.mean_mm;
    j["max_mm"] = a.max_mm;
    return j;
  };
  o["validation_surrogate"] = accuracy(*s.validation_surrogate, s.validation_accuracy);
  o["test_surrogate"] = accuracy(*s.test_surrogate, s.test_accuracy);
  o["resolution_mm"] = OfflineResolutionMm(s);
  o["data_tip_min_mm"] = {s.data_tip_min_mm[0], s.data_tip_min_mm[1], s.data_tip_min_mm[2]};
  o["data_tip_max_mm"] = {s.data_tip_max_mm[0], s.data_tip_max_mm[1], s.data_tip_max_mm[2]};
  (*metrics)["offline"] = o;
}

}  // namespace softik::paper_study
