// Rate-independent pressure hysteresis of the simulated rig: a
// Prandtl-Ishlinskii sum of play (backlash) operators per chamber, so the
// realised pressure depends on the history of commands, not on their timing.
//
//   PlayHysteresis h({1.0, 2.5, 4.0}, {0.3, 0.4, 0.3}, /*initial_kpa=*/0.0);
//   double p = h.Apply(100.0);  // ~97.35 kPa when approached from below
#pragma once

#include <vector>

namespace softik {

class PlayHysteresis {
 public:
  // Half-widths r_j (kPa) and weights w_j (summing to 1) of the play operators;
  // every operator starts at `initial_kpa`. No operators: the identity.
  PlayHysteresis(std::vector<double> widths_kpa, std::vector<double> weights,
                 double initial_kpa);

  // Moves every play operator to the command x (kPa) and returns the output
  //   y = sum_j w_j z_j,  z_j <- max(x - r_j, min(x + r_j, z_j)).
  // The output stays within the range of the commands seen so far.
  double Apply(double command_kpa);
  // Sets every operator's state to `value_kpa` (e.g. after venting).
  void Reset(double value_kpa);
  double output_kpa() const;

 private:
  std::vector<double> widths_kpa_, weights_, state_kpa_;
};

}  // namespace softik
