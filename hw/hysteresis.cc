#include "hw/hysteresis.h"

#include <algorithm>
#include <utility>

namespace softik {

PlayHysteresis::PlayHysteresis(std::vector<double> widths_kpa, std::vector<double> weights,
                               double initial_kpa)
    : widths_kpa_(std::move(widths_kpa)), weights_(std::move(weights)) {
  Reset(initial_kpa);
}

double PlayHysteresis::Apply(double command_kpa) {
  if (widths_kpa_.empty()) {
    state_kpa_.assign(1, command_kpa);
    return command_kpa;
  }
  for (std::size_t j = 0; j < widths_kpa_.size(); ++j) {
    state_kpa_[j] =
        std::max(command_kpa - widths_kpa_[j], std::min(command_kpa + widths_kpa_[j], state_kpa_[j]));
  }
  return output_kpa();
}

void PlayHysteresis::Reset(double value_kpa) {
  state_kpa_.assign(std::max<std::size_t>(widths_kpa_.size(), 1), value_kpa);
}

double PlayHysteresis::output_kpa() const {
  if (widths_kpa_.empty()) return state_kpa_.front();
  double y = 0.0;
  for (std::size_t j = 0; j < widths_kpa_.size(); ++j) y += weights_[j] * state_kpa_[j];
  return y;
}

}  // namespace softik
