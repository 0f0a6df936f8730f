// OpenCV forms of a camera model's matrices, for hw/'s camera code
// (cameras.cc, camera_calibration.cc). Private to hw/ and not installed:
// OpenCV stays out of hw/cameras.h.
#pragma once

#include <opencv2/core.hpp>

#include "core/types.h"
#include "hw/cameras.h"

namespace softik::camera_internal {

cv::Mat ToCv(const Mat3& m);
// The distortion coefficients as one row; five zeros when there are none.
cv::Mat DistortionMat(const CameraModel& c);

}  // namespace softik::camera_internal
