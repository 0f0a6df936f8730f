// Private to solvers/ and its tests (includes Ceres): the BP training
// residuals as one ceres::CostFunction with the analytic backpropagation
// Jacobian, and the equivalent autodiff functor built on the templated
// forward pass (models/bp_forward.h) that the tests check it against.
//
// Residuals r_{3n+q} = (out_q(x_n) - t_nq) / sqrt(3N), so Ceres' cost
// 1/2 sum r^2 is the loss E = MSE / 2 of solvers/trainer.h.
#pragma once

#include <ceres/ceres.h>

#include <cmath>

#include "models/bp_forward.h"
#include "models/bp_network.h"
#include "solvers/trainer.h"

namespace softik::internal {

class BpResidualCost final : public ceres::CostFunction {
 public:
  // `data` must outlive the cost function.
  BpResidualCost(const StandardisedData* data, int hidden)
      : data_(data),
        hidden_(hidden),
        scale_(1.0 / std::sqrt(3.0 * static_cast<double>(data->size()))) {
    set_num_residuals(3 * static_cast<int>(data->size()));
    mutable_parameter_block_sizes()->push_back(BpNumParameters(hidden));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int np = BpNumParameters(hidden_);
    double* jac = jacobians != nullptr ? jacobians[0] : nullptr;
    for (std::size_t n = 0; n < data_->size(); ++n) {
      double out[3];
      double* rows = jac != nullptr ? jac + 3 * n * static_cast<std::size_t>(np) : nullptr;
      BpNetwork::EvaluateWithParameterJacobian(hidden_, parameters[0], data_->inputs[n].data(),
                                               out, rows);
      for (int q = 0; q < 3; ++q) residuals[3 * n + q] = scale_ * (out[q] - data_->targets[n][q]);
      if (rows != nullptr) {
        for (int k = 0; k < 3 * np; ++k) rows[k] *= scale_;
      }
    }
    return true;
  }

 private:
  const StandardisedData* data_;
  int hidden_;
  double scale_;
};

// The same residuals for ceres::DynamicAutoDiffCostFunction: the templated
// forward pass on Jets (tests only; the analytic Jacobian is faster).
struct BpResidualFunctor {
  const StandardisedData* data;
  int hidden;

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const double scale = 1.0 / std::sqrt(3.0 * static_cast<double>(data->size()));
    for (std::size_t n = 0; n < data->size(); ++n) {
      T out[3];
      BpForwardMixed(hidden, parameters[0], data->inputs[n].data(), out);
      for (int q = 0; q < 3; ++q) residuals[3 * n + q] = scale * (out[q] - data->targets[n][q]);
    }
    return true;
  }
};

}  // namespace softik::internal
