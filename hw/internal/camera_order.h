// Camera b's corner order in each stereo pair of a calibration
// (CameraCalibrationOptions, hw/cameras.h), from the pairs' relative poses
// and the squares' colours. Private to hw/ and not installed:
// camera_calibration.cc computes the poses, camera_order.cc decides.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/types.h"
#include "hw/cameras.h"

namespace softik::camera_internal {

// x_camera = r * x_board + t; between the cameras, x_b = r * x_a + t.
struct Pose {
  Mat3 r = Mat3::Identity();
  Vec3 t = Vec3::Zero();
};

// A stereo pair's two candidate relative poses (camera b's corners as found,
// and reversed).
struct PairPoses {
  std::string name;  // camera a's image
  std::array<Pose, 2> rel;
  int colour_flip = -1;  // 0 keep b's order, 1 reverse it, -1 the colours do not decide
};

// How far a relative pose is from another, in units of the options' limits
// (<= 1: agrees); the rotation (deg) and translation (mm) apart in *deg, *mm.
double PoseOffset(const Pose& x, const Pose& anchor, const CameraCalibrationOptions& options,
                  double* deg, double* mm);

// Camera b's order in each pair (the reference pair first): 1 where its
// corners are to be reversed to match camera a's. What decided it in
// *order_by. Throws an input Error when the colours and the poses disagree,
// or when neither decides.
std::vector<int> OrderCameraB(const std::vector<PairPoses>& pairs,
                              const CameraCalibrationOptions& options, std::string* order_by);

}  // namespace softik::camera_internal
