#include "studies/bp_training.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"

namespace softik {

bool BpTrainSettings::IsValid(std::string* error) const {
  if (max_iterations < 1 || max_iterations > 1000000) {
    *error = "--epochs must be in [1, 1000000]";
    return false;
  }
  if (!(goal_mse >= 0.0) || !std::isfinite(goal_mse)) {
    *error = "--goal must be a number >= 0";
    return false;
  }
  GdMode mode;
  if (!ParseGdMode(gd_mode, &mode)) {
    *error = "--gd-mode must be batch or online";
    return false;
  }
  if (!(input_decay >= 0.0) || !std::isfinite(input_decay)) {
    *error = "--input-decay must be a number >= 0";
    return false;
  }
  if (restarts < 1 || restarts > 1000) {
    *error = "--restarts must be in [1, 1000]";
    return false;
  }
  return true;
}

std::string BpTrainSettings::ToJsonString() const {
  nlohmann::ordered_json j;
  j["max_iterations"] = max_iterations;
  j["goal_mse"] = goal_mse;
  j["gd_mode"] = gd_mode;
  j["restarts"] = restarts;
  if (input_decay > 0.0) j["input_decay"] = input_decay;
  return j.dump();
}

TrainerOptions TrainerOptionsOf(const SweepRunSpec& spec, const BpTrainSettings& settings) {
  TrainerOptions o;
  o.hidden = spec.hidden;
  if (!ParseTrainerKind(spec.trainer, &o.solver)) {
    throw InputError("unknown trainer '" + spec.trainer + "' (lm, gd)");
  }
  if (spec.lr > 0.0) o.learning_rate = spec.lr;
  o.max_iterations = settings.max_iterations;
  o.goal_mse = settings.goal_mse;
  ParseGdMode(settings.gd_mode, &o.gd_mode);
  o.seed = spec.seed;
  o.restarts = settings.restarts;
  o.input_decay = settings.input_decay;
  o.num_threads = 1;
  return o;
}

TrainCallback MakeBpTrainCallback(const BpTrainSettings& settings, const PressureLimits& limits) {
  std::string why;
  if (!settings.IsValid(&why)) throw InputError(why);
  return [settings, limits](const SweepRunSpec& spec, const Pairs& fit) {
    const TrainerOptions o = TrainerOptionsOf(spec, settings);
    TrainingSummary summary;
    std::shared_ptr<const InverseModel> model = TrainBpInverse(fit, o, limits, &summary);
    TrainedRun run;
    run.model = std::move(model);
    run.iterations = summary.iterations;
    run.train_loss = summary.final_mse;
    run.loss_history = summary.loss_history;
    run.termination = summary.termination;
    run.seconds = summary.seconds;
    return run;
  };
}

}  // namespace softik
