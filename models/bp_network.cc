#include "models/bp_network.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/model_file.h"

namespace softik {
namespace {

bool AllFinite(const Vec3& v) { return v.allFinite(); }

nlohmann::json ToArray(const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

Error BodyError(const std::string& path, const std::string& what) {
  return FileError(path, 0, 0, "model file: network: " + what);
}

// A finite number of magnitude at most kMaxNetworkParameter.
bool Physical(const nlohmann::json& x) {
  return x.is_number() && std::isfinite(x.get<double>()) &&
         std::abs(x.get<double>()) <= kMaxNetworkParameter;
}

const std::string& Bound() {
  static const std::string s = "must hold finite numbers of magnitude at most 1e6";
  return s;
}

// A JSON array of `n` finite numbers within kMaxNetworkParameter.
std::vector<double> ReadNumbers(const nlohmann::json& j, const char* key, std::size_t n,
                                const std::string& path) {
  const auto& a = JsonMember(j, key, path);
  if (!a.is_array() || a.size() != n) {
    throw ModelFileError(path, j, key, "must be an array of " + std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  out.reserve(n);
  for (const auto& x : a) {
    if (!Physical(x)) throw ModelFileError(path, x, nullptr, Bound());
    out.push_back(x.get<double>());
  }
  return out;
}

Vec3 ReadVec3(const nlohmann::json& j, const char* key, const std::string& path) {
  const auto v = ReadNumbers(j, key, 3, path);
  return Vec3(v[0], v[1], v[2]);
}

// A JSON array of `rows` arrays of `cols` finite numbers, appended row-major.
void ReadMatrix(const nlohmann::json& j, const char* key, std::size_t rows, std::size_t cols,
                const std::string& path, std::vector<double>* out) {
  const auto& a = JsonMember(j, key, path);
  const std::string shape = std::to_string(rows) + " x " + std::to_string(cols);
  if (!a.is_array() || a.size() != rows) {
    throw ModelFileError(path, j, key, "must be a " + shape + " array");
  }
  for (const auto& row : a) {
    if (!row.is_array() || row.size() != cols) {
      throw ModelFileError(path, row, nullptr, "must be an array of " + std::to_string(cols) +
                                                   " numbers (" + key + " is " + shape + ")");
    }
    for (const auto& x : row) {
      if (!Physical(x)) throw ModelFileError(path, x, nullptr, Bound());
      out->push_back(x.get<double>());
    }
  }
}

}  // namespace

Standardisation Standardisation::Of(const std::vector<Vec3>& rows) {
  Standardisation s;
  if (rows.empty()) throw InputError("standardisation: no rows");
  Vec3 sum = Vec3::Zero();
  for (const auto& r : rows) sum += r;
  s.mean = sum / static_cast<double>(rows.size());
  Vec3 ss = Vec3::Zero();
  for (const auto& r : rows) ss += (r - s.mean).cwiseAbs2();
  for (int i = 0; i < 3; ++i) {
    const double sd = std::sqrt(ss[i] / static_cast<double>(rows.size()));
    // A spread below 1e-12 of the magnitude is rounding noise: treat as constant.
    const bool constant = !std::isfinite(sd) || sd <= 1e-12 * std::max(1.0, std::abs(s.mean[i]));
    s.stddev[i] = constant ? 1.0 : sd;
  }
  return s;
}

InputRange InputRange::Of(const std::vector<Vec3>& rows) {
  if (rows.empty()) throw InputError("input range: no rows");
  InputRange r;
  r.min = r.max = rows.front();
  for (const auto& x : rows) {
    r.min = r.min.cwiseMin(x);
    r.max = r.max.cwiseMax(x);
  }
  return r;
}

bool InputRange::Contains(const Vec3& x) const {
  if (!x.allFinite()) return false;
  const Vec3 margin = kInputRangeMargin * (max - min);
  return (x.array() >= (min - margin).array()).all() && (x.array() <= (max + margin).array()).all();
}

bool Standardisation::IsValid(std::string* error) const {
  if (!AllFinite(mean) || !AllFinite(stddev)) {
    if (error) *error = "standardisation: mean and stddev must be finite";
    return false;
  }
  if ((stddev.array() <= 0.0).any()) {
    if (error) *error = "standardisation: stddev must be > 0";
    return false;
  }
  return true;
}

BpNetwork::BpNetwork(int hidden, const Standardisation& input, const Standardisation& output)
    : hidden_(hidden), input_(input), output_(output) {
  if (hidden < 1) throw InputError("BP network: hidden must be >= 1 (got " +
                                   std::to_string(hidden) + ")");
  std::string why;
  if (!input.IsValid(&why) || !output.IsValid(&why)) throw InputError("BP network: " + why);
  params_.assign(static_cast<std::size_t>(BpNumParameters(hidden)), 0.0);
}

void BpNetwork::set_parameters(const std::vector<double>& params) {
  if (params.size() != params_.size()) {
    throw RuntimeError("BP network: expected " + std::to_string(params_.size()) +
                       " parameters, got " + std::to_string(params.size()));
  }
  params_ = params;
}

Vec3 BpNetwork::EvaluateStandardised(const Vec3& z_input) const {
  Vec3 out;
  BpForward(hidden_, params_.data(), z_input.data(), out.data());
  return out;
}

Vec3 BpNetwork::Evaluate(const Vec3& input, Mat3* jacobian) const {
  const Vec3 z = input_.Apply(input);
  if (jacobian == nullptr) return output_.Invert(EvaluateStandardised(z));
  // Output and input Jacobian in one sweep over the hidden layer.
  const int m = hidden_;
  const double* v = params_.data() + BpOffsetV(m);
  const double* b = params_.data() + BpOffsetB(m);
  const double* w = params_.data() + BpOffsetW(m);
  const double* beta = params_.data() + BpOffsetBeta(m);
  Vec3 out(beta[0], beta[1], beta[2]);
  Mat3 js = Mat3::Zero();
  for (int j = 0; j < m; ++j) {
    const double a = v[3 * j] * z[0] + v[3 * j + 1] * z[1] + v[3 * j + 2] * z[2] + b[j];
    const double y = BpSigmoid(a);
    const double dy = y * (1.0 - y);
    for (int q = 0; q < 3; ++q) {
      out[q] += w[q * m + j] * y;
      const double g = w[q * m + j] * dy;
      for (int i = 0; i < 3; ++i) js(q, i) += g * v[3 * j + i];
    }
  }
  // d raw_out / d raw_in = diag(sd_out) J_std diag(1 / sd_in).
  *jacobian = output_.stddev.asDiagonal() * js * input_.stddev.cwiseInverse().asDiagonal();
  return output_.Invert(out);
}

void BpNetwork::EvaluateWithParameterJacobian(int hidden, const double* params,
                                              const double* z_input, double* z_output,
                                              double* jacobian) {
  if (jacobian == nullptr) {
    BpForward(hidden, params, z_input, z_output);
    return;
  }
  const int m = hidden;
  const int np = BpNumParameters(m);
  const double* v = params + BpOffsetV(m);
  const double* b = params + BpOffsetB(m);
  const double* w = params + BpOffsetW(m);
  const double* beta = params + BpOffsetBeta(m);
  double acc[3] = {beta[0], beta[1], beta[2]};
  double* row[3] = {jacobian, jacobian + np, jacobian + 2 * np};
  for (int q = 0; q < 3; ++q) {
    for (int k = 0; k < np; ++k) row[q][k] = 0.0;
  }
  for (int j = 0; j < m; ++j) {
    const double a = v[3 * j] * z_input[0] + v[3 * j + 1] * z_input[1] +
                     v[3 * j + 2] * z_input[2] + b[j];
    const double y = BpSigmoid(a);
    const double dy = y * (1.0 - y);  // f1'(a)
    for (int q = 0; q < 3; ++q) {
      const double wqj = w[q * m + j];
      acc[q] += wqj * y;
      const double g = wqj * dy;  // d out_q / d a_j
      double* r = row[q];
      r[BpOffsetV(m) + 3 * j] = g * z_input[0];
      r[BpOffsetV(m) + 3 * j + 1] = g * z_input[1];
      r[BpOffsetV(m) + 3 * j + 2] = g * z_input[2];
      r[BpOffsetB(m) + j] = g;
      r[BpOffsetW(m) + q * m + j] = y;
    }
  }
  for (int q = 0; q < 3; ++q) {
    row[q][BpOffsetBeta(m) + q] = 1.0;
    z_output[q] = acc[q];
  }
}

double BpNetwork::AccumulateGradient(int hidden, const double* params, const double* z_input,
                                     const double* z_target, double scale, double* grad) {
  const int m = hidden;
  const double* v = params + BpOffsetV(m);
  const double* b = params + BpOffsetB(m);
  const double* w = params + BpOffsetW(m);
  // Forward pass, keeping nothing but the output: the hidden activations are
  // recomputed in the backward sweep, which avoids any scratch storage.
  double out[3];
  BpForward(m, params, z_input, out);
  double delta[3];
  double sq = 0.0;
  for (int q = 0; q < 3; ++q) {
    const double e = out[q] - z_target[q];
    sq += e * e;
    delta[q] = scale * e;
    grad[BpOffsetBeta(m) + q] += delta[q];
  }
  for (int j = 0; j < m; ++j) {
    const double a = v[3 * j] * z_input[0] + v[3 * j + 1] * z_input[1] +
                     v[3 * j + 2] * z_input[2] + b[j];
    const double y = BpSigmoid(a);
    double g = 0.0;
    for (int q = 0; q < 3; ++q) {
      grad[BpOffsetW(m) + q * m + j] += delta[q] * y;
      g += delta[q] * w[q * m + j];
    }
    g *= y * (1.0 - y);
    grad[BpOffsetV(m) + 3 * j] += g * z_input[0];
    grad[BpOffsetV(m) + 3 * j + 1] += g * z_input[1];
    grad[BpOffsetV(m) + 3 * j + 2] += g * z_input[2];
    grad[BpOffsetB(m) + j] += g;
  }
  return sq;
}

Mat3 BpNetwork::StandardisedInputJacobian(int hidden, const double* params,
                                          const double* z_input) {
  const int m = hidden;
  const double* v = params + BpOffsetV(m);
  const double* b = params + BpOffsetB(m);
  const double* w = params + BpOffsetW(m);
  Mat3 jac = Mat3::Zero();
  for (int j = 0; j < m; ++j) {
    const double a = v[3 * j] * z_input[0] + v[3 * j + 1] * z_input[1] +
                     v[3 * j + 2] * z_input[2] + b[j];
    const double y = BpSigmoid(a);
    const double dy = y * (1.0 - y);
    for (int q = 0; q < 3; ++q) {
      const double g = w[q * m + j] * dy;
      for (int i = 0; i < 3; ++i) jac(q, i) += g * v[3 * j + i];
    }
  }
  return jac;
}

void BpNetwork::ToJson(nlohmann::json* j) const {
  const int m = hidden_;
  nlohmann::json v = nlohmann::json::array(), w = nlohmann::json::array();
  for (int jj = 0; jj < m; ++jj) {
    const double* r = params_.data() + BpOffsetV(m) + 3 * jj;
    v.push_back({r[0], r[1], r[2]});
  }
  for (int q = 0; q < 3; ++q) {
    nlohmann::json row = nlohmann::json::array();
    for (int jj = 0; jj < m; ++jj) row.push_back(params_[BpOffsetW(m) + q * m + jj]);
    w.push_back(row);
  }
  nlohmann::json b = nlohmann::json::array(), beta = nlohmann::json::array();
  for (int jj = 0; jj < m; ++jj) b.push_back(params_[BpOffsetB(m) + jj]);
  for (int q = 0; q < 3; ++q) beta.push_back(params_[BpOffsetBeta(m) + q]);
  *j = nlohmann::json::object();
  (*j)["hidden"] = m;
  (*j)["activation"] = "sigmoid";
  (*j)["output"] = "linear";
  (*j)["input_mean"] = ToArray(input_.mean);
  (*j)["input_stddev"] = ToArray(input_.stddev);
  (*j)["output_mean"] = ToArray(output_.mean);
  (*j)["output_stddev"] = ToArray(output_.stddev);
  if (input_range_.has_value()) {
    (*j)["input_min"] = ToArray(input_range_->min);
    (*j)["input_max"] = ToArray(input_range_->max);
  }
  (*j)["v"] = v;
  (*j)["b"] = b;
  (*j)["w"] = w;
  (*j)["beta"] = beta;
}

BpNetwork BpNetwork::FromJson(const nlohmann::json& j, const std::string& path) {
  const auto& h = JsonMember(j, "hidden", path);
  if (!h.is_number_integer() || h.get<long long>() < 1 || h.get<long long>() > 100000) {
    throw ModelFileError(path, j, "hidden", "must be an integer in [1, 100000]");
  }
  const int m = static_cast<int>(h.get<long long>());
  if (j.value("activation", std::string("sigmoid")) != "sigmoid" ||
      j.value("output", std::string("linear")) != "linear") {
    throw BodyError(path, "only sigmoid hidden and linear output layers are supported");
  }
  Standardisation in, out;
  in.mean = ReadVec3(j, "input_mean", path);
  in.stddev = ReadVec3(j, "input_stddev", path);
  out.mean = ReadVec3(j, "output_mean", path);
  out.stddev = ReadVec3(j, "output_stddev", path);
  std::string why;
  if (!in.IsValid(&why) || !out.IsValid(&why)) throw ModelFileError(path, j, nullptr, why);
  std::vector<double> params;
  params.reserve(static_cast<std::size_t>(BpNumParameters(m)));
  ReadMatrix(j, "v", static_cast<std::size_t>(m), 3, path, &params);
  const auto b = ReadNumbers(j, "b", static_cast<std::size_t>(m), path);
  params.insert(params.end(), b.begin(), b.end());
  ReadMatrix(j, "w", 3, static_cast<std::size_t>(m), path, &params);
  const auto beta = ReadNumbers(j, "beta", 3, path);
  params.insert(params.end(), beta.begin(), beta.end());
  BpNetwork net(m, in, out);
  net.set_parameters(params);
  // Optional (files written before softik recorded it have neither key).
  if (j.contains("input_min") || j.contains("input_max")) {
    InputRange range;
    range.min = ReadVec3(j, "input_min", path);
    range.max = ReadVec3(j, "input_max", path);
    if (!(range.min.array() <= range.max.array()).all()) {
      throw ModelFileError(path, j, "input_min", "must not exceed input_max");
    }
    net.set_input_range(range);
  }
  return net;
}

}  // namespace softik
