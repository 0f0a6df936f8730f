// Measures, on the default simulated rig, how far it departs from the
// assumptions of the paper's constant-curvature analytical model (eqs. 11-22),
// prints the figures hw/README.md quotes, and checks they stay in range.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "hw/collect.h"
#include "hw/rod.h"
#include "hw/sim_rig.h"

namespace softik {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

void Figure(const char* what, double value, const char* unit) {
  std::printf("[ figure   ] %-58s %10.4g %s\n", what, value, unit);
}

// Largest distance of the centreline from the circular arc that leaves the
// base along +z and ends at the body tip (the constant-curvature shape).
double MaxDistanceFromArc(const std::vector<Vec3>& line) {
  const Vec3 tip = line.back();
  const double r = std::hypot(tip.x(), tip.y());
  if (r < 1e-9) return 0.0;
  const Vec3 u(tip.x() / r, tip.y() / r, 0.0);  // bending direction
  // Arc in the (u, z) plane through the origin, tangent to z: centre at
  // (R, 0) with R = (r^2 + z^2) / (2 r).
  const double radius = (r * r + tip.z() * tip.z()) / (2.0 * r);
  double worst = 0.0;
  for (const Vec3& p : line) {
    const double a = p.dot(u), z = p.z();
    const double off_plane = (p - a * u - Vec3(0, 0, z)).norm();
    const double in_plane = std::abs(std::hypot(a - radius, z) - radius);
    worst = std::max(worst, std::hypot(in_plane, off_plane));
  }
  return worst;
}

TEST(ConstantCurvatureAssumptions, Magnitudes) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  const double rest_z = rod.Solve(Vec3::Zero()).body_tip_mm.z();
  Figure("rest: base to marker (gravity stretches the body)", rod.Solve(Vec3::Zero()).marker_mm.norm(), "mm");
  const RodSolution equal = rod.Solve(Vec3::Constant(200));
  const double elongation = 100.0 * (equal.body_tip_mm.z() - rest_z) / config.geometry.body_length_mm;
  Figure("equal 200 kPa: body elongation", elongation, "%");
  Figure("equal 200 kPa: lateral tip offset from the build asymmetry",
         std::hypot(equal.marker_mm.x(), equal.marker_mm.y()), "mm");
  EXPECT_GT(elongation, 10.0);
  EXPECT_LT(elongation, 15.0);

  // Strain stiffening: the best fit of eq. (19) with l0 = rest length to the
  // noise-free equal-pressure run, P = (l/l0 - (l0/l)^3) / k.
  double pf = 0, ff = 0;
  std::vector<std::pair<double, double>> curve;
  for (double p = 0; p <= 200; p += 20) {
    const double lam = rod.Solve(Vec3::Constant(p)).body_tip_mm.z() / rest_z;
    const double f = lam - std::pow(lam, -3.0);
    curve.push_back({p, f});
    pf += p * 1e-3 * f;
    ff += f * f;
  }
  const double inv_k = pf / ff;  // MPa per unit of f
  double ss = 0, worst = 0;
  for (const auto& [p, f] : curve) {
    const double res = p - 1e3 * f * inv_k;
    ss += res * res;
    worst = std::max(worst, std::abs(res));
  }
  Figure("eq. (19) fit to the elongation: k", 1.0 / inv_k, "1/MPa");
  Figure("eq. (19) fit to the elongation: RMS residual", std::sqrt(ss / curve.size()), "kPa");
  Figure("eq. (19) fit to the elongation: max residual", worst, "kPa");
  EXPECT_GT(worst, 2.0);  // the neo-Hookean-type law cannot follow a stiffening body

  // Single chamber at the limit: bending angle, gravity, non-constant curvature.
  rod.Reset();
  const RodSolution one = rod.Solve(Vec3(200, 0, 0));
  const double angle = std::acos(one.tip_frame(2, 2)) * kDeg;
  Figure("chamber 1 at 200 kPa: tip bending angle", angle, "deg");
  const std::vector<double> kappa = rod.BendingCurvatures(rod.state());
  Figure("chamber 1 at 200 kPa: curvature at tip / at base", kappa.back() / kappa.front(), "");
  const double arc_dev = MaxDistanceFromArc(rod.Centreline(rod.state()));
  Figure("chamber 1 at 200 kPa: centreline off the constant-curvature arc", arc_dev, "mm");
  const Vec3 m = one.marker_mm;
  const double theta_marker = 2.0 * std::atan2(std::hypot(m.x(), m.y()), m.z()) * kDeg;
  Figure("chamber 1 at 200 kPa: bending angle the CC model reads from the marker",
         theta_marker, "deg");
  const Vec3 b = one.body_tip_mm;
  const double theta_body = 2.0 * std::atan2(std::hypot(b.x(), b.y()), b.z()) * kDeg;
  Figure("chamber 1 at 200 kPa: CC angle from the body tip (no cap)", theta_body, "deg");
  EXPECT_GT(angle, 50.0);
  EXPECT_LT(angle, 80.0);
  EXPECT_GT(arc_dev, 1.0);

  // Coupling: the same pressure differences at a higher mean pressure bend
  // less (the stretched body is stiffer); eqs. (15)-(21) bend by differences.
  const double a_low = std::acos(rod.Solve(Vec3(100, 0, 0)).tip_frame(2, 2)) * kDeg;
  const double a_high = std::acos(rod.Solve(Vec3(200, 100, 100)).tip_frame(2, 2)) * kDeg;
  Figure("tip angle at (100,0,0)", a_low, "deg");
  Figure("tip angle at (200,100,100), the same differences", a_high, "deg");
  Figure("tip angle at (200,0,0) / twice that at (100,0,0)", angle / (2.0 * a_low), "");
  EXPECT_GT(a_low - a_high, 1.0);

  RigConfig weightless = config;
  weightless.material.gravity_m_s2 = 0.0;
  RodModel rod0(weightless, MakeBuild(weightless));
  const RodSolution one0 = rod0.Solve(Vec3(200, 0, 0));
  Figure("chamber 1 at 200 kPa without gravity: tip bending angle",
         std::acos(one0.tip_frame(2, 2)) * kDeg, "deg");
  Figure("chamber 1 at 200 kPa: marker moved by gravity", (one0.marker_mm - m).norm(), "mm");
  Figure("without gravity: centreline off the CC arc",
         MaxDistanceFromArc(rod0.Centreline(rod0.state())), "mm");

  // Over the paper's grid (noise-free): CC shape error and gravity's effect.
  std::vector<double> levels = {0, 40, 80, 120, 160, 200};
  double arc_mean = 0, arc_max = 0, asym_mean = 0;
  const RigConfig sym_config = config.Symmetric();
  RodModel sym(sym_config, MakeBuild(sym_config));
  const std::vector<Vec3> grid = SerpentineGrid(levels);
  for (const Vec3& p : grid) {
    rod.Solve(p);
    const double d = MaxDistanceFromArc(rod.Centreline(rod.state()));
    arc_mean += d / grid.size();
    arc_max = std::max(arc_max, d);
    asym_mean += (sym.Solve(p).marker_mm - rod.Shape(rod.state()).marker_mm).norm() / grid.size();
  }
  Figure("grid: centreline off the CC arc, mean", arc_mean, "mm");
  Figure("grid: centreline off the CC arc, max", arc_max, "mm");
  Figure("grid: marker moved by the build asymmetry, mean", asym_mean, "mm");
  EXPECT_GT(asym_mean, 0.5);

  // Hysteresis and noise on the rig itself.
  RigConfig quiet = config;
  quiet.pressure.ripple_kpa = 0;
  quiet.camera.noise_mm = 0;
  quiet.pressure.sensor_noise_kpa = 0;
  SimRig rig(quiet, SimRigOptions{});
  rig.SetPressures(Vec3(100, 0, 0));
  const Vec3 below = rig.MeasureTip();
  const double real_below = rig.realised_kpa()[0];
  rig.SetPressures(Vec3(200, 0, 0));
  rig.SetPressures(Vec3(100, 0, 0));
  const Vec3 above = rig.MeasureTip();
  Figure("hysteresis: realised pressure at 100 kPa, below vs above",
         rig.realised_kpa()[0] - real_below, "kPa");
  Figure("hysteresis: marker at (100,0,0) from below vs from above", (above - below).norm(), "mm");
  EXPECT_GT((above - below).norm(), 0.5);

  RigConfig ripple_only = quiet;
  ripple_only.pressure.ripple_kpa = config.pressure.ripple_kpa;
  SimRig rr(ripple_only, SimRigOptions{});
  rr.SetPressures(Vec3(120, 40, 80));
  const Vec3 settled = rr.settled().marker_mm;
  double ss_r = 0;
  for (int i = 0; i < 200; ++i) ss_r += (rr.MeasureTip() - settled).squaredNorm() / 200;
  Figure("PWM ripple alone: RMS marker scatter at (120,40,80)", std::sqrt(ss_r), "mm");
}

}  // namespace
}  // namespace softik
