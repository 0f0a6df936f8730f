// The stereo tracker of the real rig: finds the coloured marker in a frame
// from each camera (HSV thresholds, contour moments) and triangulates it into
// DATA.md's frame. A missing, occluded or doubled marker, or two views that
// disagree, give a status and no point: never a wrong one.
//
//   StereoTracker tracker(ReadCameras("cameras.yml"));
//   TrackResult r = tracker.Track(ReadImageBgr("a.png"), ReadImageBgr("b.png"));
//   if (r.status == TrackStatus::kOk) use(r.tip_mm);
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hw/cameras.h"
#include "hw/tip_sensor.h"

namespace softik {

// A frame: 8-bit BGR, row-major, 3 bytes a pixel (OpenCV's layout).
struct ImageBgr {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;
};
// Reads an image file; throws an input Error naming it.
ImageBgr ReadImageBgr(const std::string& path);

enum class TrackStatus {
  kOk,
  kMissing,       // no blob within the thresholds
  kOccluded,      // one blob, but cut off (ragged, or at the image edge)
  kDoubled,       // more than one blob of similar size
  kInconsistent,  // the two views do not meet in one point
  kNoFrame,       // an empty frame or one of the wrong size
};
std::string_view ToString(TrackStatus status);

struct MarkerDetection {
  TrackStatus status = TrackStatus::kMissing;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // valid when kOk
  double area_px = 0.0;                                  // of the largest blob
  int blobs = 0;                                         // above min_area_px
};
MarkerDetection DetectMarker(const ImageBgr& image, const MarkerOptions& options);

struct TrackResult {
  TrackStatus status = TrackStatus::kMissing;
  Vec3 tip_mm = Vec3::Zero();  // valid when kOk
  std::array<MarkerDetection, 2> views;
  double reprojection_px = 0.0;
  std::string message;  // "camera b: marker occluded", for errors
};

class StereoTracker {
 public:
  // Throws an input Error for an invalid setup.
  explicit StereoTracker(CameraSetup setup);
  TrackResult Track(const ImageBgr& a, const ImageBgr& b) const;
  const CameraSetup& setup() const { return setup_; }

 private:
  CameraSetup setup_;
};

// The live tip sensor of the real rig: both cameras' sources opened with
// cv::VideoCapture; each measurement averages frames_per_measurement
// tracked frames, skipping bad ones, and throws a runtime Error naming the
// status when too few frames track.
std::unique_ptr<TipSensor> OpenCameraTipSensor(const std::string& cameras_yml);

}  // namespace softik
