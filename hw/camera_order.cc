#include "hw/internal/camera_order.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace softik::camera_internal {
namespace {

double AngleDeg(const Mat3& r1, const Mat3& r2) {
  return Eigen::AngleAxisd(r1 * r2.transpose()).angle() * 180.0 / M_PI;
}

// Camera b's order in the reference pair fixed to `h`, each other pair's
// order is the one whose relative pose is nearer the reference's. True when
// all of them agree with it.
struct Hypothesis {
  std::vector<int> flip;
  bool all_agree = true;
  std::size_t disagreeing = 0;
  double worst = 0, worst_deg = 0, worst_mm = 0;
  std::string worst_name;
};

Hypothesis Assume(const std::vector<PairPoses>& pv, int h,
                  const CameraCalibrationOptions& options) {
  Hypothesis hy;
  hy.flip.assign(pv.size(), 0);
  hy.flip[0] = h;
  const Pose& anchor = pv[0].rel[static_cast<std::size_t>(h)];
  for (std::size_t k = 1; k < pv.size(); ++k) {
    double deg0, mm0, deg1, mm1;
    const double d0 = PoseOffset(pv[k].rel[0], anchor, options, &deg0, &mm0);
    const double d1 = PoseOffset(pv[k].rel[1], anchor, options, &deg1, &mm1);
    const int c = d1 < d0 ? 1 : 0;
    hy.flip[k] = c;
    const double d = std::min(d0, d1);
    if (d > 1) {
      hy.all_agree = false;
      ++hy.disagreeing;
    }
    if (d > hy.worst) {
      hy.worst = d;
      hy.worst_deg = c ? deg1 : deg0;
      hy.worst_mm = c ? mm1 : mm0;
      hy.worst_name = pv[k].name;
    }
  }
  return hy;
}

// No other pair, or boards at poses too alike to tell the orders apart: the
// colours alone decide.
std::vector<int> OrderByColours(const std::vector<PairPoses>& pv,
                                const std::array<Hypothesis, 2>& hyp,
                                const CameraCalibrationOptions& options) {
  const bool others = pv.size() > 1;
  if (pv[0].colour_flip < 0) {
    std::string colour_why =
        !options.use_square_colours ? "square colours are not used"
        : (options.cols + options.rows) % 2 == 0
            ? "a " + std::to_string(options.cols) + "x" + std::to_string(options.rows) +
                  " board looks the same turned 180 degrees (use one whose cols + rows is odd, "
                  "such as 9x6)"
            : "the squares' colours could not be read in the reference pair";
    throw InputError("cameras calibrate: camera b's corner order is ambiguous: " + colour_why +
                     (others ? ", and the pairs' relative poses fit both orders (hold the board "
                               "at more varied poses)"
                             : ", and there is no other stereo pair to compare the cameras' "
                               "relative pose with (give paired views)"));
  }
  std::vector<int> flip = others ? hyp[static_cast<std::size_t>(pv[0].colour_flip)].flip
                                 : std::vector<int>{pv[0].colour_flip};
  for (std::size_t k = 0; k < pv.size(); ++k) {
    if (pv[k].colour_flip >= 0 && pv[k].colour_flip != flip[k]) {
      throw InputError("cameras calibrate: camera b's corner order in the pair of " + pv[k].name +
                       ": the squares' colours disagree with the reference pair's");
    }
  }
  return flip;
}

}  // namespace

double PoseOffset(const Pose& x, const Pose& anchor, const CameraCalibrationOptions& options,
                  double* deg, double* mm) {
  *deg = AngleDeg(x.r, anchor.r);
  *mm = (x.t - anchor.t).norm();
  const double tol_mm = options.max_pair_translation_pct / 100.0 * anchor.t.norm();
  return std::max(*deg / options.max_pair_rotation_deg, *mm / std::max(tol_mm, 1e-9));
}

std::vector<int> OrderCameraB(const std::vector<PairPoses>& pv,
                              const CameraCalibrationOptions& options, std::string* order_by) {
  const bool others = pv.size() > 1;
  const std::array<Hypothesis, 2> hyp{Assume(pv, 0, options), Assume(pv, 1, options)};
  const bool any_colour =
      std::any_of(pv.begin(), pv.end(), [](const PairPoses& v) { return v.colour_flip >= 0; });
  if (others && hyp[0].all_agree != hyp[1].all_agree) {
    const Hypothesis& h = hyp[hyp[0].all_agree ? 0 : 1];
    for (std::size_t k = 0; k < pv.size(); ++k) {
      if (pv[k].colour_flip >= 0 && pv[k].colour_flip != h.flip[k]) {
        throw InputError("cameras calibrate: camera b's corner order in the pair of " + pv[k].name +
                         ": the squares' colours and the pairs' relative poses disagree (a board "
                         "with markings, glare, or pairs not taken together?)");
      }
    }
    *order_by = any_colour ? "square colours and paired poses" : "paired poses";
    return h.flip;
  }
  if (others && !hyp[0].all_agree && !hyp[1].all_agree) {
    const Hypothesis& h =
        hyp[pv[0].colour_flip >= 0 ? pv[0].colour_flip
                                   : (hyp[1].disagreeing < hyp[0].disagreeing ? 1 : 0)];
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.2f deg, %.1f mm", h.worst_deg, h.worst_mm);
    throw InputError(
        "cameras calibrate: the stereo pairs disagree on the cameras' relative pose (" +
        std::to_string(h.disagreeing) + " of " + std::to_string(pv.size() - 1) +
        " pairs; the pair of " + h.worst_name + " is off by " + buf +
        "): did a camera move, or are these not pairs taken together (then add --unpaired)?");
  }
  std::vector<int> flip = OrderByColours(pv, hyp, options);
  *order_by = "square colours";
  return flip;
}

}  // namespace softik::camera_internal
