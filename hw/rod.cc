#include "hw/rod.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "core/csv.h"
#include "core/error.h"
#include "hw/internal/so3.h"
#include "hw/sim_random.h"

namespace softik {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using so3::Exp;
using so3::Hat;
using so3::RightJacobian;

constexpr double kPi = std::numbers::pi;
const Vector3d kEz(0.0, 0.0, 1.0);

// Gauss-Legendre nodes and weights on [0, 1] for n = 2 or 3.
void GaussLegendre01(int n, std::vector<double>* x, std::vector<double>* w) {
  if (n == 2) {
    const double a = 0.5 / std::sqrt(3.0);
    *x = {0.5 - a, 0.5 + a};
    *w = {0.5, 0.5};
  } else {
    const double a = 0.5 * std::sqrt(0.6);
    *x = {0.5 - a, 0.5, 0.5 + a};
    *w = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
  }
}

// Smallest absolute difference of two angles, rad.
double AngleDistance(double a, double b) {
  double d = std::fmod(std::abs(a - b), 2.0 * kPi);
  return std::min(d, 2.0 * kPi - d);
}

}  // namespace

BuiltActuator MakeBuild(const RigConfig& config) {
  BuiltActuator b;
  SimRandom rng(config.build.seed ^ 0x5eedb01d5eedb01dULL);
  const double area = config.geometry.chamber_area_mm2();
  for (int i = 0; i < 3; ++i) {
    // Draws in a fixed order so a build depends on its seed alone.
    const double u_area = 2.0 * rng.Uniform() - 1.0;
    const double u_stiff = 2.0 * rng.Uniform() - 1.0;
    const double u_angle = rng.Uniform();
    const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    const double angle_off_deg =
        (config.build.angle_max_deg <= 0.0)
            ? 0.0
            : sign * (config.build.angle_min_deg +
                      u_angle * (config.build.angle_max_deg - config.build.angle_min_deg));
    b.angle_rad[i] = (config.geometry.chamber_angles_deg[i] + angle_off_deg) * kPi / 180.0;
    b.area_mm2[i] = area * (1.0 + u_area * config.build.area_spread_pct / 100.0);
    b.stiffness_factor[i] = 1.0 + u_stiff * config.build.stiffness_spread_pct / 100.0;
  }
  return b;
}

// Everything Forward computes from the unknowns.
struct RodModel::Kinematics {
  std::vector<Matrix3d> frame;      // Q_j of segment j = 0..N
  std::vector<Matrix3d> joint_frame;  // mid-joint frames Q_l Exp(h kappa_l / 2)
  std::vector<Vector3d> start;      // X_j: start of segment j; X_{N+1} = body tip
  std::vector<Vector3d> moment_lever;  // A_l = sum over distal weights W_b (c_b - X_{l+1})
  std::vector<double> axial_weight;    // weight hanging below the middle of segment j
  Vector3d marker;
};

RodModel::RodModel(const RigConfig& config, const BuiltActuator& build)
    : config_(config), build_(build) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError("rig configuration: " + error);
  const RigGeometry& g = config.geometry;
  n_ = config.solver.elements;
  h_mm_ = g.body_length_mm / n_;
  // Segments: a half segment at each end, whole ones between the joints.
  seg_len_mm_.assign(n_ + 1, h_mm_);
  seg_len_mm_.front() = seg_len_mm_.back() = 0.5 * h_mm_;
  const double weight_per_mm =
      config.material.density_kg_m3 * 1e-9 * g.body_area_mm2() * config.material.gravity_m_s2;
  seg_weight_n_.resize(n_ + 1);
  for (int j = 0; j <= n_; ++j) seg_weight_n_[j] = weight_per_mm * seg_len_mm_[j];
  cap_weight_n_ = config.material.cap_mass_g * 1e-3 * config.material.gravity_m_s2;

  // Cross-section quadrature: the body disc (Gauss-Legendre in r, trapezoid in
  // angle, offset half a step so no point lies on a sector boundary) minus the
  // three chamber discs (negative areas), exact for the linear section
  // properties and three-fold symmetric for a symmetric build.
  std::vector<double> gx, gw;
  auto add_disc = [&](double cx, double cy, double radius, int nr, int na, double angle0,
                      double sign) {
    GaussLegendre01(nr, &gx, &gw);
    for (int i = 0; i < nr; ++i) {
      const double r = radius * gx[i];
      for (int k = 0; k < na; ++k) {
        const double a = angle0 + (k + 0.5) * 2.0 * kPi / na;
        const double area = sign * radius * gw[i] * r * 2.0 * kPi / na;
        fibres_.push_back({cx + r * std::cos(a), cy + r * std::sin(a), area});
      }
    }
  };
  add_disc(0.0, 0.0, g.body_radius_mm, 2, 12, build.angle_rad[0], 1.0);
  for (int i = 0; i < 3; ++i) {
    add_disc(g.chamber_offset_mm * std::cos(build.angle_rad[i]),
             g.chamber_offset_mm * std::sin(build.angle_rad[i]), g.chamber_radius_mm, 2, 6,
             build.angle_rad[i], -1.0);
  }
  // Each fibre takes the stiffness of the silicone around its nearest chamber.
  double polar = 0.0;
  for (const Fibre& f : fibres_) {
    const double a = std::atan2(f.y_mm, f.x_mm);
    int nearest = 0;
    for (int i = 1; i < 3; ++i) {
      if (AngleDistance(a, build.angle_rad[i]) < AngleDistance(a, build.angle_rad[nearest])) {
        nearest = i;
      }
    }
    fibre_scale_.push_back(build.stiffness_factor[nearest]);
    polar += f.area_mm2 * (f.x_mm * f.x_mm + f.y_mm * f.y_mm);
  }
  // Linear torsion, G J with the initial shear modulus mu0 = 2 C1.
  torsion_gj_ = 2.0 * config.material.yeoh_c1_mpa * polar;
  for (int i = 0; i < 3; ++i) {
    const Vector3d rho(g.chamber_offset_mm * std::cos(build.angle_rad[i]),
                       g.chamber_offset_mm * std::sin(build.angle_rad[i]), 0.0);
    chamber_area_[i] = build.area_mm2[i];
    chamber_moment_arm_[i] = build.area_mm2[i] * rho.cross(kEz);
  }
  Reset();
}

Eigen::VectorXd RodModel::StraightState() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(num_unknowns());
  q.tail(n_ + 1).setOnes();
  return q;
}

void RodModel::Reset() {
  q_ = StraightState();
  last_p_kpa_.setZero();
  if (!Newton(last_p_kpa_, &q_, &solution_.iterations, &lu_, false)) {
    throw RuntimeError("simulated rig: no equilibrium at rest");
  }
  solution_ = Shape(q_);
}

Vec3 RodModel::MarkerNear(const Vec3& p_kpa) const {
  Eigen::VectorXd r;
  if (!p_kpa.allFinite() || !Evaluate(q_, p_kpa, &r, nullptr)) {
    throw RuntimeError("simulated rig: pressures out of the model's domain");
  }
  Eigen::VectorXd q;
  if (lu_.rows() == q_.size()) {
    q = q_ - lu_.solve(r);
  } else {  // no factorisation yet: make one at the equilibrium
    Eigen::VectorXd r0;
    Eigen::MatrixXd jac;
    Evaluate(q_, p_kpa, &r0, &jac);
    q = q_ - jac.partialPivLu().solve(r);
  }
  Eigen::VectorXd r_check;
  if (!q.allFinite() || !Evaluate(q, p_kpa, &r_check, nullptr)) {
    throw RuntimeError("simulated rig: no equilibrium near the last one");
  }
  return Shape(q).marker_mm;
}

// Yeoh fibre law (uniaxial, incompressible; hw/README.md eqs. R3-R5): nominal
// stress, MPa, and its derivative with respect to the stretch lambda.
//   S = 2 (l - l^-2) W1,  W1 = C1 + 2 C2 x + 3 C3 x^2,  x = I1 - 3 = l^2 + 2/l - 3.
bool RodModel::Section(double nu, double kx, double ky, Vector3d* f, Matrix3d* d) const {
  const double c1 = config_.material.yeoh_c1_mpa, c2 = config_.material.yeoh_c2_mpa,
               c3 = config_.material.yeoh_c3_mpa;
  double n = 0, mx = 0, my = 0, d00 = 0, d01 = 0, d02 = 0, d11 = 0, d12 = 0, d22 = 0;
  for (std::size_t p = 0; p < fibres_.size(); ++p) {
    const Fibre& fb = fibres_[p];
    // Fibre stretch of an unshearable rod: nu + (kappa x rho) . e3.
    const double lam = nu + kx * fb.y_mm - ky * fb.x_mm;
    if (!(lam > 0.2)) return false;
    const double il = 1.0 / lam, il2 = il * il;
    const double x = lam * lam + 2.0 * il - 3.0;
    const double w1 = c1 + 2.0 * c2 * x + 3.0 * c3 * x * x;
    const double dw1 = 2.0 * c2 + 6.0 * c3 * x;
    const double g = lam - il2;
    const double a = fb.area_mm2 * fibre_scale_[p];
    const double as = a * 2.0 * g * w1;
    const double ads = a * (2.0 * (1.0 + 2.0 * il2 * il) * w1 + 4.0 * g * g * dw1);
    // Resultants N = int S, Mx = int y S, My = -int x S; d lambda/d(nu, kx, ky) = (1, y, -x).
    n += as;
    mx += as * fb.y_mm;
    my -= as * fb.x_mm;
    d00 += ads;
    d01 += ads * fb.y_mm;
    d02 -= ads * fb.x_mm;
    d11 += ads * fb.y_mm * fb.y_mm;
    d12 -= ads * fb.x_mm * fb.y_mm;
    d22 += ads * fb.x_mm * fb.x_mm;
  }
  *f << n, mx, my;
  *d << d00, d01, d02, d01, d11, d12, d02, d12, d22;
  return true;
}

void RodModel::Forward(const Eigen::VectorXd& q, Kinematics* k) const {
  const int n = n_;
  k->frame.resize(n + 1);
  k->joint_frame.resize(n);
  k->start.resize(n + 2);
  k->moment_lever.resize(n);
  k->axial_weight.resize(n + 1);
  k->frame[0].setIdentity();
  for (int l = 0; l < n; ++l) {
    const Vector3d phi = h_mm_ * q.segment<3>(3 * l);
    k->joint_frame[l] = k->frame[l] * Exp(0.5 * phi);
    k->frame[l + 1] = k->frame[l] * Exp(phi);
  }
  k->start[0].setZero();
  std::vector<Vector3d> mid(n + 1);
  for (int j = 0; j <= n; ++j) {
    const Vector3d step = seg_len_mm_[j] * q[3 * n + j] * k->frame[j].col(2);
    mid[j] = k->start[j] + 0.5 * step;
    k->start[j + 1] = k->start[j] + step;
  }
  const Vector3d cap_axis = k->frame[n].col(2);
  const double cap = config_.geometry.cap_length_mm;
  k->marker = k->start[n + 1] + cap * cap_axis;
  // Distal sums from the tip: total weight and weighted position.
  double w_sum = cap_weight_n_;
  Vector3d wc_sum = cap_weight_n_ * (k->start[n + 1] + 0.5 * cap * cap_axis);
  for (int j = n; j >= 0; --j) {
    k->axial_weight[j] = w_sum + 0.5 * seg_weight_n_[j];
    w_sum += seg_weight_n_[j];
    wc_sum += seg_weight_n_[j] * mid[j];
    // Joint j-1 sits at the start of segment j.
    if (j >= 1) k->moment_lever[j - 1] = wc_sum - w_sum * k->start[j];
  }
}

// Equilibrium of the part distal to each section (dead loads: gravity on the
// segments and the cap) against the material's resultants, with the chambers'
// pressure carried by the fluid (the silicone carries the external load plus
// each chamber's thrust P_i A_i at its offset rho_i; hw/README.md, eqs. R1-R2):
//   joint l:   Qm_l^T (A_l x e_z) + sum_i P_i A_i (rho_i x e3) - M(nu_l, kappa_l) = 0
//   segment j: W_j (Q_j e3 . e_z) + sum_i P_i A_i - N(nu_j, kappa_j) = 0
bool RodModel::Evaluate(const Eigen::VectorXd& q, const Vec3& p_kpa, Eigen::VectorXd* residual,
                        Eigen::MatrixXd* jacobian) const {
  const int n = n_;
  const int m_unknowns = num_unknowns();
  Kinematics k;
  Forward(q, &k);
  const Vec3 p_mpa = 1e-3 * p_kpa;
  Vector3d tau_p = Vector3d::Zero();
  double axial_p = 0.0;
  for (int i = 0; i < 3; ++i) {
    tau_p += p_mpa[i] * chamber_moment_arm_[i];
    axial_p += p_mpa[i] * chamber_area_[i];
  }
  residual->resize(m_unknowns);
  if (jacobian != nullptr) jacobian->setZero(m_unknowns, m_unknowns);
  const Matrix3d ez_hat = Hat(kEz);

  // Section resultants at the joints (mean stretch of the two segments) and at
  // the segments (mean curvature of the adjacent joints).
  std::vector<Vector3d> jf(n), sf(n + 1);
  std::vector<Matrix3d> jd(n), sd(n + 1);
  for (int l = 0; l < n; ++l) {
    const double nu = 0.5 * (q[3 * n + l] + q[3 * n + l + 1]);
    if (!Section(nu, q[3 * l], q[3 * l + 1], &jf[l], &jd[l])) return false;
  }
  for (int j = 0; j <= n; ++j) {
    const int lo = std::max(j - 1, 0), hi = std::min(j, n - 1);
    const double kx = 0.5 * (q[3 * lo] + q[3 * hi]), ky = 0.5 * (q[3 * lo + 1] + q[3 * hi + 1]);
    if (!Section(q[3 * n + j], kx, ky, &sf[j], &sd[j])) return false;
  }

  for (int l = 0; l < n; ++l) {
    const Vector3d moment = k.moment_lever[l].cross(kEz);
    const Vector3d m_mat(jf[l][1], jf[l][2], torsion_gj_ * q[3 * l + 2]);
    residual->segment<3>(3 * l) = k.joint_frame[l].transpose() * moment + tau_p - m_mat;
  }
  for (int j = 0; j <= n; ++j) {
    (*residual)[3 * n + j] = k.axial_weight[j] * k.frame[j](2, 2) + axial_p - sf[j][0];
  }
  if (jacobian == nullptr) return true;
  Eigen::MatrixXd& jac = *jacobian;

  // Y_m: spatial rotation of everything distal to joint m per unit d kappa_m.
  std::vector<Matrix3d> y(n), b(n);
  for (int m = 0; m < n; ++m) {
    const Vector3d phi = h_mm_ * q.segment<3>(3 * m);
    y[m] = h_mm_ * k.frame[m + 1] * RightJacobian(phi);
    b[m] = ez_hat * Hat(k.moment_lever[m]) * y[m];  // rotation about joint m
  }
  for (int l = 0; l < n; ++l) {
    const Matrix3d qt = k.joint_frame[l].transpose();
    const Matrix3d d_prox = qt * Hat(k.moment_lever[l]) * ez_hat;  // gravity turns in the body
    for (int m = 0; m < l; ++m) jac.block<3, 3>(3 * l, 3 * m) = d_prox * y[m];
    for (int m = l; m < n; ++m) jac.block<3, 3>(3 * l, 3 * m) = qt * b[m];
    // The joint's own mid frame turns by half the joint's rotation.
    const Vector3d phi = h_mm_ * q.segment<3>(3 * l);
    const Vector3d local_moment = qt * k.moment_lever[l].cross(kEz);
    jac.block<3, 3>(3 * l, 3 * l) += Hat(local_moment) * (0.5 * h_mm_) * RightJacobian(0.5 * phi);
    // Material: d(Mx, My)/d(kx, ky) and torsion.
    jac.block<2, 2>(3 * l, 3 * l) -= jd[l].block<2, 2>(1, 1);
    jac(3 * l + 2, 3 * l + 2) -= torsion_gj_;
    for (int s = l; s <= l + 1; ++s) jac.block<2, 1>(3 * l, 3 * n + s) -= 0.5 * jd[l].block<2, 1>(1, 0);
    // Stretching a distal segment moves the distal weights along its axis.
    for (int j = l + 1; j <= n; ++j) {
      const Vector3d t = (k.axial_weight[j] * seg_len_mm_[j]) * k.frame[j].col(2);
      jac.block<3, 1>(3 * l, 3 * n + j) += qt * t.cross(kEz);
    }
  }
  for (int j = 0; j <= n; ++j) {
    const int row = 3 * n + j;
    const Eigen::RowVector3d u = k.axial_weight[j] * k.frame[j].col(2).transpose() * ez_hat;
    for (int m = 0; m < j; ++m) jac.block<1, 3>(row, 3 * m) += u * y[m];
    jac(row, 3 * n + j) -= sd[j](0, 0);
    const int lo = std::max(j - 1, 0), hi = std::min(j, n - 1);
    for (int m : {lo, hi}) jac.block<1, 2>(row, 3 * m) -= 0.5 * sd[j].block<1, 2>(0, 1);
  }
  return true;
}

bool RodModel::Converged(const Eigen::VectorXd& r) const {
  const int n = n_;
  return r.head(3 * n).cwiseAbs().maxCoeff() < config_.solver.moment_tol_nmm &&
         r.tail(n + 1).cwiseAbs().maxCoeff() < config_.solver.force_tol_n;
}

double RodModel::Merit(const Eigen::VectorXd& r) const {
  const double force_scale = config_.solver.moment_tol_nmm / config_.solver.force_tol_n;
  return r.head(3 * n_).squaredNorm() + force_scale * force_scale * r.tail(n_ + 1).squaredNorm();
}

// Damped Newton: full steps when they reduce the merit, else backtracking.
// With `chord_first`, the first step reuses the factorisation in `lu` (the
// Jacobian does not depend on the pressures, and the warm start is the point
// it was last factorised near), which saves one Jacobian and one LU per solve;
// if that step does not reduce the merit, a fresh Newton step is taken.
// On return `lu` holds the last factorisation.
bool RodModel::Newton(const Vec3& p_kpa, Eigen::VectorXd* q, int* iterations,
                      Eigen::PartialPivLU<Eigen::MatrixXd>* lu, bool chord_first) const {
  Eigen::VectorXd r, r_trial, q_trial, step;
  Eigen::MatrixXd jac, jac_trial;
  // No factorisation yet (e.g. the rest state needed no step): no chord step.
  bool have_jac = !(chord_first && lu->rows() == q->size());
  if (!Evaluate(*q, p_kpa, &r, have_jac ? &jac : nullptr)) return false;
  double merit = Merit(r);
  for (int it = 0; it <= config_.solver.max_iterations; ++it) {
    if (!r.allFinite()) return false;
    if (Converged(r)) {
      *iterations = it;
      return true;
    }
    if (it == config_.solver.max_iterations) break;
    if (!have_jac) {
      have_jac = true;
      step = lu->solve(-r);
      q_trial = *q + step;
      if (step.allFinite() && Evaluate(q_trial, p_kpa, &r_trial, &jac_trial) &&
          r_trial.allFinite() && Merit(r_trial) < (1.0 - 1e-4) * merit) {
        merit = Merit(r_trial);
        q->swap(q_trial);
        r.swap(r_trial);
        jac.swap(jac_trial);
        continue;
      }
      if (!Evaluate(*q, p_kpa, &r, &jac)) return false;
    }
    lu->compute(jac);
    step = lu->solve(-r);
    if (!step.allFinite()) return false;
    // Trial points are evaluated with their Jacobian, so an accepted full
    // step (the usual case) costs one evaluation.
    double t = 1.0;
    bool accepted = false;
    for (int k = 0; k < 12; ++k, t *= 0.5) {
      q_trial = *q + t * step;
      if (Evaluate(q_trial, p_kpa, &r_trial, &jac_trial) && r_trial.allFinite()) {
        const double m = Merit(r_trial);
        if (m < (1.0 - 1e-4 * t) * merit || Converged(r_trial)) {
          accepted = true;
          merit = m;
          break;
        }
      }
    }
    if (!accepted) return false;
    q->swap(q_trial);
    r.swap(r_trial);
    jac.swap(jac_trial);
  }
  return false;
}

const RodSolution& RodModel::Solve(const Vec3& p_kpa) {
  if (!p_kpa.allFinite()) throw InputError("simulated rig: pressures are not finite");
  Eigen::VectorXd q = q_;
  int iterations = 0;
  bool ok = Newton(p_kpa, &q, &iterations, &lu_, true);
  // Fallback: continuation from the last equilibrium in ever smaller steps.
  for (int steps = 2; !ok && steps <= 64; steps *= 2) {
    q = q_;
    ok = true;
    int total = 0;
    for (int s = 1; s <= steps && ok; ++s) {
      const Vec3 p = last_p_kpa_ + (p_kpa - last_p_kpa_) * (static_cast<double>(s) / steps);
      int it = 0;
      ok = Newton(p, &q, &it, &lu_, false);
      total += it;
    }
    iterations = total;
  }
  if (!ok) {
    throw RuntimeError("simulated rig: no equilibrium found at (" + FormatDouble(p_kpa[0]) +
                       ", " + FormatDouble(p_kpa[1]) + ", " + FormatDouble(p_kpa[2]) + ") kPa");
  }
  q_ = q;
  last_p_kpa_ = p_kpa;
  solution_ = Shape(q_);
  solution_.iterations = iterations;
  Eigen::VectorXd r;
  Evaluate(q_, p_kpa, &r, nullptr);
  solution_.max_moment_residual_nmm = r.head(3 * n_).cwiseAbs().maxCoeff();
  solution_.max_force_residual_n = r.tail(n_ + 1).cwiseAbs().maxCoeff();
  return solution_;
}

RodSolution RodModel::Shape(const Eigen::VectorXd& q) const {
  Kinematics k;
  Forward(q, &k);
  RodSolution s;
  s.marker_mm = k.marker;
  s.body_tip_mm = k.start[n_ + 1];
  s.tip_frame = k.frame[n_];
  return s;
}

std::vector<Vec3> RodModel::Centreline(const Eigen::VectorXd& q) const {
  Kinematics k;
  Forward(q, &k);
  return {k.start.begin(), k.start.end()};
}

std::vector<double> RodModel::BendingCurvatures(const Eigen::VectorXd& q) const {
  std::vector<double> out(n_);
  for (int l = 0; l < n_; ++l) out[l] = std::hypot(q[3 * l], q[3 * l + 1]);
  return out;
}

std::vector<double> RodModel::JointArcLengths() const {
  std::vector<double> out(n_);
  for (int l = 0; l < n_; ++l) out[l] = (l + 0.5) * h_mm_;
  return out;
}

}  // namespace softik
