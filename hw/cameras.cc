#include "hw/cameras.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "hw/internal/camera_cv.h"

namespace softik {
namespace {

// The most distortion coefficients a camera has (CameraModel::IsValid).
constexpr int kMaxDistortion = 8;

// OpenCV's FileStorage parsers loop forever on some malformed documents
// (fuzz_cameras found "%YAML:1.\n-----0\n----\nv"). A cameras file is one
// YAML document of text, as WriteCameras writes it: anything else (another
// format, control characters, a second document, an indented top level) is
// refused before OpenCV reads it.
void CheckCamerasText(const std::string& path, const std::string& text) {
  if (text.rfind("%YAML", 0) != 0) {
    throw FileError(path, 1, 1, "not a cameras file (a YAML document starting with %YAML:1.0)");
  }
  int line = 1, col = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      col = 1;
      continue;
    }
    if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) {
      throw FileError(path, line, col, "not a cameras file (a control character)");
    }
    if (col == 1 && (text.compare(i, 3, "---") == 0 || text.compare(i, 3, "...") == 0)) {
      // Only line 2 may be a document marker, and then exactly "---".
      const std::size_t end = std::min(text.find('\n', i), text.size());
      const bool start_marker =
          line == 2 && text.compare(i, 3, "---") == 0 &&
          text.find_first_not_of(" \t\r", i + 3) >= end;
      if (!start_marker) {
        throw FileError(path, line, 1, "a second YAML document: a cameras file holds one");
      }
    }
    ++col;
  }
  // The top level starts at column 1, as WriteCameras writes it: the parser
  // also loops forever on a document whose first key is indented and a later
  // line less so (fuzz_cameras found "%YAML:1.0\n   s:1\n1.\n-").
  std::size_t start = text.find('\n');
  for (int n = 2; start != std::string::npos && start + 1 < text.size(); ++n) {
    const std::size_t begin = start + 1;
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::size_t first = text.find_first_not_of(" \t\r", begin);
    const bool blank = first >= end || text[first] == '#';
    const bool marker = n == 2 && text.compare(begin, 3, "---") == 0;
    if (!blank && !marker) {
      if (first != begin) {
        throw FileError(path, n, 1, "not a cameras file (its top level must start at column 1)");
      }
      break;
    }
    start = end < text.size() ? end : std::string::npos;
  }
}

}  // namespace

namespace camera_internal {

cv::Mat ToCv(const Mat3& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat DistortionMat(const CameraModel& c) {
  if (c.distortion.empty()) return cv::Mat::zeros(1, 5, CV_64F);
  return cv::Mat(c.distortion, true).reshape(1, 1);
}

}  // namespace camera_internal

using camera_internal::DistortionMat;
using camera_internal::ToCv;

Mat34 CameraModel::Projection() const {
  Mat34 rt;
  rt.leftCols<3>() = rotation;
  rt.col(3) = translation_mm;
  return camera_matrix * rt;
}

Vec3 CameraModel::CentreMm() const { return -rotation.transpose() * translation_mm; }

bool CameraModel::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (width_px <= 0 || height_px <= 0) return fail("image size must be positive");
  if (!camera_matrix.allFinite() || !(camera_matrix(0, 0) > 0) || !(camera_matrix(1, 1) > 0)) {
    return fail("camera_matrix needs positive focal lengths");
  }
  const std::size_t nd = distortion.size();
  if (!(nd == 0 || nd == 4 || nd == 5 || nd == 8))
    return fail("distortion needs 0, 4, 5 or 8 values");
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion must be finite");
  }
  if (!rotation.allFinite() ||
      (rotation * rotation.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rotation.determinant() < 0) {
    return fail("rotation must be a rotation matrix");
  }
  if (!translation_mm.allFinite()) return fail("translation_mm must be finite");
  return true;
}

bool MarkerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  auto in = [](int v, int hi) { return v >= 0 && v <= hi; };
  if (!in(hue_min, 179) || !in(hue_max, 179)) return fail("marker hue must be within 0..179");
  if (!in(sat_min, 255) || !in(sat_max, 255) || sat_min > sat_max) {
    return fail("marker saturation needs 0 <= min <= max <= 255");
  }
  if (!in(val_min, 255) || !in(val_max, 255) || val_min > val_max) {
    return fail("marker value needs 0 <= min <= max <= 255");
  }
  if (!(min_area_px >= 1)) return fail("marker min_area_px must be >= 1");
  if (!(second_blob_ratio > 0 && second_blob_ratio <= 1)) {
    return fail("marker second_blob_ratio must be within (0, 1]");
  }
  if (!(min_fill > 0 && min_fill < 1)) return fail("marker min_fill must be within (0, 1)");
  if (border_margin_px < 0) return fail("marker border_margin_px must be >= 0");
  return true;
}

bool CameraSetup::IsValid(std::string* error) const {
  for (int i = 0; i < 2; ++i) {
    std::string why;
    if (!cameras[static_cast<std::size_t>(i)].IsValid(&why)) {
      if (error) *error = std::string("camera_") + (i == 0 ? "a" : "b") + ": " + why;
      return false;
    }
  }
  if (!marker.IsValid(error)) return false;
  if (!(max_reprojection_px > 0)) {
    if (error) *error = "max_reprojection_px must be > 0";
    return false;
  }
  if (frames_per_measurement < 1 || frames_per_measurement > 100) {
    if (error) *error = "frames_per_measurement must be within 1..100";
    return false;
  }
  if (!(length_at_rest_mm >= 0) || !std::isfinite(length_at_rest_mm)) {
    if (error) *error = "length_at_rest_mm must be >= 0";
    return false;
  }
  return true;
}

void WriteCameras(const std::string& path, const CameraSetup& setup) {
  std::string why;
  if (!setup.IsValid(&why)) throw RuntimeError(path + ": refusing to write cameras: " + why);
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "version" << 1;
  for (int i = 0; i < 2; ++i) {
    const CameraModel& c = setup.cameras[static_cast<std::size_t>(i)];
    fs << (i == 0 ? "camera_a" : "camera_b") << "{";
    // write(), not <<: a string that << is given and that starts with '[' or
    // '{' opens a sequence or a map instead of being written as text.
    fs.write("source", c.source);
    fs << "width" << c.width_px << "height" << c.height_px;
    fs << "camera_matrix" << ToCv(c.camera_matrix);
    fs << "distortion" << DistortionMat(c);
    fs << "rotation" << ToCv(c.rotation);
    cv::Mat t;
    cv::eigen2cv(c.translation_mm, t);
    fs << "translation_mm" << t;
    fs << "}";
  }
  const MarkerOptions& m = setup.marker;
  fs << "marker"
     << "{"
     << "hue_min" << m.hue_min << "hue_max" << m.hue_max << "sat_min" << m.sat_min << "sat_max"
     << m.sat_max << "val_min" << m.val_min << "val_max" << m.val_max << "min_area_px"
     << m.min_area_px << "second_blob_ratio" << m.second_blob_ratio << "min_fill" << m.min_fill
     << "border_margin_px" << m.border_margin_px << "}";
  fs << "max_reprojection_px" << setup.max_reprojection_px;
  fs << "frames_per_measurement" << setup.frames_per_measurement;
  fs << "length_at_rest_mm" << setup.length_at_rest_mm;
  WriteFileAtomic(path, fs.releaseAndGetString());
}

CameraSetup ReadCameras(const std::string& path) {
  const std::string text = ReadFileOrThrow(path);
  CheckCamerasText(path, text);
  CameraSetup setup;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) throw FileError(path, 0, 0, "not a cameras file (YAML/FileStorage)");
    auto need = [&](const cv::FileNode& parent, const char* key) {
      cv::FileNode n = parent[key];
      if (n.empty()) throw FileError(path, 0, 0, std::string("missing key '") + key + "'");
      return n;
    };
    // OpenCV allocates a matrix's declared size before it reads the data, so
    // a few bytes could ask for gigabytes ("rows: x" reads as INT_MAX): the
    // size, read as OpenCV reads it, is checked first.
    auto declared_elements = [](const cv::FileNode& n) {
      if (!n.isMap()) return 0.0;
      const cv::FileNode sizes = n["sizes"];
      if (sizes.empty()) {
        return static_cast<double>(static_cast<int>(n["rows"])) * static_cast<int>(n["cols"]);
      }
      double count = 1;
      if (sizes.isSeq()) {
        for (const cv::FileNode& s : sizes) count *= static_cast<int>(s);
      } else {
        count = static_cast<int>(sizes);
      }
      return count;
    };
    auto read_mat = [&](const cv::FileNode& parent, const char* key, int max_elements,
                        const std::string& what) {
      const cv::FileNode n = need(parent, key);
      if (!(std::abs(declared_elements(n)) <= max_elements)) {
        throw FileError(path, 0, 0, std::string("'") + key + "' must be " + what);
      }
      cv::Mat m;
      n >> m;
      return m;
    };
    auto matrix = [&](const cv::FileNode& parent, const char* key, int rows, int cols) {
      cv::Mat m = read_mat(parent, key, rows * cols,
                           "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
      if (m.rows * m.cols != rows * cols || m.channels() != 1) {
        throw FileError(path, 0, 0,
                        std::string("'") + key + "' must be a " + std::to_string(rows) + "x" +
                            std::to_string(cols) + " matrix");
      }
      m.convertTo(m, CV_64F);
      return m.reshape(1, rows);
    };
    for (int i = 0; i < 2; ++i) {
      CameraModel& c = setup.cameras[static_cast<std::size_t>(i)];
      const cv::FileNode node = need(fs.root(), i == 0 ? "camera_a" : "camera_b");
      c.source = static_cast<std::string>(need(node, "source"));
      c.width_px = static_cast<int>(need(node, "width"));
      c.height_px = static_cast<int>(need(node, "height"));
      cv::cv2eigen(matrix(node, "camera_matrix", 3, 3), c.camera_matrix);
      cv::cv2eigen(matrix(node, "rotation", 3, 3), c.rotation);
      cv::cv2eigen(matrix(node, "translation_mm", 3, 1), c.translation_mm);
      cv::Mat d = read_mat(node, "distortion", kMaxDistortion,
                           "at most " + std::to_string(kMaxDistortion) + " coefficients");
      d.convertTo(d, CV_64F);
      c.distortion.assign(d.begin<double>(), d.end<double>());
    }
    const cv::FileNode m = fs["marker"];
    if (!m.empty()) {
      auto get_int = [&](const char* key, int* v) {
        if (!m[key].empty()) *v = static_cast<int>(m[key]);
      };
      auto get_double = [&](const char* key, double* v) {
        if (!m[key].empty()) *v = static_cast<double>(m[key]);
      };
      get_int("hue_min", &setup.marker.hue_min);
      get_int("hue_max", &setup.marker.hue_max);
      get_int("sat_min", &setup.marker.sat_min);
      get_int("sat_max", &setup.marker.sat_max);
      get_int("val_min", &setup.marker.val_min);
      get_int("val_max", &setup.marker.val_max);
      get_double("min_area_px", &setup.marker.min_area_px);
      get_double("second_blob_ratio", &setup.marker.second_blob_ratio);
      get_double("min_fill", &setup.marker.min_fill);
      get_int("border_margin_px", &setup.marker.border_margin_px);
    }
    if (!fs["max_reprojection_px"].empty()) {
      setup.max_reprojection_px = static_cast<double>(fs["max_reprojection_px"]);
    }
    if (!fs["frames_per_measurement"].empty()) {
      setup.frames_per_measurement = static_cast<int>(fs["frames_per_measurement"]);
    }
    if (!fs["length_at_rest_mm"].empty()) {
      setup.length_at_rest_mm = static_cast<double>(fs["length_at_rest_mm"]);
    }
  } catch (const cv::Exception& e) {
    throw FileError(path, 0, 0, "cannot parse the cameras file: " + std::string(e.err));
  } catch (const Error&) {
    throw;
  } catch (const std::exception&) {
    // OpenCV's YAML parser throws std::length_error and the like on some
    // malformed documents.
    throw FileError(path, 0, 0, "cannot parse the cameras file (malformed YAML)");
  }
  std::string why;
  if (!setup.IsValid(&why)) throw FileError(path, 0, 0, why);
  return setup;
}

Eigen::Vector2d ProjectPoint(const CameraModel& camera, const Vec3& point_mm) {
  std::vector<cv::Point3d> obj{cv::Point3d(point_mm[0], point_mm[1], point_mm[2])};
  cv::Mat rvec, tvec;
  cv::Rodrigues(ToCv(camera.rotation), rvec);
  cv::eigen2cv(camera.translation_mm, tvec);
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, ToCv(camera.camera_matrix), DistortionMat(camera), img);
  return Eigen::Vector2d(img[0].x, img[0].y);
}

bool Triangulate(const CameraSetup& setup, const Eigen::Vector2d& px_a, const Eigen::Vector2d& px_b,
                 Vec3* point_mm, double* reprojection_px) {
  std::array<cv::Mat, 2> undistorted;
  std::array<cv::Mat, 2> proj;
  const std::array<Eigen::Vector2d, 2> px{px_a, px_b};
  for (std::size_t i = 0; i < 2; ++i) {
    const CameraModel& c = setup.cameras[i];
    std::vector<cv::Point2d> in{cv::Point2d(px[i][0], px[i][1])}, out;
    const cv::Mat k = ToCv(c.camera_matrix);
    cv::undistortPoints(in, out, k, DistortionMat(c), cv::noArray(), k);
    undistorted[i] = (cv::Mat_<double>(2, 1) << out[0].x, out[0].y);
    cv::eigen2cv(c.Projection(), proj[i]);
  }
  cv::Mat x4;
  cv::triangulatePoints(proj[0], proj[1], undistorted[0], undistorted[1], x4);
  x4.convertTo(x4, CV_64F);
  const double w = x4.at<double>(3, 0);
  if (!(std::abs(w) > 1e-12)) return false;
  const Vec3 p(x4.at<double>(0, 0) / w, x4.at<double>(1, 0) / w, x4.at<double>(2, 0) / w);
  if (!p.allFinite()) return false;
  double worst = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const CameraModel& c = setup.cameras[i];
    if ((c.rotation * p + c.translation_mm)[2] <= 0) return false;  // behind the camera
    worst = std::max(worst, (ProjectPoint(c, p) - px[i]).norm());
  }
  *point_mm = p;
  if (reprojection_px) *reprojection_px = worst;
  return true;
}

bool CameraCalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (cols < 3 || rows < 3) return fail("the board needs at least 3x3 inner corners");
  if (cols == rows) return fail("use a board with different inner-corner counts (e.g. 9x6)");
  if (!(square_mm > 0) || !std::isfinite(square_mm)) return fail("square size must be > 0 mm");
  if (!origin_mm.allFinite() || !x_axis.allFinite() || !y_axis.allFinite()) {
    return fail("board pose must be finite");
  }
  if (x_axis.norm() < 1e-9 || y_axis.norm() < 1e-9 ||
      x_axis.normalized().cross(y_axis.normalized()).norm() < 0.5) {
    return fail("board axes must be non-zero and far from parallel");
  }
  for (double limit : {max_stereo_rms_px, max_pair_rotation_deg, max_pair_translation_pct,
                       max_board_error_mm, max_centre_disagreement_mm}) {
    if (!(limit > 0) || !std::isfinite(limit)) return fail("calibration limits must be > 0");
  }
  return true;
}

std::string CameraCalibrationSummary::BriefReport() const {
  std::string out;
  char buf[512];
  for (std::size_t i = 0; i < 2; ++i) {
    std::snprintf(
        buf, sizeof buf,
        "camera %s: %d views, rms %.3f px, reference %.3f px, centre (%.1f, %.1f, %.1f) mm\n",
        i == 0 ? "a" : "b", views_used[i], rms_px[i], reference_rms_px[i], centres_mm[i][0],
        centres_mm[i][1], centres_mm[i][2]);
    out += buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "stereo: %d pair%s (%d skipped), reprojection %.3f px (limit %.3f), baseline %.1f mm; "
      "pairs within %.2f deg and %.2f mm of the fit\n"
      "camera b's corner order by %s (%d of %d pairs reversed); its reference view places "
      "it %.2f mm from the fit\n"
      "reference corners triangulated: rms %.3f mm\n",
      stereo_pairs, stereo_pairs == 1 ? "" : "s", pairs_skipped, stereo_rms_px, limit_stereo_rms_px,
      baseline_mm, pair_rotation_deg, pair_translation_mm, order_by.c_str(), reversed_b_pairs,
      stereo_pairs, centre_disagreement_mm, stereo_rms_mm);
  out += buf;
  if (held_out) {
    std::snprintf(
        buf, sizeof buf,
        "held-out pair %s: rows %.2f mm (board %.2f), columns %.2f mm (board %.2f), worst "
        "%.2f mm (limit %.2f), reprojection %.2f px\n",
        held_out_name.c_str(), held_out_row_mm, board_row_mm, held_out_col_mm, board_col_mm,
        held_out_error_mm, limit_board_error_mm, held_out_reprojection_px);
  } else {
    std::snprintf(buf, sizeof buf,
                  "held-out pair: none (give paired views to check the board's geometry)\n");
  }
  out += buf;
  return out;
}

}  // namespace softik
