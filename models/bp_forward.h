// The BP network's forward pass (paper eqs. 2-3), written once and templated
// on the scalar type: double for inference, ceres::Jet for autodiff checks.
// Header-only and free of Ceres; works on standardised (z-score) values.
//
//   double out[3];
//   BpForward(hidden, params.data(), z_in, out);
#pragma once

#include <cmath>

namespace softik {

// Flat parameter layout of a 3-m-3 network, m = hidden:
//   V    [m x 3] row-major, V[j*3+i]  weight input i -> hidden j   (v_ij)
//   b    [m]                           bias of hidden j            (b_j)
//   W    [3 x m] row-major, W[q*m+j]  weight hidden j -> output q  (omega_jq)
//   beta [3]                           bias of output q            (beta_q)
// 3m + m + 3m + 3 = 7m + 3 values (94 for m = 13; NOTES.md erratum 7).
inline constexpr int kBpInputs = 3;
inline constexpr int kBpOutputs = 3;
constexpr int BpNumParameters(int hidden) { return 7 * hidden + 3; }
constexpr int BpOffsetV(int /*hidden*/) { return 0; }
constexpr int BpOffsetB(int hidden) { return 3 * hidden; }
constexpr int BpOffsetW(int hidden) { return 4 * hidden; }
constexpr int BpOffsetBeta(int hidden) { return 7 * hidden; }

// The hidden activation f1, the logistic sigmoid 1 / (1 + e^-a) (eq. 2).
template <typename T>
inline T BpSigmoid(const T& a) {
  using std::exp;
  return T(1.0) / (T(1.0) + exp(-a));
}

// out = W f1(V x + b) + beta, with linear output f2 (eqs. 2-3). `params`
// holds BpNumParameters(hidden) values in the layout above; `x` and `out` hold
// 3 standardised values each. No allocation.
template <typename T>
inline void BpForward(int hidden, const T* params, const T* x, T* out) {
  const T* v = params + BpOffsetV(hidden);
  const T* b = params + BpOffsetB(hidden);
  const T* w = params + BpOffsetW(hidden);
  const T* beta = params + BpOffsetBeta(hidden);
  T acc[kBpOutputs] = {beta[0], beta[1], beta[2]};
  for (int j = 0; j < hidden; ++j) {
    const T a = v[3 * j] * x[0] + v[3 * j + 1] * x[1] + v[3 * j + 2] * x[2] + b[j];  // eq. (2)
    const T y = BpSigmoid(a);
    acc[0] += w[j] * y;  // eq. (3)
    acc[1] += w[hidden + j] * y;
    acc[2] += w[2 * hidden + j] * y;
  }
  out[0] = acc[0];
  out[1] = acc[1];
  out[2] = acc[2];
}

// The same forward pass with parameters and inputs of different scalar types
// (e.g. Jet parameters, double inputs), as a Ceres functor needs.
template <typename T, typename U>
inline void BpForwardMixed(int hidden, const T* params, const U* x, T* out) {
  const T xt[kBpInputs] = {T(x[0]), T(x[1]), T(x[2])};
  BpForward(hidden, params, xt, out);
}

}  // namespace softik
