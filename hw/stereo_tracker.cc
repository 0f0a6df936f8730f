#include "hw/stereo_tracker.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "hw/internal/image_io.h"

namespace softik {

ImageBgr ReadImageBgr(const std::string& path) {
  const std::string bytes = ReadFileOrThrow(path);
  cv::Mat img = image_io::Decode(bytes, image_io::kColor);
  if (img.empty()) throw FileError(path, 0, 0, "not an image OpenCV can read");
  ImageBgr out;
  out.width = img.cols;
  out.height = img.rows;
  out.bgr.assign(img.data, img.data + img.total() * 3);
  return out;
}

std::string_view ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return "ok";
    case TrackStatus::kMissing: return "missing";
    case TrackStatus::kOccluded: return "occluded";
    case TrackStatus::kDoubled: return "doubled";
    case TrackStatus::kInconsistent: return "inconsistent";
    case TrackStatus::kNoFrame: return "no frame";
  }
  return "no frame";
}

MarkerDetection DetectMarker(const ImageBgr& image, const MarkerOptions& o) {
  MarkerDetection d;
  if (image.width <= 0 || image.height <= 0 ||
      image.bgr.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    d.status = TrackStatus::kNoFrame;
    return d;
  }
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  if (o.hue_min <= o.hue_max) {
    cv::inRange(hsv, cv::Scalar(o.hue_min, o.sat_min, o.val_min),
                cv::Scalar(o.hue_max, o.sat_max, o.val_max), mask);
  } else {
    cv::Mat upper;
    cv::inRange(hsv, cv::Scalar(o.hue_min, o.sat_min, o.val_min),
                cv::Scalar(179, o.sat_max, o.val_max), upper);
    cv::inRange(hsv, cv::Scalar(0, o.sat_min, o.val_min), cv::Scalar(o.hue_max, o.sat_max, o.val_max),
                mask);
    mask |= upper;
  }
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  struct Blob {
    double area;
    std::size_t index;
  };
  std::vector<Blob> blobs;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    // Pixel count of the blob (the contour's polygon area undercounts its rim).
    const cv::Rect box = cv::boundingRect(contours[i]);
    cv::Mat fill = cv::Mat::zeros(box.size(), CV_8U);
    cv::drawContours(fill, contours, static_cast<int>(i), cv::Scalar(255), cv::FILLED,
                     cv::LINE_8, cv::noArray(), 0, -box.tl());
    const double area = cv::countNonZero(fill & mask(box));
    if (area >= o.min_area_px) blobs.push_back({area, i});
  }
  d.blobs = static_cast<int>(blobs.size());
  if (blobs.empty()) {
    d.status = TrackStatus::kMissing;
    return d;
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  d.area_px = blobs[0].area;
  if (blobs.size() > 1 && blobs[1].area >= o.second_blob_ratio * blobs[0].area) {
    d.status = TrackStatus::kDoubled;
    return d;
  }
  const std::vector<cv::Point>& contour = contours[blobs[0].index];
  const cv::Rect box = cv::boundingRect(contour);
  const int m = o.border_margin_px;
  if (box.x < m || box.y < m || box.x + box.width > image.width - m ||
      box.y + box.height > image.height - m) {
    d.status = TrackStatus::kOccluded;
    return d;
  }
  cv::Point2f centre;
  float radius = 0;
  cv::minEnclosingCircle(contour, centre, radius);
  // The enclosing circle runs through pixel centres: add half a pixel.
  const double r = radius + 0.5;
  if (blobs[0].area / (M_PI * r * r) < o.min_fill) {
    d.status = TrackStatus::kOccluded;
    return d;
  }
  cv::Mat fill = cv::Mat::zeros(box.size(), CV_8U);
  cv::drawContours(fill, contours, static_cast<int>(blobs[0].index), cv::Scalar(255), cv::FILLED,
                   cv::LINE_8, cv::noArray(), 0, -box.tl());
  const cv::Moments mo = cv::moments(fill & mask(box), true);
  if (!(mo.m00 > 0)) {
    d.status = TrackStatus::kMissing;
    return d;
  }
  d.centre_px = Eigen::Vector2d(box.x + mo.m10 / mo.m00, box.y + mo.m01 / mo.m00);
  d.status = TrackStatus::kOk;
  return d;
}

StereoTracker::StereoTracker(CameraSetup setup) : setup_(std::move(setup)) {
  std::string why;
  if (!setup_.IsValid(&why)) throw InputError("cameras: " + why);
}

TrackResult StereoTracker::Track(const ImageBgr& a, const ImageBgr& b) const {
  TrackResult r;
  const std::array<const ImageBgr*, 2> images{&a, &b};
  for (std::size_t i = 0; i < 2; ++i) {
    const CameraModel& c = setup_.cameras[i];
    const ImageBgr& img = *images[i];
    if (img.width != c.width_px || img.height != c.height_px) {
      r.views[i].status = TrackStatus::kNoFrame;
    } else {
      r.views[i] = DetectMarker(img, setup_.marker);
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (r.views[i].status != TrackStatus::kOk) {
      r.status = r.views[i].status;
      std::string what = "marker " + std::string(ToString(r.status));
      if (r.status == TrackStatus::kNoFrame) what = "no frame of the calibrated size";
      if (r.status == TrackStatus::kMissing) what = "marker not found";
      r.message = std::string("camera ") + (i == 0 ? "a" : "b") + ": " + what;
      return r;
    }
  }
  Vec3 p;
  double reproj = 0;
  if (!Triangulate(setup_, r.views[0].centre_px, r.views[1].centre_px, &p, &reproj) ||
      reproj > setup_.max_reprojection_px) {
    r.status = TrackStatus::kInconsistent;
    r.reprojection_px = reproj;
    r.message = "the two views do not meet in one point (reprojection " + std::to_string(reproj) +
                " px): a reflection, or the cameras moved since calibration";
    return r;
  }
  r.status = TrackStatus::kOk;
  r.tip_mm = p;
  r.reprojection_px = reproj;
  return r;
}

namespace {

class CameraTipSensor : public TipSensor {
 public:
  CameraTipSensor(const std::string& path, CameraSetup setup) : tracker_(std::move(setup)) {
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string& src = tracker_.setup().cameras[i].source;
      const bool device = !src.empty() && std::all_of(src.begin(), src.end(), ::isdigit);
      live_[i] = device;
      const bool opened = capture_[i].Open(src, device);
      if (src.empty() || !opened) {
        throw FileError(path, 0, 0, std::string("camera_") + (i == 0 ? "a" : "b") +
                                        ": cannot open source '" + src + "'");
      }
    }
  }

  double length_at_rest_mm() const override { return tracker_.setup().length_at_rest_mm; }

  Vec3 MeasureTipMm() override {
    // Live cameras buffer a few frames: drop them, they predate the pressures.
    for (std::size_t i = 0; i < 2; ++i) {
      if (live_[i]) {
        for (int k = 0; k < 4; ++k) capture_[i].Grab();
      }
    }
    const int want = tracker_.setup().frames_per_measurement;
    Vec3 sum = Vec3::Zero();
    int ok = 0, tried = 0;
    std::string last;
    while (ok < want && tried < 3 * want) {
      ++tried;
      std::array<ImageBgr, 2> frames;
      bool got = true;
      for (std::size_t i = 0; i < 2; ++i) got = capture_[i].Grab() && got;
      for (std::size_t i = 0; i < 2 && got; ++i) {
        cv::Mat m;
        if (!capture_[i].Retrieve(&m) || m.empty() || m.type() != CV_8UC3) {
          got = false;
          break;
        }
        frames[i].width = m.cols;
        frames[i].height = m.rows;
        cv::Mat c = m.isContinuous() ? m : m.clone();
        frames[i].bgr.assign(c.data, c.data + c.total() * 3);
      }
      if (!got) {
        last = "a camera gave no frame";
        continue;
      }
      const TrackResult r = tracker_.Track(frames[0], frames[1]);
      if (r.status == TrackStatus::kOk) {
        sum += r.tip_mm;
        ++ok;
      } else {
        last = r.message;
      }
    }
    if (ok < want) {
      throw RuntimeError("cameras: the marker tracked in " + std::to_string(ok) + " of " +
                         std::to_string(tried) + " frames (" + last + ")");
    }
    return sum / ok;
  }

 private:
  StereoTracker tracker_;
  std::array<image_io::Capture, 2> capture_;
  std::array<bool, 2> live_{false, false};
};

}  // namespace

std::unique_ptr<TipSensor> OpenCameraTipSensor(const std::string& cameras_yml) {
  return std::make_unique<CameraTipSensor>(cameras_yml, ReadCameras(cameras_yml));
}

}  // namespace softik
