// The simulated actuator's physics: a discretised quasi-static Kirchhoff rod
// (extensible, unshearable) hanging under gravity, loaded by three pressurised
// chambers, with a strain-stiffening Yeoh fibre law over the cross-section and
// a rigid tip cap. RodModel solves for equilibrium by damped Newton with an
// analytic Jacobian, warm-started from its previous equilibrium:
//
//   RodModel rod(config, MakeBuild(config));
//   const RodSolution& s = rod.Solve(Vec3(200, 0, 0));   // realised kPa
//   Vec3 marker = s.marker_mm;                            // DATA.md frame, mm
//
// Not thread-safe (it keeps the warm start); use one RodModel per thread.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "core/types.h"
#include "hw/rig_config.h"

namespace softik {

// One fabricated actuator: the nominal geometry of a RigConfig with its build
// asymmetry drawn from config.build.seed.
struct BuiltActuator {
  std::array<double, 3> angle_rad{};         // chamber angles, from +x towards +y
  std::array<double, 3> area_mm2{};          // pressure-bearing chamber areas
  std::array<double, 3> stiffness_factor{};  // silicone stiffness around each chamber
};
// Deterministic in config.build (same seed, same build); a symmetric build when
// every spread is zero.
BuiltActuator MakeBuild(const RigConfig& config);

// An equilibrium: the marker and the shape of the rod.
struct RodSolution {
  Vec3 marker_mm = Vec3::Zero();    // marker at the end of the tip cap
  Vec3 body_tip_mm = Vec3::Zero();  // end of the soft body (base of the cap)
  Mat3 tip_frame = Mat3::Identity();  // columns d1, d2, d3 of the cap
  int iterations = 0;               // Newton iterations of the last solve
  double max_moment_residual_nmm = 0.0;
  double max_force_residual_n = 0.0;
};

class RodModel {
 public:
  // Throws an input Error if `config` is invalid.
  RodModel(const RigConfig& config, const BuiltActuator& build);

  // Equilibrium under the realised chamber pressures `p_kpa` (gauge kPa),
  // from the previous equilibrium (the straight rod the first time). If the
  // direct Newton solve fails it walks there from the last equilibrium in
  // smaller pressure steps. Throws a runtime Error if that fails too.
  const RodSolution& Solve(const Vec3& p_kpa);
  // The marker under pressures `p_kpa` close to those of the last equilibrium
  // (e.g. PWM ripple of a few kPa), by one Newton step from it with the last
  // factorised Jacobian, without moving the warm start: first order in the
  // pressure change, within 0.002 mm of Solve for a ripple of 1.5 kPa and
  // 0.1 mm for 5 kPa in every chamber (tests/hw/rod_test.cc), far below the
  // camera noise. Throws a runtime Error if the step fails.
  Vec3 MarkerNear(const Vec3& p_kpa) const;
  // Forgets the warm start: the next Solve starts from the straight rod.
  void Reset();

  // Unknowns: curvatures kappa_l (1/mm, material frame) at the N joints, then
  // the stretches nu_j of the N+1 segments.
  int num_unknowns() const { return 4 * n_ + 1; }
  const Eigen::VectorXd& state() const { return q_; }
  // Straight, unstretched rod.
  Eigen::VectorXd StraightState() const;
  // Equilibrium residuals at `q` (joint moments N mm, then segment axial forces
  // N) and, if `jacobian` is not null, their analytic Jacobian. Returns false
  // when `q` is outside the material's domain (a fibre stretch <= 0.2).
  bool Evaluate(const Eigen::VectorXd& q, const Vec3& p_kpa, Eigen::VectorXd* residual,
                Eigen::MatrixXd* jacobian) const;
  // Marker, body tip and tip frame of configuration `q`.
  RodSolution Shape(const Eigen::VectorXd& q) const;
  // Centreline points from the base (0,0,0) to the body tip, mm.
  std::vector<Vec3> Centreline(const Eigen::VectorXd& q) const;
  // Bending curvature |(kappa_x, kappa_y)| at each joint of `q`, 1/mm, and
  // the arc length s (mm, reference) of each joint.
  std::vector<double> BendingCurvatures(const Eigen::VectorXd& q) const;
  std::vector<double> JointArcLengths() const;

  const RigConfig& config() const { return config_; }
  const BuiltActuator& build() const { return build_; }

 private:
  struct Fibre {
    double x_mm, y_mm, area_mm2;  // area < 0 for the chamber holes
  };
  struct Kinematics;
  void Forward(const Eigen::VectorXd& q, Kinematics* k) const;
  // Axial force N and bending moments (Mx, My) of a section with stretch nu
  // and curvature (kx, ky); `d` = d(N, Mx, My)/d(nu, kx, ky). False outside the domain.
  bool Section(double nu, double kx, double ky, Eigen::Vector3d* f, Eigen::Matrix3d* d) const;
  bool Newton(const Vec3& p_kpa, Eigen::VectorXd* q, int* iterations,
              Eigen::PartialPivLU<Eigen::MatrixXd>* lu, bool chord_first) const;
  bool Converged(const Eigen::VectorXd& r) const;
  double Merit(const Eigen::VectorXd& r) const;

  RigConfig config_;
  BuiltActuator build_;
  int n_;                 // joints; segments = n_ + 1
  double h_mm_;           // joint spacing
  std::vector<double> seg_len_mm_;   // reference segment lengths
  std::vector<double> seg_weight_n_;  // segment weights
  double cap_weight_n_;
  double torsion_gj_;     // N mm^2
  std::vector<Fibre> fibres_;
  std::vector<double> fibre_scale_;  // stiffness factor of each fibre
  Eigen::Vector3d chamber_moment_arm_[3];  // A_i (rho_i x e3), mm^3
  double chamber_area_[3];
  Eigen::VectorXd q_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  // last factorised Jacobian, near q_
  Vec3 last_p_kpa_ = Vec3::Zero();
  RodSolution solution_;
};

}  // namespace softik
