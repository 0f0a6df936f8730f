// The input-weight decay (solvers/trainer.h, `softik train --input-decay`)
// on the simulated rig's grid, on rig seeds the benchmark does not use: LM
// with the decay reaches the same training goal and predicts the paper
// split's test rows (chamber 1 at 40, 120 and 200 kPa, the last beyond the
// training levels) better than LM without it, over several initialisations.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/dataset.h"
#include "core/metrics.h"
#include "hw/collect.h"
#include "hw/rig_config.h"
#include "hw/sim_rig.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"

namespace softik {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(InputDecay, PredictsTheSimulatedGridsTestRowsBetterAtTheSameGoal) {
  for (const std::uint64_t rig_seed : {3u, 5u}) {
    SimRigOptions ro;
    ro.seed = rig_seed;
    SimRig rig(RigConfig{}, ro);
    const Pairs pairs = AverageRepetitions(CollectGrid(rig, GridProtocol{}));
    const Split split = MakeSplit(pairs, SplitKind::kPaper);
    const Pairs train = Subset(pairs, split.train);
    const Pairs test = Subset(pairs, split.test);
    std::vector<double> r2_plain, r2_decay;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      for (const double decay : {0.0, 1e-5}) {
        TrainerOptions o;
        o.goal_mse = 1e-3;
        o.max_iterations = 2000;
        o.seed = seed;
        o.input_decay = decay;
        TrainingSummary s;
        const auto model = TrainBpInverse(train, o, ro.limits, &s);
        EXPECT_TRUE(s.goal_reached) << "rig seed " << rig_seed << ", " << s.BriefReport();
        std::vector<Vec3> predicted;
        for (const auto& p : model->PredictBatch(test.tips_mm)) predicted.push_back(p.pressures_kpa);
        const double r2 = ComputePressureMetrics(predicted, test.pressures_kpa, ro.limits).r2;
        (decay > 0.0 ? r2_decay : r2_plain).push_back(r2);
      }
    }
    // Medians over the five initialisations; the decay's gain on these grids
    // is 1e-3 to 2e-3 in R^2, above the 5e-4 asked here.
    EXPECT_GT(Median(r2_decay), Median(r2_plain) + 5e-4) << "rig seed " << rig_seed;
    EXPECT_GT(Median(r2_decay), 0.99) << "rig seed " << rig_seed;
  }
}

}  // namespace
}  // namespace softik
