// The paper study's softik rows (studies/internal/paper_study.h): the models
// softik trains by default, beside the paper's reproduction, on the same fit
// rows; the study drives them like the paper's and chooses best.json among
// all of them on the validation rows.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/bp_model.h"
#include "solvers/recipe.h"
#include "solvers/spline_fit.h"
#include "solvers/train_beyond.h"
#include "studies/internal/paper_study.h"
#include "studies/sweep.h"

namespace softik {

const std::vector<std::string>& SoftikTable1Models() {
  static const std::vector<std::string> models = {"softik-bp", "softik-bp-hysteresis", "softik-ensemble",
                                                          "softik-inversion-spline"};
  return models;
}

namespace paper_study {
namespace {

std::unique_ptr<InverseModel> TrainHysteresis(PaperStudy& s, const std::vector<bool>& use) {
  const std::vector<SampleRow>& rows = s.samples.rows;
  const bool measured =
      std::all_of(rows.begin(), rows.end(), [](const SampleRow& r) { return r.measured_kpa.has_value(); });
  if (measured) {
    s.softik.hysteresis_form = "play";
    return TrainPlayHysteresisModel(s.samples, use, s.softik.options, s.limits, nullptr);
  }
  s.softik.hysteresis_form = "offset";
  std::vector<HistorySample> history;
  const std::vector<HistorySample> all = WithHistory(s.samples, s.limits);
  for (std::size_t n = 0; n < all.size(); ++n) {
    if (use[n]) history.push_back(all[n]);
  }
  return TrainHysteresisModel(history, HysteresisOptions{}, s.softik.options, s.limits, nullptr);
}

}  // namespace

void TrainSoftikModels(PaperStudy& s) {
  SoftikModels& m = s.softik;
  // BP with softik's recipe, at the hidden size the sweep chose; its choice
  // (decay, iterations) trains the other networks.
  TrainerOptions base = SoftikRecipeTrainerOptions();
  base.hidden = s.hidden_choice.hidden;
  base.seed = DeriveSeed(s.options.seed, 211);
  base.num_threads = s.options.threads;
  const Pairs& fit = s.data.fit;
  m.bp = std::make_unique<BpInverseModel>(
      TrainBpNetworkRecipe(fit.tips_mm, fit.pressures_kpa, nullptr, SoftikRecipe{}, base, nullptr, &m.choice),
      s.limits);
  m.options = ChosenOptions(base, m.choice);

  const std::vector<bool> use = RowsOf(s.samples, s.data.fit);
  m.hysteresis = TrainHysteresis(s, use);

  EnsembleOptions eo;
  eo.num_threads = s.options.threads;
  m.ensemble = TrainEnsemble(fit, eo, m.options, s.limits, nullptr);

  const std::vector<SampleRow> rows = SelectRows(s.samples, use);
  SplineFitOptions so;
  so.threads = s.options.threads;
  SplineFitReport report;
  m.spline = std::make_unique<InversionModel>(FitSplineForward(rows, s.limits, so, &report), InversionOptions{},
                                              s.limits);
  m.spline_smoothing = report.smoothing;

  const InverseModel* models[] = {m.bp.get(), m.hysteresis.get(), m.ensemble.get(), m.spline.get()};
  for (std::size_t k = 0; k < SoftikTable1Models().size(); ++k) {
    const std::string& name = SoftikTable1Models()[k];
    s.models.push_back({name, models[k], "models/" + name + ".json"});
  }
}

std::string SoftikModelOptionsJson(const PaperStudy& s, const std::string& name) {
  const auto& names = SoftikTable1Models();
  if (std::find(names.begin(), names.end(), name) == names.end()) return "";
  nlohmann::ordered_json o;
  o["study"] = "paper";
  o["model"] = name;
  o["recipe"] = "softik";
  o["recipe_choice"] = nlohmann::ordered_json::parse(s.softik.choice.ToJsonString(SoftikRecipe{}));
  o["training"] = nlohmann::ordered_json::parse(s.softik.options.ToJsonString());
  if (name == "softik-bp-hysteresis") o["form"] = s.softik.hysteresis_form;
  if (name == "softik-ensemble") {
    o["members"] = EnsembleOptions{}.members;
    o["bootstrap"] = EnsembleOptions{}.bootstrap;
  }
  if (name == "softik-inversion-spline") o["spline_smoothing"] = s.softik.spline_smoothing;
  o["rows"] = name == "softik-bp-hysteresis" ? "every samples row in collection order, the fit rows fitted"
                                      : "fit rows of the paper split (validation rows held out)";
  return o.dump();
}

}  // namespace paper_study
}  // namespace softik
