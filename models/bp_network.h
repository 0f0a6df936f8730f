// BpNetwork: the paper's 3-m-3 BP network (sigmoid hidden layer, linear
// output, eqs. 2-3) with z-score standardisation of inputs and outputs taken
// from the training rows. Raw units in, raw units out; the trainers
// (solvers/) work on the standardised problem through the parameter Jacobian.
//
//   BpNetwork net(13, Standardisation::Of(tips), Standardisation::Of(pressures));
//   net.set_parameters(trained);                 // 7m+3 values, bp_forward.h layout
//   Vec3 p_kpa = net.Evaluate(tip_mm, &dp_dtip);  // fast: no allocation
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/types.h"
#include "models/bp_forward.h"

namespace softik {

// The largest magnitude a network file may give any number of a network
// (weights, biases, standardisation means and deviations): a trained network
// of standardised data has weights of order 1 to 100, and beyond this the
// sigmoids are steps and the outputs overflow the pressure range.
inline constexpr double kMaxNetworkParameter = 1e6;

// z = (raw - mean) / stddev, per component.
struct Standardisation {
  Vec3 mean = Vec3::Zero();
  Vec3 stddev = Vec3::Ones();  // > 0; a constant column gets 1

  // Mean and population standard deviation of `rows` (at least one row); a
  // component with zero (or non-finite) spread gets stddev 1.
  static Standardisation Of(const std::vector<Vec3>& rows);
  Vec3 Apply(const Vec3& raw) const { return (raw - mean).cwiseQuotient(stddev); }
  Vec3 Invert(const Vec3& z) const { return z.cwiseProduct(stddev) + mean; }
  // True when every value is finite and every stddev > 0.
  bool IsValid(std::string* error) const;
};

// The bounding box of a network's training inputs, widened by
// kInputRangeMargin of its size on every axis: the inputs the network was
// fitted around. Outside it the network extrapolates.
struct InputRange {
  static constexpr double kInputRangeMargin = 0.1;
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();

  static InputRange Of(const std::vector<Vec3>& rows);  // at least one row
  bool Contains(const Vec3& x) const;
};

class BpNetwork {
 public:
  BpNetwork() = default;  // empty (hidden() == 0); Evaluate must not be called
  // A network with `hidden` >= 1 hidden neurons and all parameters zero.
  BpNetwork(int hidden, const Standardisation& input, const Standardisation& output);

  int hidden() const { return hidden_; }
  int num_parameters() const { return BpNumParameters(hidden_); }
  // 7m+3 values in the layout of bp_forward.h.
  const std::vector<double>& parameters() const { return params_; }
  // Throws a runtime Error if the size is not num_parameters().
  void set_parameters(const std::vector<double>& params);
  const Standardisation& input_standardisation() const { return input_; }
  // The training inputs' range, when known (trained by softik, or read from a
  // file that has "input_min" and "input_max").
  const std::optional<InputRange>& input_range() const { return input_range_; }
  void set_input_range(const InputRange& range) { input_range_ = range; }
  // False only when the range is known and `input` (raw) lies outside it.
  bool InInputRange(const Vec3& input) const {
    return !input_range_.has_value() || input_range_->Contains(input);
  }
  const Standardisation& output_standardisation() const { return output_; }

  // Raw input -> raw output (e.g. tip mm -> pressures kPa). Fills
  // `jacobian` (d output / d input, raw units, e.g. kPa/mm) when non-null.
  // Allocation-free.
  Vec3 Evaluate(const Vec3& input, Mat3* jacobian = nullptr) const;
  // Standardised input -> standardised output.
  Vec3 EvaluateStandardised(const Vec3& z_input) const;

  // Standardised output for parameters `params` (num_parameters() values,
  // not necessarily this network's own) and, when `jacobian` is non-null, its
  // derivative d out / d params by backpropagation: a row-major 3 x
  // num_parameters() block (row q = output q) written to jacobian[0 .. 3P).
  // Allocation-free; the trainers' workhorse.
  static void EvaluateWithParameterJacobian(int hidden, const double* params,
                                            const double* z_input, double* z_output,
                                            double* jacobian);
  // Backpropagation of one row's squared error: with e = out - target
  // (standardised), adds scale * (d out / d params)^T e to grad[0 .. P) and
  // returns sum_q e_q^2. Allocation-free (the gradient-descent trainer's step).
  static double AccumulateGradient(int hidden, const double* params, const double* z_input,
                                   const double* z_target, double scale, double* grad);
  // d out / d input in standardised units (3 x 3).
  static Mat3 StandardisedInputJacobian(int hidden, const double* params, const double* z_input);

  // {"hidden", "activation": "sigmoid", "output": "linear", "input_mean",
  //  "input_stddev", "output_mean", "output_stddev", "v" [m][3], "b" [m],
  //  "w" [3][m], "beta" [3]}.
  void ToJson(nlohmann::json* j) const;
  // Throws an input Error "path: model file: ..." on any missing, malformed
  // or non-finite member.
  static BpNetwork FromJson(const nlohmann::json& j, const std::string& path);

 private:
  int hidden_ = 0;
  Standardisation input_;
  Standardisation output_;
  std::vector<double> params_;
  std::optional<InputRange> input_range_;
};

}  // namespace softik
