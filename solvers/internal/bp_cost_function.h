// Private to solvers/ and its tests (includes Ceres): the BP training
// residuals as one ceres::CostFunction with the analytic backpropagation
// Jacobian, and the equivalent autodiff functor built on the templated
// forward pass (models/bp_forward.h) that the tests check it against.
//
// Residuals r_{3n+q} = (out_q(x_n) - t_nq) / sqrt(3N), so Ceres' cost
// 1/2 sum r^2 is the loss E = MSE / 2 of solvers/trainer.h.
#pragma once

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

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

// The input-weight decay of solvers/trainer.h as residuals sqrt(lambda) v_ij
// (one per input -> hidden weight), so their share of Ceres' cost is
// lambda/2 sum v_ij^2. The Jacobian is constant: sqrt(lambda) on one entry
// per row.
class InputDecayCost final : public ceres::CostFunction {
 public:
  InputDecayCost(int hidden, double lambda) : hidden_(hidden), weight_(std::sqrt(lambda)) {
    set_num_residuals(BpOffsetB(hidden) - BpOffsetV(hidden));
    mutable_parameter_block_sizes()->push_back(BpNumParameters(hidden));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int nr = num_residuals();
    const int np = BpNumParameters(hidden_);
    for (int k = 0; k < nr; ++k) residuals[k] = weight_ * parameters[0][BpOffsetV(hidden_) + k];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* jac = jacobians[0];
      std::fill(jac, jac + static_cast<std::size_t>(nr) * np, 0.0);
      for (int k = 0; k < nr; ++k) jac[static_cast<std::size_t>(k) * np + BpOffsetV(hidden_) + k] = weight_;
    }
    return true;
  }

 private:
  int hidden_;
  double weight_;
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
