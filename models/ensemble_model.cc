#include "models/ensemble_model.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "models/model_file.h"

namespace softik {

EnsembleModel::EnsembleModel(std::vector<BpNetwork> members, double flag_threshold_kpa,
                             const PressureLimits& limits)
    : InverseModel(limits), members_(std::move(members)), flag_threshold_kpa_(flag_threshold_kpa) {
  if (members_.size() < 2) throw InputError("ensemble model: needs at least two members");
  for (const BpNetwork& m : members_) {
    if (m.hidden() < 1) throw InputError("ensemble model: empty member network");
  }
  if (!(flag_threshold_kpa_ >= 0.0) || !std::isfinite(flag_threshold_kpa_)) {
    throw InputError("ensemble model: flag threshold must be a finite number >= 0 kPa");
  }
}

std::string EnsembleModel::name() const {
  return "ensemble " + std::to_string(members_.size()) + " x BP 3-" +
         std::to_string(members_.front().hidden()) + "-3";
}

namespace {

// As BpInverseModel: a target is vouched for when it lies among the tips
// some member was trained on.
bool InAnyMembersRange(const std::vector<BpNetwork>& members, const Vec3& tip_mm) {
  for (const BpNetwork& m : members) {
    if (m.InInputRange(tip_mm)) return true;
  }
  return false;
}

}  // namespace

void EnsembleModel::Moments(const Vec3& tip_mm, Vec3* mean, Vec3* stddev) const {
  Vec3 sum = Vec3::Zero();
  Vec3 sum_sq = Vec3::Zero();
  const Vec3 ref = members_.front().Evaluate(tip_mm);  // shifted sums: no cancellation
  for (const BpNetwork& m : members_) {
    const Vec3 d = m.Evaluate(tip_mm) - ref;
    sum += d;
    sum_sq += d.cwiseProduct(d);
  }
  const double n = static_cast<double>(members_.size());
  *mean = ref + sum / n;
  const Vec3 var = (sum_sq - sum.cwiseProduct(sum) / n) / (n - 1.0);
  *stddev = var.cwiseMax(0.0).cwiseSqrt();
}

Vec3 EnsembleModel::Uncertainty(const Vec3& tip_mm) const {
  Vec3 mean, sd;
  Moments(tip_mm, &mean, &sd);
  return sd;
}

EnsemblePrediction EnsembleModel::PredictWithUncertainty(const Vec3& tip_mm) const {
  EnsemblePrediction out;
  Vec3 mean, sd;
  Moments(tip_mm, &mean, &sd);
  out.prediction = ApplyLimits(limits(), mean, InAnyMembersRange(members_, tip_mm));
  out.uncertainty_kpa = sd;
  // NaN spread (a non-finite target) is flagged too.
  out.high_uncertainty = !(sd.maxCoeff() <= flag_threshold_kpa_);
  return out;
}

InverseModel::Raw EnsembleModel::PredictRaw(const Vec3& tip_mm) const {
  Raw raw;
  Vec3 sd;
  Moments(tip_mm, &raw.pressures_kpa, &sd);
  raw.reachable = InAnyMembersRange(members_, tip_mm);
  return raw;
}

void EnsembleModel::SaveBody(nlohmann::json* body) const {
  *body = nlohmann::json::object();
  (*body)["flag_threshold_kpa"] = flag_threshold_kpa_;
  nlohmann::json members = nlohmann::json::array();
  for (const BpNetwork& m : members_) {
    nlohmann::json j;
    m.ToJson(&j);
    members.push_back(std::move(j));
  }
  (*body)["members"] = std::move(members);
}

std::unique_ptr<EnsembleModel> EnsembleModel::FromBody(const nlohmann::json& body,
                                                       const PressureLimits& limits,
                                                       const std::string& path) {
  const double threshold = JsonNumber(body, "flag_threshold_kpa", path);
  const auto& members = JsonMember(body, "members", path);
  if (!members.is_array() || members.size() < 2) {
    throw FileError(path, 0, 0, "model file: ensemble 'members' must be an array of >= 2 networks");
  }
  std::vector<BpNetwork> nets;
  for (const auto& m : members) nets.push_back(BpNetwork::FromJson(m, path));
  if (!(threshold >= 0.0)) {
    throw FileError(path, 0, 0, "model file: ensemble 'flag_threshold_kpa' must be >= 0");
  }
  return std::make_unique<EnsembleModel>(std::move(nets), threshold, limits);
}

std::string FormatEnsemblePredictions(const EnsembleModel& model, const std::vector<Target>& targets,
                                      const std::vector<std::string>& comments) {
  bool timed = !targets.empty();
  for (const Target& t : targets) timed = timed && t.t_s.has_value();
  std::vector<std::string> header = {"x_mm", "y_mm", "z_mm"};
  if (timed) header.push_back("t_s");
  header.insert(header.end(),
                {"p1_kpa", "p2_kpa", "p3_kpa", "status", "uncertainty_kpa", "flag"});
  CsvWriter w(header);
  for (const auto& c : comments) w.Comment(c);
  w.Comment("uncertainty_kpa: largest chamber's spread of " + std::to_string(model.members().size()) +
            " members; flag high-uncertainty above " + FormatDouble(model.flag_threshold_kpa()) +
            " kPa");
  for (const Target& t : targets) {
    const EnsemblePrediction u = model.PredictWithUncertainty(t.tip_mm);
    w.Add(t.tip_mm[0]).Add(t.tip_mm[1]).Add(t.tip_mm[2]);
    if (timed) w.Add(*t.t_s);
    const Vec3& p = u.prediction.pressures_kpa;
    w.Add(p[0]).Add(p[1]).Add(p[2]).Add(ToString(u.prediction.status));
    w.Add(u.uncertainty_kpa.maxCoeff());  // finite: targets read from files are finite
    w.Add(u.high_uncertainty ? std::string_view("high-uncertainty") : std::string_view("ok"));
    w.EndRow();
  }
  return w.str();
}

void WriteEnsemblePredictions(const std::string& path, const EnsembleModel& model,
                              const std::vector<Target>& targets,
                              const std::vector<std::string>& comments) {
  WriteFileAtomic(path, FormatEnsemblePredictions(model, targets, comments));
}

}  // namespace softik
