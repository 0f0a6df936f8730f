// The real rig's two cameras: their models (intrinsics, distortion, pose in
// DATA.md's frame), the marker's colour thresholds, the cameras.yml file
// (written and read with cv::FileStorage), and checkerboard calibration
// behind `softik cameras calibrate`. No OpenCV type appears here.
//
//   CameraSetup setup = ReadCameras("cameras.yml");
//   Eigen::Vector2d px = ProjectPoint(setup.cameras[0], Vec3(0, 0, 210));
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/types.h"

namespace softik {

using Mat34 = Eigen::Matrix<double, 3, 4>;

struct CameraModel {
  // Where frames come from: a device index ("0"), a video file, or an image
  // sequence pattern ("frames/a_%04d.png"), as cv::VideoCapture opens them.
  std::string source;
  int width_px = 0;
  int height_px = 0;
  Mat3 camera_matrix = Mat3::Identity();  // K, px
  std::vector<double> distortion;         // OpenCV order k1 k2 p1 p2 [k3]; empty: none
  Mat3 rotation = Mat3::Identity();       // x_camera = rotation * x_rig + translation
  Vec3 translation_mm = Vec3::Zero();

  // K [R | t]: rig mm -> undistorted pixels (homogeneous).
  Mat34 Projection() const;
  // The camera's optical centre in the rig frame, mm.
  Vec3 CentreMm() const;
  bool IsValid(std::string* error) const;
};

// The coloured tape on the tip, found by HSV thresholds (OpenCV's ranges:
// hue 0..179, saturation and value 0..255) and contour moments.
struct MarkerOptions {
  int hue_min = 35;   // hue_min > hue_max wraps through 0 (for red tape)
  int hue_max = 85;   // default: green tape
  int sat_min = 80;
  int sat_max = 255;
  int val_min = 60;
  int val_max = 255;
  double min_area_px = 12.0;      // smaller blobs are noise
  double second_blob_ratio = 0.2; // a second blob this large (vs the largest): doubled
  double min_fill = 0.75;         // blob area / enclosing circle area; below: occluded
  int border_margin_px = 2;       // a blob this near the image edge: occluded (cut off)
  bool IsValid(std::string* error) const;
};

struct CameraSetup {
  std::array<CameraModel, 2> cameras;  // "a" and "b"
  MarkerOptions marker;
  double max_reprojection_px = 3.0;    // stereo consistency of a triangulated point
  int frames_per_measurement = 3;      // live frames averaged per MeasureTip
  double length_at_rest_mm = 0.0;      // measured at calibration; 0: unknown
  bool IsValid(std::string* error) const;
};

// Reads cameras.yml; throws an input Error naming the file and the key at fault.
CameraSetup ReadCameras(const std::string& path);
// Writes cameras.yml atomically.
void WriteCameras(const std::string& path, const CameraSetup& setup);
// Projects a rig point (mm) to pixels, distortion included.
Eigen::Vector2d ProjectPoint(const CameraModel& camera, const Vec3& point_mm);
// The rig point (mm) seen at pixel `px_a` by camera a and `px_b` by camera b
// (raw pixels: distortion is removed first), by cv::triangulatePoints; the
// larger of the two reprojection errors (px) in *reprojection_px. Returns
// false when the rays are degenerate (the point is behind a camera).
bool Triangulate(const CameraSetup& setup, const Eigen::Vector2d& px_a,
                 const Eigen::Vector2d& px_b, Vec3* point_mm, double* reprojection_px);

// A planar checkerboard: `cols` x `rows` inner corners, `square_mm` apart.
// In the reference views the board's pose in the rig frame is given: its
// first inner corner at `origin_mm`, corners along a row running along
// `x_axis`, along a column along `y_axis` (both in the rig frame).
struct CameraCalibrationOptions {
  int cols = 9;
  int rows = 6;
  double square_mm = 20.0;
  Vec3 origin_mm = Vec3::Zero();
  Vec3 x_axis = Vec3::UnitX();
  Vec3 y_axis = Vec3::UnitY();
  bool reverse_a = false;  // camera a's reference corners come out reversed (see README)
  bool IsValid(std::string* error) const;
};

struct CameraCalibrationViews {
  std::array<std::vector<std::string>, 2> images;  // per camera: views for the intrinsics
  std::array<std::string, 2> reference;            // per camera: the board at its known pose
  std::array<std::string, 2> sources;              // stored as CameraModel::source
};

struct CameraCalibrationSummary {
  std::array<int, 2> views_used{0, 0};
  std::array<double, 2> rms_px{0, 0};            // intrinsic calibration
  std::array<double, 2> reference_rms_px{0, 0};  // reprojection of the reference corners
  double stereo_rms_mm = 0.0;                    // reference corners triangulated vs known
  std::array<Vec3, 2> centres_mm{Vec3::Zero(), Vec3::Zero()};
  std::string BriefReport() const;
};

// Calibrates both cameras and their poses in the rig frame. Throws an input
// Error naming the image when a file cannot be read or has no board, or when
// fewer than 3 views per camera show it.
CameraSetup CalibrateCameras(const CameraCalibrationViews& views, const CameraCalibrationOptions& options,
                             CameraCalibrationSummary* summary);

}  // namespace softik
