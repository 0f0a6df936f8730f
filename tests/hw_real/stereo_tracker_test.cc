// The stereo tracker on images rendered from known cameras and known marker
// positions (cv::projectPoints, a filled coloured circle), at the rig's
// scale: a ~210 mm actuator, cameras ~500 mm away on adjacent walls. Also a
// missing, occluded, doubled or inconsistent marker, and the calibration
// from rendered checkerboards.
#include "hw/stereo_tracker.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "test_util.h"

namespace softik::testing {
namespace {

constexpr int kWidth = 1280, kHeight = 960;
constexpr double kMarkerRadiusMm = 4.0;

// A camera at `centre` looking at `target`, image y towards rig -z.
CameraModel LookAt(const Vec3& centre, const Vec3& target, double f_px,
                   std::vector<double> distortion = {}) {
  CameraModel c;
  c.width_px = kWidth;
  c.height_px = kHeight;
  c.camera_matrix << f_px, 0, kWidth / 2.0 - 3.5, 0, f_px * 1.001, kHeight / 2.0 + 2.25, 0, 0, 1;
  c.distortion = std::move(distortion);
  const Vec3 z = (target - centre).normalized();
  const Vec3 up = Vec3::UnitZ();
  const Vec3 y = (-up + up.dot(z) * z).normalized();
  const Vec3 x = y.cross(z);
  c.rotation.row(0) = x;
  c.rotation.row(1) = y;
  c.rotation.row(2) = z;
  c.translation_mm = -c.rotation * centre;
  return c;
}

CameraSetup RigCameras() {
  CameraSetup s;
  // Camera a on the wall at -y, camera b on the wall at +x; 500 mm from the axis.
  s.cameras[0] = LookAt(Vec3(0, -520, 170), Vec3(0, 0, 170), 1400);
  s.cameras[1] = LookAt(Vec3(480, 30, 190), Vec3(0, 0, 170), 1350, {-0.12, 0.05, 0.001, -0.0005, 0});
  return s;
}

cv::Mat Background(int seed) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::Mat noise(kHeight, kWidth, CV_8UC3);
  cv::setRNGSeed(seed);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(4));
  img += noise;
  // The actuator body, white silicone, and a red distractor.
  cv::rectangle(img, {kWidth / 2 - 40, 200}, {kWidth / 2 + 40, kHeight - 1}, cv::Scalar(215, 215, 215),
                cv::FILLED);
  cv::circle(img, {200, 150}, 20, cv::Scalar(30, 30, 220), cv::FILLED);
  return img;
}

// Draws the marker at rig point `p` as the camera sees it: a filled circle at
// its projection, radius scaled by depth.
void DrawMarker(cv::Mat* img, const CameraModel& cam, const Vec3& p) {
  const Eigen::Vector2d px = ProjectPoint(cam, p);
  const double depth = (cam.rotation * p + cam.translation_mm).z();
  const double r_px = kMarkerRadiusMm * cam.camera_matrix(0, 0) / depth;
  constexpr int kShift = 8;
  cv::circle(*img, cv::Point(static_cast<int>(std::lround(px.x() * (1 << kShift))),
                             static_cast<int>(std::lround(px.y() * (1 << kShift)))),
             static_cast<int>(std::lround(r_px * (1 << kShift))), cv::Scalar(40, 200, 40),
             cv::FILLED, cv::LINE_AA, kShift);
}

ImageBgr ToImage(const cv::Mat& m) {
  ImageBgr out;
  out.width = m.cols;
  out.height = m.rows;
  out.bgr.assign(m.data, m.data + m.total() * 3);
  return out;
}

std::array<ImageBgr, 2> Render(const CameraSetup& s, const Vec3& p, int seed = 1) {
  std::array<ImageBgr, 2> out;
  for (std::size_t i = 0; i < 2; ++i) {
    cv::Mat img = Background(seed + static_cast<int>(i));
    DrawMarker(&img, s.cameras[i], p);
    out[i] = ToImage(img);
  }
  return out;
}

TEST(StereoTracker, RenderedMarkersWithinHalfAMillimetre) {
  const CameraSetup setup = RigCameras();
  const StereoTracker tracker(setup);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-70, 70), z(150, 250);
  double sum = 0, worst = 0;
  const int n = 25;
  for (int i = 0; i < n; ++i) {
    const Vec3 p(xy(rng), xy(rng), z(rng));
    const auto img = Render(setup, p, i);
    const TrackResult r = tracker.Track(img[0], img[1]);
    ASSERT_EQ(r.status, TrackStatus::kOk) << r.message << " at " << p.transpose();
    const double e = (r.tip_mm - p).norm();
    sum += e;
    worst = std::max(worst, e);
    EXPECT_LT(r.reprojection_px, 0.5);
  }
  std::printf("[ tracker ] rendered markers: mean error %.3f mm, max %.3f mm over %d points\n",
              sum / n, worst, n);
  ::testing::Test::RecordProperty("mean_error_mm", std::to_string(sum / n));
  ::testing::Test::RecordProperty("max_error_mm", std::to_string(worst));
  EXPECT_LT(worst, 0.5);
}

TEST(StereoTracker, MissingOccludedDoubledAndInconsistentGiveAStatusNotAPoint) {
  const CameraSetup setup = RigCameras();
  const StereoTracker tracker(setup);
  const Vec3 p(10, -20, 200);
  auto expect = [&](const std::array<ImageBgr, 2>& img, TrackStatus want, const char* what) {
    const TrackResult r = tracker.Track(img[0], img[1]);
    EXPECT_EQ(r.status, want) << what << ": " << r.message;
    EXPECT_EQ(r.tip_mm, Vec3::Zero()) << what;
    EXPECT_FALSE(r.message.empty()) << what;
  };
  // Missing in camera b.
  std::array<ImageBgr, 2> img = Render(setup, p);
  img[1] = ToImage(Background(9));
  expect(img, TrackStatus::kMissing, "missing");
  EXPECT_NE(tracker.Track(img[0], img[1]).message.find("camera b"), std::string::npos);
  // Half hidden behind a cable in camera a.
  {
    cv::Mat a = Background(1);
    DrawMarker(&a, setup.cameras[0], p);
    const Eigen::Vector2d c = ProjectPoint(setup.cameras[0], p);
    cv::rectangle(a, cv::Point(static_cast<int>(c.x()), 0), cv::Point(kWidth - 1, kHeight - 1),
                  cv::Scalar(20, 20, 20), cv::FILLED);
    img = Render(setup, p);
    img[0] = ToImage(a);
    expect(img, TrackStatus::kOccluded, "occluded");
  }
  // Cut by the image edge.
  {
    CameraSetup shifted = setup;
    const StereoTracker t2(shifted);
    cv::Mat a = Background(1);
    cv::circle(a, {3, 400}, 10, cv::Scalar(40, 200, 40), cv::FILLED);
    img = Render(setup, p);
    img[0] = ToImage(a);
    const TrackResult r = t2.Track(img[0], img[1]);
    EXPECT_EQ(r.status, TrackStatus::kOccluded);
  }
  // A second piece of green tape (or a reflection) of similar size.
  {
    cv::Mat b = Background(2);
    DrawMarker(&b, setup.cameras[1], p);
    DrawMarker(&b, setup.cameras[1], p + Vec3(0, 0, -60));
    img = Render(setup, p);
    img[1] = ToImage(b);
    expect(img, TrackStatus::kDoubled, "doubled");
  }
  // Each view sees one marker, but not the same point.
  {
    cv::Mat b = Background(2);
    DrawMarker(&b, setup.cameras[1], p + Vec3(0, 0, 40));
    img = Render(setup, p);
    img[1] = ToImage(b);
    expect(img, TrackStatus::kInconsistent, "inconsistent");
  }
  // A frame of the wrong size, and an empty one.
  img = Render(setup, p);
  img[0] = ImageBgr{};
  expect(img, TrackStatus::kNoFrame, "empty frame");
  // A small speck of green noise does not count as a second marker.
  {
    cv::Mat b = Background(2);
    DrawMarker(&b, setup.cameras[1], p);
    cv::circle(b, {100, 800}, 1, cv::Scalar(40, 200, 40), cv::FILLED);
    img = Render(setup, p);
    img[1] = ToImage(b);
    EXPECT_EQ(tracker.Track(img[0], img[1]).status, TrackStatus::kOk);
  }
}

TEST(StereoTracker, RedTapeWithAHueThatWrapsThroughZero) {
  CameraSetup setup = RigCameras();
  setup.marker.hue_min = 170;
  setup.marker.hue_max = 10;
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::circle(img, {640, 480}, 12, cv::Scalar(30, 30, 220), cv::FILLED);
  const MarkerDetection d = DetectMarker(ToImage(img), setup.marker);
  ASSERT_EQ(d.status, TrackStatus::kOk);
  EXPECT_NEAR(d.centre_px.x(), 640, 0.05);
  EXPECT_NEAR(d.centre_px.y(), 480, 0.05);
}

TEST(Cameras, FileRoundTripAndErrors) {
  ScratchDir dir;
  CameraSetup setup = RigCameras();
  setup.length_at_rest_mm = 211.5;
  setup.marker.hue_min = 40;
  setup.cameras[0].source = "0";
  setup.cameras[1].source = "frames/b_%04d.png";
  WriteCameras(dir / "cameras.yml", setup);
  const CameraSetup back = ReadCameras(dir / "cameras.yml");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.cameras[i].source, setup.cameras[i].source);
    EXPECT_LT((back.cameras[i].Projection() - setup.cameras[i].Projection()).norm(), 1e-6);
  }
  EXPECT_EQ(back.cameras[1].distortion.size(), 5u);
  EXPECT_EQ(back.marker.hue_min, 40);
  EXPECT_DOUBLE_EQ(back.length_at_rest_mm, 211.5);
  WriteText(dir / "bad.yml", "%YAML:1.0\n---\nversion: 1\n");
  try {
    ReadCameras(dir / "bad.yml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("camera_a"), std::string::npos) << e.what();
  }
  WriteText(dir / "junk.yml", "this: [is not: valid");
  EXPECT_THROW(ReadCameras(dir / "junk.yml"), Error);
  EXPECT_THROW(ReadCameras(dir / "absent.yml"), Error);
}

// Found by fuzzing (tests/fuzz/fuzz_cameras, CI's seeded run): a source
// that starts with '[' or '{' (a quoted string in the file) made WriteCameras
// throw OpenCV's exception past every handler, since FileStorage's << takes
// such a string as the start of a sequence or a map.
TEST(Cameras, ASourceThatLooksLikeASequenceOrAMapRoundTrips) {
  ScratchDir dir;
  for (const std::string source : {"[frames/b_%04d.png", "{x", "]", "}", "[", ":colon", "'quote\"d"}) {
    CameraSetup setup = RigCameras();
    setup.cameras[1].source = source;
    WriteCameras(dir / "cameras.yml", setup);
    EXPECT_EQ(ReadCameras(dir / "cameras.yml").cameras[1].source, source);
  }
}

// Found by fuzzing (tests/fuzz/fuzz_cameras): "rows:`1" makes OpenCV read
// rows as INT_MAX and allocate 48 GB for camera_a's camera matrix before
// it reads the data; the declared size is refused first.
TEST(Cameras, AMatrixDeclaringAHugeSizeIsRefusedBeforeItIsAllocated) {
  ScratchDir dir;
  WriteCameras(dir / "cameras.yml", RigCameras());
  std::string text = ReadText(dir / "cameras.yml");
  const auto at = text.find("rows: 3");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 7, "rows:`1");
  WriteText(dir / "huge.yml", text);
  try {
    ReadCameras(dir / "huge.yml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("huge.yml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'camera_matrix' must be a 3x3 matrix"), std::string::npos)
        << e.what();
  }
  for (const char* nd : {"!!opencv-nd-matrix\n      sizes: [ 100000, 100000 ]\n      dt: d\n      data: [ 1. ]",
                         "!!opencv-nd-matrix\n      sizes: 2000000000\n      dt: d\n      data: [ 1. ]"}) {
    std::string t = ReadText(dir / "cameras.yml");
    const auto key = t.find("distortion:");
    const auto end = t.find("rotation:", key);
    t.replace(key, end - key, std::string("distortion: ") + nd + "\n   ");
    WriteText(dir / "nd.yml", t);
    try {
      ReadCameras(dir / "nd.yml");
      FAIL() << nd;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'distortion' must be at most 8 coefficients"),
                std::string::npos) << e.what();
    }
  }
}

// Found by fuzzing (tests/fuzz/fuzz_cameras): OpenCV's YAML parser never
// returns on the first two documents; a cameras file is one YAML document of
// text, so it and the others are refused, naming the line.
TEST(Cameras, DocumentsOpenCvMightNotFinishAreRefusedFirst) {
  ScratchDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {std::string("%YAML:1.\n-----0\n----\nv"), ":2:1: a second YAML document"},
      {std::string("%YAML:1.\n----m\n' ,-\n'"), ":2:1: a second YAML document"},
      {std::string("%YAML:1.0\n---\nversion: 1\n...\n"), ":4:1: a second YAML document"},
      {std::string("%YAML:1.0\n---\nversion: 1\0 x\n", 28), ":3:11: not a cameras file (a control character)"},
      {std::string("{\"camera_a\": 1}"), ":1:1: not a cameras file"},
      // Found by fuzz_cameras (seed 3): an indented first key, then a line
      // less indented, then a sequence item: OpenCV's parser never returns.
      {std::string("%YAML:1.0 0\n   s\x8d\x8a\x8dr:1\n \n1.\n-"), ":2:1: not a cameras file (its top level"},
      {std::string("%YAML:1.0\n---\n# c\n\n   s:1\n  1.\n-\n"), ":5:1: not a cameras file (its top level"}};
  for (const auto& [text, why] : cases) {
    WriteText(dir / "bad.yml", text);
    try {
      ReadCameras(dir / "bad.yml");
      FAIL() << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
      EXPECT_NE(std::string(e.what()).find("bad.yml" + why), std::string::npos) << e.what();
    }
  }
}

// Found by fuzzing (tests/fuzz/fuzz_cameras): OpenCV's parser throws
// std::length_error on this document; it is an input error naming the file.
TEST(Cameras, AMalformedYamlThatOpenCvThrowsOnIsAnInputError) {
  ScratchDir dir;
  WriteText(dir / "torn.yml", "%YAML:1.\n r:c\n :");
  try {
    ReadCameras(dir / "torn.yml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("torn.yml"), std::string::npos) << e.what();
  }
}

// Renders a checkerboard (cols x rows inner corners) lying at `rig_from_board`
// (x along rows, y along columns, origin at the first inner corner).
cv::Mat RenderBoard(const CameraModel& cam, const Mat3& r, const Vec3& origin, int cols, int rows,
                    double sq) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 90, 90));
  auto px = [&](double u, double v) {
    const Eigen::Vector2d p = ProjectPoint(cam, origin + r * Vec3(u * sq, v * sq, 0));
    return cv::Point(static_cast<int>(std::lround(p.x() * 16)), static_cast<int>(std::lround(p.y() * 16)));
  };
  std::vector<cv::Point> white{px(-1.6, -1.6), px(cols + 0.6, -1.6), px(cols + 0.6, rows + 0.6),
                               px(-1.6, rows + 0.6)};
  cv::fillConvexPoly(img, white, cv::Scalar(245, 245, 245), cv::LINE_AA, 4);
  for (int v = -1; v < rows; ++v) {
    for (int u = -1; u < cols; ++u) {
      if ((u + v) % 2 != 0) continue;
      std::vector<cv::Point> q{px(u, v), px(u + 1, v), px(u + 1, v + 1), px(u, v + 1)};
      cv::fillConvexPoly(img, q, cv::Scalar(15, 15, 15), cv::LINE_AA, 4);
    }
  }
  return img;
}

Mat3 Rot(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(Cameras, CalibrationFromRenderedCheckerboards) {
  ScratchDir dir;
  CameraSetup truth = RigCameras();
  truth.cameras[1].distortion = {-0.05, 0.0, 0, 0, 0};
  const int cols = 9, rows = 6;
  const double sq = 20.0;
  CameraCalibrationViews views;
  CameraCalibrationOptions options;
  options.cols = cols;
  options.rows = rows;
  options.square_mm = sq;
  // The reference: the board standing upright on the base plate, facing both
  // cameras at 45 degrees; its first corner at the top left seen from them.
  options.x_axis = Vec3(1, 1, 0).normalized();
  options.y_axis = Vec3(0, 0, -1);
  options.origin_mm = Vec3(-60, -60, 240);
  Mat3 ref;
  ref.col(0) = options.x_axis;
  ref.col(1) = options.y_axis;
  ref.col(2) = options.x_axis.cross(options.y_axis);
  for (std::size_t i = 0; i < 2; ++i) {
    const CameraModel& cam = truth.cameras[i];
    const Vec3 centre = cam.CentreMm();
    // Views for the intrinsics: the board held facing camera i at various tilts.
    const Mat3 facing = cam.rotation.transpose();  // board axes = camera axes
    for (int k = 0; k < 7; ++k) {
      const Mat3 r = facing * Rot(Vec3(1, 0.3 * k - 0.9, 0), 0.35 + 0.05 * k) *
                     Rot(Vec3(0, 0, 1), 0.1 * (k - 3));
      const Vec3 look = (Vec3(0, 0, 170) - centre).normalized();
      const Vec3 board_centre = centre + look * (380 + 25 * k) +
                                cam.rotation.transpose() * Vec3(15.0 * (k - 3), 10.0 * (k % 3 - 1), 0);
      const Vec3 origin = board_centre - r * Vec3((cols - 1) * sq / 2, (rows - 1) * sq / 2, 0);
      const std::string path = dir / ("cam" + std::to_string(i) + "_" + std::to_string(k) + ".png");
      cv::imwrite(path, RenderBoard(cam, r, origin, cols, rows, sq));
      views.images[i].push_back(path);
    }
    views.reference[i] = dir / ("ref" + std::to_string(i) + ".png");
    cv::imwrite(views.reference[i], RenderBoard(cam, ref, options.origin_mm, cols, rows, sq));
    views.sources[i] = std::to_string(i);
  }
  CameraCalibrationSummary summary;
  CameraSetup got;
  try {
    got = CalibrateCameras(views, options, &summary);
  } catch (const Error& e) {
    FAIL() << e.what();
  }
  std::printf("[ calibrate ] %s", summary.BriefReport().c_str());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT(summary.rms_px[i], 0.3);
    EXPECT_LT((got.cameras[i].CentreMm() - truth.cameras[i].CentreMm()).norm(), 5.0) << i;
    EXPECT_NEAR(got.cameras[i].camera_matrix(0, 0), truth.cameras[i].camera_matrix(0, 0), 10.0);
  }
  EXPECT_LT(summary.stereo_rms_mm, 0.5);
  // Markers rendered with the true cameras, tracked with the calibrated ones.
  const StereoTracker tracker(got);
  double worst = 0;
  for (const Vec3& p : {Vec3(0, 0, 210), Vec3(50, -40, 180), Vec3(-60, 30, 240)}) {
    const auto img = Render(truth, p);
    const TrackResult r = tracker.Track(img[0], img[1]);
    ASSERT_EQ(r.status, TrackStatus::kOk) << r.message;
    worst = std::max(worst, (r.tip_mm - p).norm());
  }
  std::printf("[ calibrate ] markers tracked with the calibrated cameras: max error %.3f mm\n", worst);
  EXPECT_LT(worst, 1.5);
  // A folder without boards is an input error naming the camera.
  CameraCalibrationViews none = views;
  none.images[1] = {views.reference[0]};
  EXPECT_THROW(CalibrateCameras(none, options, nullptr), Error);
}

}  // namespace
}  // namespace softik::testing
