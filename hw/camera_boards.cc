// FindBoards (hw/cameras.h): the checkerboard in each calibration image, its
// corners and the colours of its squares.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "hw/cameras.h"
#include "hw/internal/image_io.h"

namespace softik {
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

}  // namespace softik
