// The paper study on recorded data (--data): with a rig, what the rig is
// taken to stand for; without one (PaperStudyOptions::offline), the
// surrogate rigs that stand in for the data's actuator, each fitted without
// the rows it scores, and the test rows driven on theirs.
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "studies/drive.h"
#include "studies/internal/paper_study.h"
#include "studies/surrogate_rig.h"
#include "studies/sweep.h"

namespace softik::paper_study {
namespace {

// The `key=value` words of a rig's one-line description.
std::map<std::string, std::string> DescriptionWords(const std::string& line) {
  std::map<std::string, std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    if (const auto eq = w.find('='); eq != std::string::npos) words[w.substr(0, eq)] = w.substr(eq + 1);
  }
  return words;
}

// The samples' provenance line "source: ..." (hw/collect writes the rig's
// Describe()), or "".
std::string SourceOf(const SampleFile& f) {
  for (const std::string& c : f.comments) {
    const std::size_t at = c.find("source: ");
    if (at != std::string::npos && c.find_first_not_of(' ') == at) return c.substr(at + 8);
  }
  return "";
}

}  // namespace

// --data with a rig: the drives stand for the data's actuator. On the
// simulated rig that holds when the samples' provenance names the same
// build and configuration (the noise seed aside); otherwise a warning.
void NoteDataRig(PaperStudy& s) {
  const std::string rig = s.rig->Describe();
  const std::string source = SourceOf(s.samples);
  s.rig_note = "The models were driven on the rig `" + rig +
               "`, taken to be the actuator the recorded data came from";
  const bool sim_rig = rig.rfind("sim ", 0) == 0, sim_data = source.rfind("sim ", 0) == 0;
  if (sim_rig && sim_data) {
    auto a = DescriptionWords(rig), b = DescriptionWords(source);
    const bool same = a["build_seed"] == b["build_seed"] && a["ideal"] == b["ideal"] &&
                      a["config_sha256"] == b["config_sha256"];
    if (same) {
      s.rig_note += ": the samples' provenance (`" + source + "`) shows the same simulated build and configuration.";
      return;
    }
  } else if (!sim_rig && !sim_data) {
    s.rig_note += source.empty() ? " (the samples state no source)." : " (the samples' source: `" + source + "`).";
    return;
  }
  const std::string what = source.empty() ? "state no source" : "came from `" + source + "`";
  s.warnings.push_back("the samples " + what + ", not from the rig `" + rig +
                       "` the study drives: its position errors measure models trained on one actuator "
                       "driving another (without --rig, the study estimates them offline)");
  s.rig_note += "; **but** the samples " + what + ", so its position errors measure models trained on one "
                "actuator driving another.";
}

// Offline: the surrogate fitted to every row is the study's rig.
void MakeOfflineRig(PaperStudy& s) {
  SurrogateOptions so;
  so.seed = DeriveSeed(s.options.seed, 200);
  so.threads = s.options.threads;
  so.label = s.samples_name;
  std::unique_ptr<SurrogateRig> rig =
      SurrogateRig::Fit(s.samples, std::vector<bool>(s.samples.rows.size(), true), s.limits, so);
  s.surrogate = rig.get();
  s.rig = std::move(rig);
  s.data_tip_min_mm = s.data_tip_max_mm = s.samples.rows.front().tip_mm;
  for (const SampleRow& r : s.samples.rows) {
    s.data_tip_min_mm = s.data_tip_min_mm.cwiseMin(r.tip_mm);
    s.data_tip_max_mm = s.data_tip_max_mm.cwiseMax(r.tip_mm);
  }
}

// Offline: the surrogates of the validation and test rows, each fitted
// without the rows it scores, and their accuracy on those rows.
void FitSurrogates(PaperStudy& s) {
  if (!s.options.offline) return;
  SurrogateOptions so;
  so.threads = s.options.threads;
  so.label = s.samples_name + " without the validation rows";
  so.seed = DeriveSeed(s.options.seed, 201);
  const std::vector<bool> fit = RowsOf(s.samples, s.data.fit), validation = RowsOf(s.samples, s.data.validation);
  s.validation_surrogate = SurrogateRig::Fit(s.samples, fit, s.limits, so);
  s.validation_accuracy = SurrogateAccuracyOn(*s.validation_surrogate, s.samples, validation);
  const std::vector<bool> test = RowsOf(s.samples, s.data.test);
  std::vector<bool> training(test.size());
  for (std::size_t n = 0; n < test.size(); ++n) training[n] = !test[n];
  so.label = s.samples_name + " without the test rows";
  so.seed = DeriveSeed(s.options.seed, 202);
  s.test_surrogate = SurrogateRig::Fit(s.samples, training, s.limits, so);
  s.test_accuracy = SurrogateAccuracyOn(*s.test_surrogate, s.samples, test);
}

// 6a. Offline: the test rows' measured tips, in collection order, as one
// path of each model driven on the surrogate fitted without them.
void DriveTestRows(PaperStudy& s) {
  if (!s.test_surrogate) return;
  const std::size_t n = s.models.size();
  const std::vector<Vec3>& tips = s.data.test.tips_mm;
  std::vector<std::vector<Prediction>> plans(n);
  ParallelFor(n, s.options.threads, [&](std::size_t m) { plans[m] = s.models[m].model->PredictPath(tips); });
  s.test_runs.assign(n, {});
  Progress bar("test rows", n * tips.size());
  for (std::size_t m = 0; m < n; ++m) {
    s.test_runs[m] = DrivePlan(tips, plans[m], *s.test_surrogate, s.options.drive, &bar);
  }
}

}  // namespace softik::paper_study
