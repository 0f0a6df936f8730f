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
#include <optional>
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
  int hue_min = 35;  // hue_min > hue_max wraps through 0 (for red tape)
  int hue_max = 85;  // default: green tape
  int sat_min = 80;
  int sat_max = 255;
  int val_min = 60;
  int val_max = 255;
  double min_area_px = 12.0;       // smaller blobs are noise
  double second_blob_ratio = 0.2;  // a second blob this large (vs the largest): doubled
  double min_fill = 0.75;          // blob area / enclosing circle area; below: occluded
  int border_margin_px = 2;        // a blob this near the image edge: occluded (cut off)
  bool IsValid(std::string* error) const;
};

struct CameraSetup {
  std::array<CameraModel, 2> cameras;  // "a" and "b"
  MarkerOptions marker;
  double max_reprojection_px = 3.0;  // stereo consistency of a triangulated point
  int frames_per_measurement = 3;    // live frames averaged per MeasureTip
  double length_at_rest_mm = 0.0;    // measured at calibration; 0: unknown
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
bool Triangulate(const CameraSetup& setup, const Eigen::Vector2d& px_a, const Eigen::Vector2d& px_b,
                 Vec3* point_mm, double* reprojection_px);

// A planar checkerboard: `cols` x `rows` inner corners, `square_mm` apart.
// In the reference views the board's pose in the rig frame is given: its
// first inner corner at `origin_mm`, corners along a row running along
// `x_axis`, along a column along `y_axis` (both in the rig frame).
//
// OpenCV may list a view's corners from either end of the board (the two
// orders are a 180-degree turn of the grid, and both fit a view equally
// well). Camera b's order in each stereo pair is matched to camera a's by
// two independent means: the squares' colours (a board whose cols + rows is
// odd, such as 9x6, has a black square at one end and a white one at the
// other) and the agreement of the two cameras' relative pose across pairs.
// When they disagree, or neither decides, calibration is refused.
struct CameraCalibrationOptions {
  int cols = 9;
  int rows = 6;
  double square_mm = 20.0;
  Vec3 origin_mm = Vec3::Zero();
  Vec3 x_axis = Vec3::UnitX();
  Vec3 y_axis = Vec3::UnitY();
  bool reverse_a = false;          // camera a's reference corners come out reversed (see README)
  bool use_square_colours = true;  // false: order pairs by their relative poses alone
  // Limits beyond which calibration is refused (hw/README_real_rig.md):
  double max_stereo_rms_px = 1.0;            // stereo reprojection over all paired views
  double max_pair_rotation_deg = 2.0;        // one pair's relative rotation vs the stereo fit
  double max_pair_translation_pct = 10.0;    // one pair's relative translation, % of the baseline
  double max_board_error_mm = 2.0;           // held-out pair: row/column lengths vs the board's
  double max_centre_disagreement_mm = 10.0;  // camera b's centre: stereo fit vs its reference view
  bool IsValid(std::string* error) const;
};

struct CameraCalibrationViews {
  std::array<std::vector<std::string>, 2> images;  // per camera: views for the intrinsics
  std::array<std::string, 2> reference;            // per camera: the board at its known pose
  std::array<std::string, 2> sources;              // stored as CameraModel::source
  // Stereo pairs: the board seen by both cameras at the same time (camera a's
  // image, camera b's). Pairs whose board one camera misses are skipped. The
  // reference pair is always one of them.
  std::vector<std::array<std::string, 2>> pairs;
  // A pair kept out of the fit (and out of the intrinsics) whose corners are
  // triangulated to check the board's geometry. Empty: the last of `pairs`
  // when there are any.
  std::array<std::string, 2> held_out;
};

struct CameraCalibrationSummary {
  std::array<int, 2> views_used{0, 0};
  std::array<double, 2> rms_px{0, 0};            // intrinsic calibration
  std::array<double, 2> reference_rms_px{0, 0};  // reprojection of the reference corners
  double stereo_rms_mm = 0.0;                    // reference corners triangulated vs known
  std::array<Vec3, 2> centres_mm{Vec3::Zero(), Vec3::Zero()};
  int stereo_pairs = 0;                 // pairs in the stereo fit, the reference included
  int pairs_skipped = 0;                // pairs whose board one camera did not find
  double stereo_rms_px = 0.0;           // cv::stereoCalibrate's reprojection error over those pairs
  double baseline_mm = 0.0;             // distance between the camera centres
  double pair_rotation_deg = 0.0;       // the worst pair's relative rotation vs the fit
  double pair_translation_mm = 0.0;     // the worst pair's relative translation vs the fit
  double centre_disagreement_mm = 0.0;  // camera b's centre: fit vs its own reference view
  int reversed_b_pairs = 0;             // pairs whose camera b corners were reversed to match a
  std::string order_by;                 // what decided camera b's order: "colours and poses", ...
  bool held_out = false;                // a held-out pair was triangulated
  std::string held_out_name;            // its camera a image
  double board_row_mm = 0.0;            // nominal: (cols - 1) * square
  double board_col_mm = 0.0;            // nominal: (rows - 1) * square
  double held_out_row_mm = 0.0;         // mean triangulated row length
  double held_out_col_mm = 0.0;         // mean triangulated column length
  double held_out_error_mm = 0.0;       // worst |row or column length - nominal|
  double held_out_reprojection_px = 0.0;  // worst corner's stereo reprojection
  double limit_stereo_rms_px = 0.0;       // the options' limits the figures passed
  double limit_board_error_mm = 0.0;
  std::string BriefReport() const;
};

// One camera's view of the board: its inner corners (px) in the order
// OpenCV listed them, and which checker parity of the inner squares is dark
// in that order (+1: squares whose row + column is even; -1: odd; 0: not
// known, as on a board whose cols + rows is even).
struct BoardView {
  std::string image;
  std::vector<Eigen::Vector2d> corners;
  int dark = 0;
  void Reverse();  // listed from the other end: corners reversed, dark negated
};

// The boards found in a CameraCalibrationViews.
struct BoardViews {
  std::array<std::vector<BoardView>, 2> intrinsics;  // the images with a board
  std::array<int, 2> images_given{0, 0};
  std::array<std::array<int, 2>, 2> size_px{};        // width, height per camera
  std::array<std::optional<BoardView>, 2> reference;  // empty: no board found
  std::array<std::string, 2> reference_missing;       // then its image
  std::vector<std::array<BoardView, 2>> pairs;        // both cameras found the board
  int pairs_skipped = 0;
  std::optional<std::array<BoardView, 2>> held_out;
  std::array<std::string, 2> sources;
};

// Reads the images and finds the board in them (cv::findChessboardCorners,
// cornerSubPix, the squares' colours). Throws an input Error naming an image
// that cannot be read, or a held-out image without the board.
BoardViews FindBoards(const CameraCalibrationViews& views, const CameraCalibrationOptions& options);
// The calibration from boards found (CalibrateCameras' second half).
CameraSetup CalibrateBoards(const BoardViews& views, const CameraCalibrationOptions& options,
                            CameraCalibrationSummary* summary);

// Calibrates both cameras and their poses in the rig frame: each camera's
// intrinsics from its views, the cameras' relative pose by
// cv::stereoCalibrate over the paired views, camera a's pose from the
// reference view. Throws an input Error naming the image when a file cannot
// be read or has no board, when fewer than 3 views per camera show it, when
// camera b's corner order stays ambiguous, and when the checks (stereo
// reprojection, agreement of the pairs, camera b's reference view, the
// held-out board's geometry) exceed the options' limits.
CameraSetup CalibrateCameras(const CameraCalibrationViews& views,
                             const CameraCalibrationOptions& options,
                             CameraCalibrationSummary* summary);

}  // namespace softik
