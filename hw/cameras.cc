#include "hw/cameras.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "hw/image_io.h"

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

cv::Mat ToCv(const Mat3& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat DistortionMat(const CameraModel& c) {
  if (c.distortion.empty()) return cv::Mat::zeros(1, 5, CV_64F);
  return cv::Mat(c.distortion, true).reshape(1, 1);
}

}  // namespace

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

namespace {

cv::Mat ReadGray(const std::string& path, cv::Size* size) {
  // ReadFileOrThrow gives the one-line error for a missing file.
  const std::string bytes = ReadFileOrThrow(path);
  cv::Mat img = image_io::Decode(bytes, image_io::kGray);
  if (img.empty()) throw FileError(path, 0, 0, "not an image OpenCV can read");
  if (size->width == 0) {
    *size = img.size();
  } else if (img.size() != *size) {
    throw FileError(path, 0, 0, "image size differs from the camera's other images");
  }
  return img;
}

bool FindCorners(const cv::Mat& gray, const CameraCalibrationOptions& o,
                 std::vector<cv::Point2f>* c) {
  const cv::Size pattern(o.cols, o.rows);
  if (!cv::findChessboardCorners(gray, pattern, *c,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(gray, *c, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  return true;
}

// A board found in one image: its corners in OpenCV's order, and which of
// the two checker parities of the inner squares is dark (+1: the squares
// whose row + column is even; -1: odd; 0: undecided).
struct Detected {
  std::vector<cv::Point2f> corners;
  int dark = 0;
};

// Reads the inner squares' brightness at their centres. Listing the corners
// from the other end maps square (i, j) to (cols-2-i, rows-2-j), which swaps
// the parities when cols + rows is odd: `dark` then tells the two orders
// apart. Undecided when the board is symmetric (cols + rows even), its
// contrast is below 20 grey levels, or fewer than 90% of the squares agree.
int DarkParity(const cv::Mat& gray, const std::vector<cv::Point2f>& c, int cols, int rows) {
  if ((cols + rows) % 2 == 0) return 0;
  std::array<std::vector<double>, 2> values;  // even, odd
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < cols; ++i) {
      const cv::Point2f& p00 = c[static_cast<std::size_t>(j * cols + i)];
      const cv::Point2f& p10 = c[static_cast<std::size_t>(j * cols + i + 1)];
      const cv::Point2f& p01 = c[static_cast<std::size_t>((j + 1) * cols + i)];
      const cv::Point2f& p11 = c[static_cast<std::size_t>((j + 1) * cols + i + 1)];
      const cv::Point2f centre = (p00 + p10 + p01 + p11) * 0.25f;
      const double side = std::min(cv::norm(p10 - p00), cv::norm(p01 - p00));
      const int patch_px = std::max(1, static_cast<int>(0.35 * side));
      cv::Mat patch;
      cv::getRectSubPix(gray, cv::Size(patch_px, patch_px), centre, patch);
      values[static_cast<std::size_t>((i + j) % 2)].push_back(cv::mean(patch)[0]);
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  };
  const double even = mean(values[0]), odd = mean(values[1]);
  if (!(std::abs(even - odd) >= 20)) return 0;
  const double mid = 0.5 * (even + odd);
  const int dark = even < odd ? 1 : -1;
  std::size_t agree = 0;
  for (double v : values[0]) agree += (dark > 0) == (v < mid) ? 1 : 0;
  for (double v : values[1]) agree += (dark > 0) == (v > mid) ? 1 : 0;
  const std::size_t n = values[0].size() + values[1].size();
  return static_cast<double>(agree) >= 0.9 * static_cast<double>(n) ? dark : 0;
}

void Reverse(Detected* d) {
  std::reverse(d->corners.begin(), d->corners.end());
  d->dark = -d->dark;  // 0 stays 0; a symmetric board never decides
}

// x_camera = r * x_board + t.
struct Pose {
  Mat3 r = Mat3::Identity();
  Vec3 t = Vec3::Zero();
};

Pose SolvePose(const std::vector<cv::Point3f>& board, const std::vector<cv::Point2f>& corners,
               const CameraModel& cam) {
  cv::Mat rvec, tvec, r;
  cv::solvePnP(board, corners, ToCv(cam.camera_matrix), DistortionMat(cam), rvec, tvec);
  cv::Rodrigues(rvec, r);
  Pose p;
  cv::cv2eigen(r, p.r);
  cv::cv2eigen(tvec, p.t);
  return p;
}

// Camera b's pose relative to camera a's: x_b = r * x_a + t.
Pose Relative(const Pose& a, const Pose& b) {
  Pose rel;
  rel.r = b.r * a.r.transpose();
  rel.t = b.t - rel.r * a.t;
  return rel;
}

double AngleDeg(const Mat3& r1, const Mat3& r2) {
  return Eigen::AngleAxisd(r1 * r2.transpose()).angle() * 180.0 / M_PI;
}

// A stereo pair's boards and the two candidate relative poses (camera b's
// corners as found, and reversed).
struct PairView {
  std::string name;  // camera a's image
  Detected a, b;
  std::array<Pose, 2> rel;
  int colour_flip = -1;  // 0 keep b's order, 1 reverse it, -1 the colours do not decide
};

}  // namespace

void BoardView::Reverse() {
  std::reverse(corners.begin(), corners.end());
  dark = -dark;
}

BoardViews FindBoards(const CameraCalibrationViews& views,
                      const CameraCalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("cameras calibrate: " + why);
  BoardViews out;
  out.sources = views.sources;
  // The pairs of the fit and the held-out one.
  std::vector<std::array<std::string, 2>> pairs = views.pairs;
  std::array<std::string, 2> held = views.held_out;
  if (held[0].empty() != held[1].empty()) {
    throw InputError("cameras calibrate: the held-out pair needs an image from each camera");
  }
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const std::array<std::string, 2>& p) {
                               return p == held || p == views.reference;
                             }),
              pairs.end());
  if (!held[0].empty() && held == views.reference) {
    throw InputError("cameras calibrate: the held-out pair cannot be the reference pair");
  }

  // Each image is read and searched once per camera.
  std::array<std::map<std::string, std::optional<BoardView>>, 2> found;
  std::array<cv::Size, 2> sizes;
  auto detect = [&](std::size_t cam, const std::string& path) -> const std::optional<BoardView>& {
    auto it = found[cam].find(path);
    if (it != found[cam].end()) return it->second;
    const cv::Mat gray = ReadGray(path, &sizes[cam]);
    std::optional<BoardView> view;
    std::vector<cv::Point2f> corners;
    if (FindCorners(gray, options, &corners)) {
      view.emplace();
      view->image = path;
      for (const cv::Point2f& c : corners) view->corners.emplace_back(c.x, c.y);
      view->dark =
          options.use_square_colours ? DarkParity(gray, corners, options.cols, options.rows) : 0;
    }
    return found[cam].emplace(path, std::move(view)).first->second;
  };
  for (const auto& p : pairs) {
    const std::optional<BoardView>& a = detect(0, p[0]);
    const std::optional<BoardView>& b = detect(1, p[1]);
    if (a && b) {
      out.pairs.push_back({*a, *b});
    } else {
      ++out.pairs_skipped;
    }
  }
  // By default the last pair whose board both cameras found is held out.
  if (held[0].empty() && !out.pairs.empty()) {
    held = {out.pairs.back()[0].image, out.pairs.back()[1].image};
    out.pairs.pop_back();
  }
  for (std::size_t i = 0; i < 2; ++i) {
    for (const std::string& path : views.images[i]) {
      if (path == held[i]) continue;
      ++out.images_given[i];
      if (const std::optional<BoardView>& v = detect(i, path)) out.intrinsics[i].push_back(*v);
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    out.reference[i] = detect(i, views.reference[i]);
    if (!out.reference[i]) out.reference_missing[i] = views.reference[i];
  }
  if (!held[0].empty()) {
    std::array<BoardView, 2> h;
    for (std::size_t i = 0; i < 2; ++i) {
      const std::optional<BoardView>& v = detect(i, held[i]);
      if (!v) throw FileError(held[i], 0, 0, "the board was not found in this held-out image");
      h[i] = *v;
    }
    out.held_out = h;
  }
  for (std::size_t i = 0; i < 2; ++i) out.size_px[i] = {sizes[i].width, sizes[i].height};
  return out;
}

CameraSetup CalibrateCameras(const CameraCalibrationViews& views,
                             const CameraCalibrationOptions& options,
                             CameraCalibrationSummary* summary) {
  return CalibrateBoards(FindBoards(views, options), options, summary);
}

namespace {

Detected FromView(const BoardView& v) {
  Detected d;
  for (const Eigen::Vector2d& c : v.corners) {
    d.corners.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  }
  d.dark = v.dark;
  return d;
}

}  // namespace

CameraSetup CalibrateBoards(const BoardViews& views, const CameraCalibrationOptions& options,
                            CameraCalibrationSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("cameras calibrate: " + why);
  CameraCalibrationSummary s;
  s.board_row_mm = (options.cols - 1) * options.square_mm;
  s.board_col_mm = (options.rows - 1) * options.square_mm;
  s.pairs_skipped = views.pairs_skipped;
  s.limit_stereo_rms_px = options.max_stereo_rms_px;
  s.limit_board_error_mm = options.max_board_error_mm;
  std::vector<cv::Point3f> board;
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.cols; ++c) {
      board.emplace_back(static_cast<float>(c * options.square_mm),
                         static_cast<float>(r * options.square_mm), 0.f);
    }
  }
  const std::size_t n_corners = board.size();
  auto check_count = [&](const BoardView& v) {
    if (v.corners.size() != n_corners) {
      throw InputError("cameras calibrate: " + v.image + ": " + std::to_string(v.corners.size()) +
                       " corners where the board has " + std::to_string(n_corners));
    }
  };
  const Vec3 ex = options.x_axis.normalized();
  const Vec3 ey = (options.y_axis - options.y_axis.dot(ex) * ex).normalized();
  Mat3 rig_from_board;
  rig_from_board << ex, ey, ex.cross(ey);
  std::vector<Vec3> board_in_rig;
  for (const auto& p : board)
    board_in_rig.push_back(options.origin_mm + rig_from_board * Vec3(p.x, p.y, 0));

  CameraSetup setup;
  std::array<Detected, 2> reference;
  for (std::size_t i = 0; i < 2; ++i) {
    const char* name = i == 0 ? "a" : "b";
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const BoardView& v : views.intrinsics[i]) {
      check_count(v);
      obj.push_back(board);
      img.push_back(FromView(v).corners);
    }
    if (obj.size() < 3) {
      throw InputError(std::string("cameras calibrate: camera ") + name + ": the board (" +
                       std::to_string(options.cols) + "x" + std::to_string(options.rows) +
                       " inner corners) was found in " + std::to_string(obj.size()) + " of " +
                       std::to_string(views.images_given[i]) + " images; at least 3 are needed");
    }
    const cv::Size size(views.size_px[i][0], views.size_px[i][1]);
    cv::Mat k, d;
    std::vector<cv::Mat> rvecs, tvecs;
    s.rms_px[i] = cv::calibrateCamera(obj, img, size, k, d, rvecs, tvecs, cv::CALIB_FIX_K3);
    s.views_used[i] = static_cast<int>(obj.size());
    CameraModel& cam = setup.cameras[i];
    cam.source = views.sources[i];
    cam.width_px = size.width;
    cam.height_px = size.height;
    cv::cv2eigen(k, cam.camera_matrix);
    d.convertTo(d, CV_64F);
    cam.distortion.assign(d.begin<double>(), d.end<double>());
    if (!views.reference[i]) {
      throw FileError(views.reference_missing[i], 0, 0,
                      "the board was not found in this reference image");
    }
    check_count(*views.reference[i]);
    reference[i] = FromView(*views.reference[i]);
  }
  if (options.reverse_a) Reverse(&reference[0]);
  if (views.pairs.empty() && !views.held_out && views.pairs_skipped > 0) {
    throw InputError("cameras calibrate: none of the " + std::to_string(views.pairs_skipped) +
                     " stereo pairs besides the reference shows the board to both cameras: "
                     "nothing checks the cameras' relative pose (retake the pairs with the board "
                     "in both views, or add --unpaired)");
  }

  // The stereo pairs, the reference first; camera a's corners in each are
  // put in the reference's order where the colours tell (the relative pose
  // does not depend on it, the pairs' listing does).
  std::vector<PairView> pv;
  pv.push_back({views.reference[0]->image, reference[0], reference[1], {}, -1});
  for (const auto& p : views.pairs) {
    check_count(p[0]);
    check_count(p[1]);
    pv.push_back({p[0].image, FromView(p[0]), FromView(p[1]), {}, -1});
    if (pv.back().a.dark != 0 && reference[0].dark != 0 && pv.back().a.dark != reference[0].dark) {
      Reverse(&pv.back().a);
    }
  }
  for (PairView& v : pv) {
    if (v.a.dark != 0 && v.b.dark != 0) v.colour_flip = v.a.dark != v.b.dark ? 1 : 0;
    const Pose pa = SolvePose(board, v.a.corners, setup.cameras[0]);
    Detected reversed = v.b;
    Reverse(&reversed);
    v.rel[0] = Relative(pa, SolvePose(board, v.b.corners, setup.cameras[1]));
    v.rel[1] = Relative(pa, SolvePose(board, reversed.corners, setup.cameras[1]));
  }

  // How far a relative pose is from another, in units of the limits (<= 1: agrees).
  auto off = [&](const Pose& x, const Pose& anchor, double* deg, double* mm) {
    *deg = AngleDeg(x.r, anchor.r);
    *mm = (x.t - anchor.t).norm();
    const double tol_mm = options.max_pair_translation_pct / 100.0 * anchor.t.norm();
    return std::max(*deg / options.max_pair_rotation_deg, *mm / std::max(tol_mm, 1e-9));
  };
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
  auto assume = [&](int h) {
    Hypothesis hy;
    hy.flip.assign(pv.size(), 0);
    hy.flip[0] = h;
    const Pose& anchor = pv[0].rel[static_cast<std::size_t>(h)];
    for (std::size_t k = 1; k < pv.size(); ++k) {
      double deg0, mm0, deg1, mm1;
      const double d0 = off(pv[k].rel[0], anchor, &deg0, &mm0);
      const double d1 = off(pv[k].rel[1], anchor, &deg1, &mm1);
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
  };
  const bool others = pv.size() > 1;
  const std::array<Hypothesis, 2> hyp{assume(0), assume(1)};
  const bool any_colour =
      std::any_of(pv.begin(), pv.end(), [](const PairView& v) { return v.colour_flip >= 0; });
  std::vector<int> flip;
  if (others && hyp[0].all_agree != hyp[1].all_agree) {
    const Hypothesis& h = hyp[hyp[0].all_agree ? 0 : 1];
    for (std::size_t k = 0; k < pv.size(); ++k) {
      if (pv[k].colour_flip >= 0 && pv[k].colour_flip != h.flip[k]) {
        throw InputError("cameras calibrate: camera b's corner order in the pair of " + pv[k].name +
                         ": the squares' colours and the pairs' relative poses disagree (a board "
                         "with markings, glare, or pairs not taken together?)");
      }
    }
    flip = h.flip;
    s.order_by = any_colour ? "square colours and paired poses" : "paired poses";
  } else if (others && !hyp[0].all_agree && !hyp[1].all_agree) {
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
  } else {
    // No other pair, or boards at poses too alike to tell the orders apart:
    // the colours alone decide.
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
    flip = others ? hyp[static_cast<std::size_t>(pv[0].colour_flip)].flip
                  : std::vector<int>{pv[0].colour_flip};
    for (std::size_t k = 0; k < pv.size(); ++k) {
      if (pv[k].colour_flip >= 0 && pv[k].colour_flip != flip[k]) {
        throw InputError("cameras calibrate: camera b's corner order in the pair of " + pv[k].name +
                         ": the squares' colours disagree with the reference pair's");
      }
    }
    s.order_by = "square colours";
  }
  for (std::size_t k = 0; k < pv.size(); ++k) {
    if (flip[k]) {
      Reverse(&pv[k].b);
      ++s.reversed_b_pairs;
    }
  }

  // The relative pose over all pairs.
  std::vector<std::vector<cv::Point3f>> obj(pv.size(), board);
  std::vector<std::vector<cv::Point2f>> img_a, img_b;
  for (const PairView& v : pv) {
    img_a.push_back(v.a.corners);
    img_b.push_back(v.b.corners);
  }
  cv::Mat ka = ToCv(setup.cameras[0].camera_matrix), da = DistortionMat(setup.cameras[0]);
  cv::Mat kb = ToCv(setup.cameras[1].camera_matrix), db = DistortionMat(setup.cameras[1]);
  cv::Mat r_ba, t_ba, e, f;
  s.stereo_rms_px = cv::stereoCalibrate(
      obj, img_a, img_b, ka, da, kb, db, cv::Size(views.size_px[0][0], views.size_px[0][1]), r_ba,
      t_ba, e, f, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  s.stereo_pairs = static_cast<int>(pv.size());
  Pose fit;
  r_ba.convertTo(r_ba, CV_64F);
  t_ba.convertTo(t_ba, CV_64F);
  cv::cv2eigen(r_ba, fit.r);
  cv::cv2eigen(t_ba, fit.t);
  s.baseline_mm = fit.t.norm();
  char num[200];
  if (!(s.stereo_rms_px <= options.max_stereo_rms_px)) {
    std::snprintf(num, sizeof num, "%.3f px, limit %.3f px", s.stereo_rms_px,
                  options.max_stereo_rms_px);
    throw InputError(std::string("cameras calibrate: the stereo reprojection error over the ") +
                     std::to_string(pv.size()) + " pairs is " + num +
                     ": blurred or mismatched pairs, or a camera moved");
  }
  for (std::size_t k = 0; k < pv.size(); ++k) {
    double deg, mm;
    const double d = off(pv[k].rel[static_cast<std::size_t>(flip[k])], fit, &deg, &mm);
    s.pair_rotation_deg = std::max(s.pair_rotation_deg, deg);
    s.pair_translation_mm = std::max(s.pair_translation_mm, mm);
    if (d > 1) {
      std::snprintf(num, sizeof num,
                    "%.2f deg, %.1f mm (limits %.2f deg, %.1f%% of the %.1f mm baseline)", deg, mm,
                    options.max_pair_rotation_deg, options.max_pair_translation_pct, s.baseline_mm);
      throw InputError("cameras calibrate: the pair of " + pv[k].name +
                       " disagrees with the stereo fit by " + num +
                       ": did a camera move, or is it not a pair taken together?");
    }
  }

  // Poses in the rig frame: camera a's from the reference view, camera b's
  // through the stereo fit.
  {
    const Pose pa = SolvePose(board, reference[0].corners, setup.cameras[0]);
    CameraModel& a = setup.cameras[0];
    a.rotation = pa.r * rig_from_board.transpose();
    a.translation_mm = pa.t - a.rotation * options.origin_mm;
    CameraModel& b = setup.cameras[1];
    b.rotation = fit.r * a.rotation;
    b.translation_mm = fit.r * a.translation_mm + fit.t;
    // Orthonormalise against rounding.
    const Eigen::JacobiSVD<Mat3> svd(b.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
    b.rotation = svd.matrixU() * svd.matrixV().transpose();
  }
  const std::array<const std::vector<cv::Point2f>*, 2> ref_corners{&pv[0].a.corners,
                                                                   &pv[0].b.corners};
  for (std::size_t i = 0; i < 2; ++i) {
    double sq = 0;
    for (std::size_t j = 0; j < board.size(); ++j) {
      const cv::Point2f& c = (*ref_corners[i])[j];
      sq += (ProjectPoint(setup.cameras[i], board_in_rig[j]) - Eigen::Vector2d(c.x, c.y))
                .squaredNorm();
    }
    s.reference_rms_px[i] = std::sqrt(sq / static_cast<double>(board.size()));
  }
  {
    const Pose pb = SolvePose(board, pv[0].b.corners, setup.cameras[1]);
    const Vec3 own = options.origin_mm + rig_from_board * (-pb.r.transpose() * pb.t);
    s.centre_disagreement_mm = (own - setup.cameras[1].CentreMm()).norm();
    if (!(s.centre_disagreement_mm <= options.max_centre_disagreement_mm)) {
      std::snprintf(num, sizeof num, "%.1f mm from where the stereo fit puts it (limit %.1f mm)",
                    s.centre_disagreement_mm, options.max_centre_disagreement_mm);
      throw InputError("cameras calibrate: camera b's reference view places camera b " +
                       std::string(num) + ": was the board moved between the reference images?");
    }
  }
  {
    double sq = 0;
    for (std::size_t j = 0; j < board.size(); ++j) {
      Vec3 p;
      const cv::Point2f& ca = pv[0].a.corners[j];
      const cv::Point2f& cb = pv[0].b.corners[j];
      if (!Triangulate(setup, Eigen::Vector2d(ca.x, ca.y), Eigen::Vector2d(cb.x, cb.y), &p,
                       nullptr)) {
        throw InputError(
            "cameras calibrate: the reference corners do not triangulate in front of "
            "both cameras");
      }
      sq += (p - board_in_rig[j]).squaredNorm();
    }
    s.stereo_rms_mm = std::sqrt(sq / static_cast<double>(board.size()));
  }

  // The held-out pair: its corners triangulated, the board's rows and
  // columns measured.
  if (views.held_out) {
    const std::array<Detected, 2> h{FromView((*views.held_out)[0]), FromView((*views.held_out)[1])};
    const std::string& held_name = (*views.held_out)[0].image;
    check_count((*views.held_out)[0]);
    check_count((*views.held_out)[1]);
    // Camera b's order: the one whose corners meet camera a's.
    std::array<std::vector<Vec3>, 2> points;
    std::array<double, 2> rms{std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity()};
    std::array<double, 2> worst{0, 0};
    for (std::size_t order = 0; order < 2; ++order) {
      Detected b = h[1];
      if (order == 1) Reverse(&b);
      double sq = 0;
      bool ok = true;
      for (std::size_t j = 0; j < board.size() && ok; ++j) {
        Vec3 p;
        double px = 0;
        ok = Triangulate(setup, Eigen::Vector2d(h[0].corners[j].x, h[0].corners[j].y),
                         Eigen::Vector2d(b.corners[j].x, b.corners[j].y), &p, &px);
        points[order].push_back(p);
        sq += px * px;
        worst[order] = std::max(worst[order], px);
      }
      if (ok) rms[order] = std::sqrt(sq / static_cast<double>(board.size()));
    }
    const std::size_t order = rms[1] < rms[0] ? 1 : 0;
    if (!std::isfinite(rms[order])) {
      throw FileError(held_name, 0, 0,
                      "the held-out pair's corners do not triangulate in front of both cameras");
    }
    if (h[0].dark != 0 && h[1].dark != 0 && (h[0].dark != h[1].dark ? 1u : 0u) != order) {
      throw FileError(held_name, 0, 0,
                      "held-out pair: the squares' colours and the calibrated cameras disagree on "
                      "camera b's corner order");
    }
    const std::vector<Vec3>& p = points[order];
    const auto at = [&](int r, int c) { return p[static_cast<std::size_t>(r * options.cols + c)]; };
    double worst_err = 0, row_sum = 0, col_sum = 0;
    for (int r = 0; r < options.rows; ++r) {
      const double len = (at(r, options.cols - 1) - at(r, 0)).norm();
      row_sum += len;
      worst_err = std::max(worst_err, std::abs(len - s.board_row_mm));
    }
    for (int c = 0; c < options.cols; ++c) {
      const double len = (at(options.rows - 1, c) - at(0, c)).norm();
      col_sum += len;
      worst_err = std::max(worst_err, std::abs(len - s.board_col_mm));
    }
    s.held_out = true;
    s.held_out_name = held_name;
    s.held_out_row_mm = row_sum / options.rows;
    s.held_out_col_mm = col_sum / options.cols;
    s.held_out_error_mm = worst_err;
    s.held_out_reprojection_px = worst[order];
    if (!(worst_err <= options.max_board_error_mm)) {
      std::snprintf(
          num, sizeof num,
          "rows %.2f mm and columns %.2f mm against the board's %.2f and %.2f (worst %.2f "
          "mm, limit %.2f mm)",
          s.held_out_row_mm, s.held_out_col_mm, s.board_row_mm, s.board_col_mm, worst_err,
          options.max_board_error_mm);
      throw FileError(
          held_name, 0, 0,
          std::string("held-out pair triangulated to ") + num +
              ": check --square-mm and the board's flatness, or give more varied views");
    }
  }

  for (std::size_t i = 0; i < 2; ++i) s.centres_mm[i] = setup.cameras[i].CentreMm();
  if (!setup.IsValid(&why)) throw RuntimeError("cameras calibrate: " + why);
  if (summary) *summary = s;
  return setup;
}

}  // namespace softik
