#include "solvers/trainer.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/parallel.h"
#include "core/seed.h"
#include "solvers/trainer_internal.h"

namespace softik {
namespace {

// Uniform in [lo, hi) from the top 53 bits: identical on every platform,
// unlike std::uniform_real_distribution.
double Uniform(std::mt19937_64* rng, double lo, double hi) {
  const double u = static_cast<double>((*rng)() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

bool ParseTrainerKind(std::string_view text, TrainerKind* kind) {
  if (text == "lm") return *kind = TrainerKind::kLevenbergMarquardt, true;
  if (text == "gd") return *kind = TrainerKind::kGradientDescent, true;
  return false;
}
bool ParseGdMode(std::string_view text, GdMode* mode) {
  if (text == "batch") return *mode = GdMode::kBatch, true;
  if (text == "online") return *mode = GdMode::kOnline, true;
  return false;
}
bool ParseInitKind(std::string_view text, InitKind* kind) {
  if (text == "nguyen-widrow") return *kind = InitKind::kNguyenWidrow, true;
  if (text == "uniform") return *kind = InitKind::kUniform, true;
  return false;
}
std::string_view ToString(TrainerKind kind) {
  return kind == TrainerKind::kLevenbergMarquardt ? "lm" : "gd";
}
std::string_view ToString(GdMode mode) { return mode == GdMode::kBatch ? "batch" : "online"; }
std::string_view ToString(InitKind kind) {
  return kind == InitKind::kNguyenWidrow ? "nguyen-widrow" : "uniform";
}

bool TrainerOptions::IsValid(std::string* error) const {
  if (hidden < 1 || hidden > 1000) {
    return Fail(error, "hidden must be in [1, 1000] (got " + std::to_string(hidden) + ")");
  }
  if (!std::isfinite(learning_rate) || learning_rate <= 0.0) {
    return Fail(error, "learning rate must be finite and > 0 (got " + Num(learning_rate) + ")");
  }
  if (max_iterations < 1) {
    return Fail(error, "max iterations (epochs) must be >= 1 (got " +
                           std::to_string(max_iterations) + ")");
  }
  if (!std::isfinite(goal_mse) || goal_mse < 0.0) {
    return Fail(error, "goal MSE must be finite and >= 0 (got " + Num(goal_mse) + ")");
  }
  if (!std::isfinite(init_scale) || init_scale <= 0.0) {
    return Fail(error, "init scale must be finite and > 0 (got " + Num(init_scale) + ")");
  }
  if (!std::isfinite(input_decay) || input_decay < 0.0) {
    return Fail(error, "input decay must be finite and >= 0 (got " + Num(input_decay) + ")");
  }
  if (restarts < 1 || restarts > 100000) {
    return Fail(error, "restarts must be in [1, 100000] (got " + std::to_string(restarts) + ")");
  }
  if (num_threads < 0) {
    return Fail(error, "threads must be >= 0 (got " + std::to_string(num_threads) + ")");
  }
  for (const auto& [name, value] : {std::pair{"function tolerance", function_tolerance},
                                    std::pair{"gradient tolerance", gradient_tolerance},
                                    std::pair{"parameter tolerance", parameter_tolerance}}) {
    if (!std::isfinite(value) || value < 0.0) {
      return Fail(error, std::string(name) + " must be finite and >= 0 (got " + Num(value) + ")");
    }
  }
  return true;
}

std::string TrainerOptions::ToJsonString() const {
  nlohmann::ordered_json j;
  j["hidden"] = hidden;
  j["solver"] = std::string(ToString(solver));
  j["learning_rate"] = learning_rate;
  j["max_iterations"] = max_iterations;
  j["goal_mse"] = goal_mse;
  j["gd_mode"] = std::string(ToString(gd_mode));
  j["init"] = std::string(ToString(init));
  j["init_scale"] = init_scale;
  j["seed"] = seed;
  j["input_decay"] = input_decay;
  j["restarts"] = restarts;
  j["function_tolerance"] = function_tolerance;
  j["gradient_tolerance"] = gradient_tolerance;
  j["parameter_tolerance"] = parameter_tolerance;
  return j.dump();
}

std::string TrainingSummary::BriefReport() const {
  std::ostringstream s;
  s << solver << " 3-" << hidden << "-3: " << iterations << " iterations, MSE " << initial_mse
    << " -> " << final_mse << ", " << termination << ", best of " << restarts << " restart"
    << (restarts == 1 ? "" : "s") << " (" << restarts_reaching_goal << " reached the goal), "
    << seconds << " s";
  return s.str();
}

double StandardisedMse(int hidden, const std::vector<double>& params,
                       const StandardisedData& data) {
  if (data.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (std::size_t n = 0; n < data.size(); ++n) {
    double out[3];
    BpForward(hidden, params.data(), data.inputs[n].data(), out);
    for (int q = 0; q < 3; ++q) {
      const double e = out[q] - data.targets[n][q];
      sum += e * e;
    }
  }
  return sum / (3.0 * static_cast<double>(data.size()));
}

double InputWeightSquaredNorm(int hidden, const std::vector<double>& params) {
  double sum = 0.0;
  for (int k = BpOffsetV(hidden); k < BpOffsetB(hidden); ++k) {
    sum += params[static_cast<std::size_t>(k)] * params[static_cast<std::size_t>(k)];
  }
  return sum;
}

std::vector<double> InitialParameters(const TrainerOptions& options, int restart) {
  const int m = options.hidden;
  std::vector<double> p(static_cast<std::size_t>(BpNumParameters(m)), 0.0);
  std::mt19937_64 rng(SplitMix64(options.seed ^ SplitMix64(static_cast<std::uint64_t>(restart))));
  const double s = options.init_scale;
  if (options.init == InitKind::kUniform) {
    for (double& x : p) x = Uniform(&rng, -s, s);
    return p;
  }
  // Nguyen-Widrow: each hidden neuron's weight vector has a random direction
  // and norm 0.7 m^(1/n), its bias is uniform in [-norm, norm], so that the
  // neurons' active regions tile the (standardised) input range.
  const double norm = 0.7 * std::cbrt(static_cast<double>(m));
  for (int j = 0; j < m; ++j) {
    double* v = p.data() + BpOffsetV(m) + 3 * j;
    double len = 0.0;
    do {
      for (int i = 0; i < 3; ++i) v[i] = Uniform(&rng, -1.0, 1.0);
      len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    } while (len < 1e-3);
    for (int i = 0; i < 3; ++i) v[i] *= norm / len;
    p[static_cast<std::size_t>(BpOffsetB(m) + j)] = Uniform(&rng, -norm, norm);
  }
  for (int k = BpOffsetW(m); k < BpOffsetBeta(m); ++k) {
    p[static_cast<std::size_t>(k)] = Uniform(&rng, -s, s);
  }
  return p;  // output biases beta start at 0 (the standardised targets' mean)
}

void Trainer::Train(const StandardisedData& data, BpNetwork* network,
                    TrainingSummary* summary) const {
  const auto start = std::chrono::steady_clock::now();
  if (data.size() == 0) throw InputError("training: no training rows");
  if (data.inputs.size() != data.targets.size()) {
    throw InputError("training: inputs and targets differ in number");
  }
  if (network == nullptr || network->hidden() != options_.hidden) {
    throw InputError("training: the network's hidden size differs from the options'");
  }
  const int restarts = options_.restarts;
  std::vector<TrainingRun> runs(static_cast<std::size_t>(restarts));
  std::vector<std::vector<double>> params(static_cast<std::size_t>(restarts));
  ParallelFor(static_cast<std::size_t>(restarts), options_.num_threads, [&](std::size_t r) {
    params[r] = InitialParameters(options_, static_cast<int>(r));
    if (!options_.StopRequested()) runs[r] = Minimise(data, &params[r]);
  });
  if (options_.StopRequested()) throw RuntimeError("training interrupted");
  std::size_t best = 0;
  int total = 0, reaching = 0;
  const auto key = [](double mse) {
    return std::isfinite(mse) ? mse : std::numeric_limits<double>::infinity();
  };
  for (std::size_t r = 0; r < runs.size(); ++r) {
    total += runs[r].iterations;
    reaching += runs[r].goal_reached;
    if (key(runs[r].final_mse) < key(runs[best].final_mse)) best = r;
  }
  network->set_parameters(params[best]);
  if (summary == nullptr) return;
  const TrainingRun& b = runs[best];
  summary->solver = std::string(ToString(options_.solver));
  if (options_.solver == TrainerKind::kGradientDescent) {
    summary->solver += std::string("-") + std::string(ToString(options_.gd_mode));
  }
  summary->hidden = options_.hidden;
  summary->num_parameters = BpNumParameters(options_.hidden);
  summary->num_rows = static_cast<int>(data.size());
  summary->iterations = b.iterations;
  summary->total_iterations = total;
  summary->loss_history = b.loss_history;
  summary->initial_mse = b.initial_mse;
  summary->final_mse = b.final_mse;
  summary->termination = b.termination;
  summary->goal_reached = b.goal_reached;
  summary->restarts = restarts;
  summary->best_restart = static_cast<int>(best);
  summary->restarts_reaching_goal = reaching;
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::unique_ptr<Trainer> MakeTrainer(const TrainerOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("trainer options: " + why);
  switch (options.solver) {
    case TrainerKind::kLevenbergMarquardt:
      return internal::MakeLmTrainer(options);
    case TrainerKind::kGradientDescent:
      return internal::MakeGdTrainer(options);
  }
  throw InputError("trainer options: unknown solver");
}

}  // namespace softik
