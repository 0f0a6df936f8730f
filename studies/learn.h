// Self-improving learning (`softik learn`, CLI.md; after Huang et al., RA-L
// 2024): drive the targets with the current model, add what was commanded
// and measured to the data, retrain the same kind, K rounds. Then the
// starting model and the last one are driven along the targets once more, on
// the rig's continuing noise stream (noise neither model was trained on):
// that comparison is the learning's result.
//
//   LearnInputs in{&model, samples, targets, rig.get(), "out/learn"};
//   LearnResult r = RunLearning(in, LearnOptions{}, retrain, on_round);
//   // out/learn: model.json, learn.json, report.md, error-by-round.svg,
//   //            round-N/{run.csv,samples.csv,model.json}, check/{start,final}.csv
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/dataset.h"
#include "core/metrics.h"
#include "core/types.h"
#include "hw/rig.h"
#include "models/inverse_model.h"

namespace softik {

struct LearnOptions {
  int rounds = 3;                     // K, in [1, 100]
  int measurements_per_waypoint = 1;  // tip measurements averaged per waypoint, [1, 1000]
  bool IsValid(std::string* error) const;
};

// One drive along the targets and its errors.
struct LearnDrive {
  std::string model;  // "start", "round-1", ...
  std::vector<RunRow> run;
  PositionMetrics measured;
  std::optional<PositionMetrics> truth;  // the noise-free tip's (simulated rig)
  int not_ok = 0;
  // The figure the learning is judged on: the true mean where the rig knows
  // it, else the measured mean.
  double Error() const { return truth ? truth->mean_mm : measured.mean_mm; }
};

struct LearnRound {
  int round = 0;         // 1..K
  LearnDrive drive;      // the model before the round (round 1: the starting model)
  std::size_t rows = 0;  // samples rows the round's model trained on
  double train_seconds = 0.0;
};

struct LearnResult {
  std::vector<LearnRound> rounds;
  LearnDrive start_check, final_check;  // after the rounds: both models driven again
  double Ratio() const { return final_check.Error() / start_check.Error(); }
};

struct LearnInputs {
  const InverseModel* start = nullptr;  // the model learning starts from
  SampleFile data;                      // the samples it was trained on
  std::vector<Vec3> targets_mm;
  Rig* rig = nullptr;
  std::string out_dir;
  std::vector<std::string> comments;  // provenance lines for the run and samples files
};

// Trains the learned kind on the samples file `samples_path` and writes the
// model file `model_path`; returns the model.
using Retrain =
    std::function<std::unique_ptr<InverseModel>(const std::string& samples_path, const std::string& model_path)>;

// Runs the rounds; `on_round` (may be empty) is called after each. Rows added
// per round: one per waypoint, the commanded pressures and the measured tip
// (with the sensors' pressures when every data row has them, so the play
// form of bp-hysteresis keeps them), as a new pass (rep) that starts vented,
// as every drive does. Writes out_dir as the header says, atomically: on an
// Error nothing new is left there. Throws an input Error for bad options, no
// targets or no data; a runtime Error when gnuplot cannot draw the figure.
LearnResult RunLearning(const LearnInputs& inputs, const LearnOptions& options, const Retrain& retrain,
                        const std::function<void(const LearnRound&)>& on_round);

// Before any work: an input Error when an input (option name, path pairs;
// empty paths skipped) is one of the entries RunLearning replaces in
// `out_dir` (model.json, learn.json, report.md, error-by-round.svg, or a file
// under check/ or round-1..K/), also through another path or a link.
void CheckLearnOutputs(const std::string& out_dir, int rounds,
                       const std::vector<std::pair<std::string, std::string>>& inputs);

// learn.json's text: the rounds' and the checks' errors, and the ratio.
std::string FormatLearnJson(const LearnResult& result);

}  // namespace softik
