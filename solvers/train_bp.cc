#include "solvers/train_bp.h"

#include <limits>

#include "core/error.h"

namespace softik {
namespace {

void CheckRows(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs) {
  if (inputs.empty()) throw InputError("training: no training rows");
  if (inputs.size() != outputs.size()) {
    throw InputError("training: " + std::to_string(inputs.size()) + " inputs but " +
                     std::to_string(outputs.size()) + " outputs");
  }
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    if (!inputs[n].allFinite() || !outputs[n].allFinite()) {
      throw InputError("training: row " + std::to_string(n + 1) + " is not finite");
    }
  }
}

}  // namespace

BpNetwork TrainBpNetwork(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                         const TrainerOptions& options, TrainingSummary* summary) {
  CheckRows(inputs, outputs);
  const auto trainer = MakeTrainer(options);  // validates the options
  const Standardisation in = Standardisation::Of(inputs);
  const Standardisation out = Standardisation::Of(outputs);
  StandardisedData data;
  data.inputs.reserve(inputs.size());
  data.targets.reserve(outputs.size());
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    data.inputs.push_back(in.Apply(inputs[n]));
    data.targets.push_back(out.Apply(outputs[n]));
  }
  BpNetwork network(options.hidden, in, out);
  network.set_input_range(InputRange::Of(inputs));
  TrainingSummary local;
  trainer->Train(data, &network, summary != nullptr ? summary : &local);
  return network;
}

std::unique_ptr<BpInverseModel> TrainBpInverse(const Pairs& train, const TrainerOptions& options,
                                               const PressureLimits& limits,
                                               TrainingSummary* summary) {
  std::string why;
  if (!limits.IsValid(&why)) throw InputError("training: " + why);
  return std::make_unique<BpInverseModel>(
      TrainBpNetwork(train.tips_mm, train.pressures_kpa, options, summary), limits);
}

std::unique_ptr<BpForwardModel> TrainBpForward(const Pairs& train, const TrainerOptions& options,
                                               TrainingSummary* summary) {
  return std::make_unique<BpForwardModel>(
      TrainBpNetwork(train.pressures_kpa, train.tips_mm, options, summary));
}

double StandardisedMse(const BpNetwork& network, const std::vector<Vec3>& inputs,
                       const std::vector<Vec3>& outputs) {
  if (inputs.size() != outputs.size()) {
    throw InputError("standardised MSE: inputs and outputs differ in number");
  }
  if (inputs.empty()) return std::numeric_limits<double>::quiet_NaN();
  const Standardisation& in = network.input_standardisation();
  const Standardisation& out = network.output_standardisation();
  double sum = 0.0;
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    const Vec3 e = network.EvaluateStandardised(in.Apply(inputs[n])) - out.Apply(outputs[n]);
    sum += e.squaredNorm();
  }
  return sum / (3.0 * static_cast<double>(inputs.size()));
}

double StandardisedMse(const BpInverseModel& model, const Pairs& pairs) {
  return StandardisedMse(model.network(), pairs.tips_mm, pairs.pressures_kpa);
}

double StandardisedMse(const BpForwardModel& model, const Pairs& pairs) {
  return StandardisedMse(model.network(), pairs.pressures_kpa, pairs.tips_mm);
}

}  // namespace softik
