// Stereo calibration and tracking on real images: OpenCV's stereo sample
// (Debian's opencv-doc, installed by scripts/setup's test group:
// left01..14.jpg and right01..14.jpg, no pair 10, 9x6 inner corners, taken
// as 25 mm squares), left01/right01 as the reference pair. The reference
// figures come from OpenCV directly (cv::calibrateCamera per camera, then
// cv::stereoCalibrate on the corners as found, as OpenCV's stereo_calib
// sample does). Without opencv-doc these tests fail, naming the package.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "hw/stereo_tracker.h"
#include "test_util.h"

namespace softik::testing {
namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data";
constexpr int kCols = 9, kRows = 6;
constexpr double kSquareMm = 25.0;
const std::vector<int> kPairs{1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14};

std::string Sample(const char* side, int k) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/%s%02d.jpg", side, k);
  return kData + buf;
}

// Empty when every sample image is there; else what is missing.
std::string MissingSamples() {
  for (int k : kPairs) {
    for (const char* side : {"left", "right"}) {
      if (!std::filesystem::is_regular_file(Sample(side, k))) {
        return Sample(side, k) + " is missing: install opencv-doc (scripts/setup --install test)";
      }
    }
  }
  return "";
}

#define REQUIRE_SAMPLES() ASSERT_EQ(MissingSamples(), "")

CameraCalibrationOptions SampleOptions() {
  CameraCalibrationOptions o;
  o.cols = kCols;
  o.rows = kRows;
  o.square_mm = kSquareMm;
  return o;  // the rig frame is left01's board frame
}

// Every sample pair but `held` (and `also_out`) for the intrinsics and the
// stereo fit; `held` held out. held = 0: no pairs at all, the reference only.
CameraCalibrationViews SampleViews(int held, int also_out = 0) {
  CameraCalibrationViews v;
  for (int k : kPairs) {
    if (k == also_out) continue;
    v.images[0].push_back(Sample("left", k));
    v.images[1].push_back(Sample("right", k));
    if (held != 0 && k != held) v.pairs.push_back({Sample("left", k), Sample("right", k)});
  }
  v.reference = {Sample("left", 1), Sample("right", 1)};
  v.sources = {"0", "1"};
  if (held != 0) v.held_out = {Sample("left", held), Sample("right", held)};
  return v;
}

struct OpenCvReference {
  double baseline_mm = 0;
  double rms_px = 0;
  std::array<Vec3, 2> centres_mm;  // in left01's board frame
};

// OpenCV on its own sample, without softik: intrinsics per camera, the
// relative pose by cv::stereoCalibrate over all pairs, camera a's pose by
// cv::solvePnP on left01.
const OpenCvReference& Reference() {
  static const OpenCvReference ref = [] {
    OpenCvReference r;
    std::vector<cv::Point3f> board;
    for (int y = 0; y < kRows; ++y) {
      for (int x = 0; x < kCols; ++x) board.emplace_back(x * kSquareMm, y * kSquareMm, 0.f);
    }
    std::array<std::vector<std::vector<cv::Point2f>>, 2> corners;
    cv::Size size;
    for (int k : kPairs) {
      std::array<std::vector<cv::Point2f>, 2> c;
      bool ok = true;
      for (std::size_t i = 0; i < 2; ++i) {
        const cv::Mat g = cv::imread(Sample(i == 0 ? "left" : "right", k), cv::IMREAD_GRAYSCALE);
        size = g.size();
        ok = ok &&
             cv::findChessboardCorners(g, {kCols, kRows}, c[i],
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (ok) {
          cv::cornerSubPix(g, c[i], {5, 5}, {-1, -1},
                           {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4});
        }
      }
      if (!ok) continue;
      for (std::size_t i = 0; i < 2; ++i) corners[i].push_back(c[i]);
    }
    const std::vector<std::vector<cv::Point3f>> obj(corners[0].size(), board);
    std::array<cv::Mat, 2> k, d;
    for (std::size_t i = 0; i < 2; ++i) {
      std::vector<cv::Mat> rv, tv;
      cv::calibrateCamera(obj, corners[i], size, k[i], d[i], rv, tv, cv::CALIB_FIX_K3);
    }
    cv::Mat rot, t, e, f;
    r.rms_px = cv::stereoCalibrate(obj, corners[0], corners[1], k[0], d[0], k[1], d[1], size, rot,
                                   t, e, f, cv::CALIB_FIX_INTRINSIC);
    r.baseline_mm = cv::norm(t);
    cv::Mat rvec, tvec, ra;
    cv::solvePnP(board, corners[0][0], k[0], d[0], rvec, tvec);  // left01
    cv::Rodrigues(rvec, ra);
    Mat3 a_r, b_r;
    Vec3 a_t, b_t;
    Mat3 rel_r;
    Vec3 rel_t;
    cv::cv2eigen(ra, a_r);
    cv::cv2eigen(tvec, a_t);
    cv::cv2eigen(rot, rel_r);
    cv::cv2eigen(t, rel_t);
    b_r = rel_r * a_r;
    b_t = rel_r * a_t + rel_t;
    r.centres_mm = {-a_r.transpose() * a_t, -b_r.transpose() * b_t};
    return r;
  }();
  return ref;
}

// The held-out board's rows and columns against the board's, and the
// largest error of any distance between two corners, mm.
struct BoardCheck {
  double worst_line_mm = 0;
  double worst_pair_mm = 0;
};

BoardCheck TriangulateBoard(const CameraSetup& setup, int k) {
  std::array<std::vector<cv::Point2f>, 2> c;
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat g = cv::imread(Sample(i == 0 ? "left" : "right", k), cv::IMREAD_GRAYSCALE);
    EXPECT_TRUE(cv::findChessboardCorners(g, {kCols, kRows}, c[i]));
    cv::cornerSubPix(g, c[i], {5, 5}, {-1, -1},
                     {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4});
  }
  // Camera b's order: the one whose rays meet camera a's.
  std::vector<Vec3> best;
  double best_px = 1e300;
  for (int order = 0; order < 2; ++order) {
    std::vector<Vec3> p;
    double worst_px = 0;
    for (std::size_t j = 0; j < c[0].size(); ++j) {
      const cv::Point2f& b = order == 0 ? c[1][j] : c[1][c[1].size() - 1 - j];
      Vec3 x;
      double px = 1e300;
      if (!Triangulate(setup, {c[0][j].x, c[0][j].y}, {b.x, b.y}, &x, &px)) px = 1e300;
      worst_px = std::max(worst_px, px);
      p.push_back(x);
    }
    if (worst_px < best_px) {
      best_px = worst_px;
      best = p;
    }
  }
  EXPECT_LT(best_px, 2.0) << "pair " << k;
  BoardCheck out;
  auto at = [&](int r, int col) { return best[static_cast<std::size_t>(r * kCols + col)]; };
  for (int r = 0; r < kRows; ++r) {
    out.worst_line_mm = std::max(out.worst_line_mm, std::abs((at(r, kCols - 1) - at(r, 0)).norm() -
                                                             (kCols - 1) * kSquareMm));
  }
  for (int col = 0; col < kCols; ++col) {
    out.worst_line_mm =
        std::max(out.worst_line_mm,
                 std::abs((at(kRows - 1, col) - at(0, col)).norm() - (kRows - 1) * kSquareMm));
  }
  for (std::size_t i = 0; i < best.size(); ++i) {
    for (std::size_t j = i + 1; j < best.size(); ++j) {
      const double want = kSquareMm * std::hypot(static_cast<double>(i % kCols) - j % kCols,
                                                 static_cast<double>(i / kCols) - j / kCols);
      out.worst_pair_mm = std::max(out.worst_pair_mm, std::abs((best[i] - best[j]).norm() - want));
    }
  }
  return out;
}

TEST(StereoRealImages, BaselineWithinThreeMillimetresOfOpenCvStereoCalibrate) {
  REQUIRE_SAMPLES();
  const OpenCvReference& ref = Reference();
  std::printf(
      "[ opencv ] stereoCalibrate: baseline %.2f mm, rms %.3f px; centres a (%.1f, %.1f, %.1f) "
      "b (%.1f, %.1f, %.1f) mm\n",
      ref.baseline_mm, ref.rms_px, ref.centres_mm[0][0], ref.centres_mm[0][1], ref.centres_mm[0][2],
      ref.centres_mm[1][0], ref.centres_mm[1][1], ref.centres_mm[1][2]);
  // The figure the issue quotes, so that a change in OpenCV shows here.
  EXPECT_NEAR(ref.baseline_mm, 83.6, 0.5);
  CameraCalibrationSummary s;
  CameraSetup got;
  try {
    got = CalibrateCameras(SampleViews(14), SampleOptions(), &s);
  } catch (const Error& e) {
    FAIL() << e.what();
  }
  std::printf("[ softik ] %s", s.BriefReport().c_str());
  EXPECT_NEAR(s.baseline_mm, ref.baseline_mm, 3.0);
  EXPECT_NEAR((got.cameras[1].CentreMm() - got.cameras[0].CentreMm()).norm(), s.baseline_mm, 1e-6);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT((s.centres_mm[i] - ref.centres_mm[i]).norm(), 5.0) << "camera " << i;
  }
  EXPECT_EQ(s.stereo_pairs, 12);  // 13 pairs, one held out
  EXPECT_LT(s.stereo_rms_px, 0.5);
  EXPECT_LT(s.stereo_rms_mm, 1.0);
  EXPECT_EQ(s.order_by, "square colours and paired poses");
  ASSERT_TRUE(s.held_out);
  EXPECT_LT(s.held_out_error_mm, 2.0);
}

TEST(StereoRealImages, HeldOutPairs03And12TriangulateToTheBoardWithinTwoMillimetres) {
  REQUIRE_SAMPLES();
  for (int held : {3, 12}) {
    CameraCalibrationSummary s;
    CameraSetup got;
    // Pair `held` is in neither the intrinsics nor the stereo fit.
    try {
      got = CalibrateCameras(SampleViews(held), SampleOptions(), &s);
    } catch (const Error& e) {
      FAIL() << e.what();
    }
    std::printf("[ softik ] held out %02d: %s", held, s.BriefReport().c_str());
    ASSERT_TRUE(s.held_out);
    EXPECT_NE(s.held_out_name.find(held == 3 ? "left03" : "left12"), std::string::npos);
    EXPECT_NEAR(s.held_out_row_mm, (kCols - 1) * kSquareMm, 2.0);
    EXPECT_NEAR(s.held_out_col_mm, (kRows - 1) * kSquareMm, 2.0);
    EXPECT_LT(s.held_out_error_mm, 2.0);
    // The same, measured here: every row, column and corner-to-corner distance.
    const BoardCheck c = TriangulateBoard(got, held);
    std::printf("[ softik ] pair %02d: worst row/column %.3f mm, worst corner-to-corner %.3f mm\n",
                held, c.worst_line_mm, c.worst_pair_mm);
    EXPECT_LT(c.worst_line_mm, 2.0) << held;
    EXPECT_LT(c.worst_pair_mm, 2.0) << held;
  }
}

TEST(StereoRealImages, CameraBTurned180DegreesIsCorrectedOrRefused) {
  REQUIRE_SAMPLES();
  const OpenCvReference& ref = Reference();
  CameraCalibrationSummary s;
  const CameraSetup got = CalibrateCameras(SampleViews(14), SampleOptions(), &s);
  // The trap: camera b's reference corners in either order triangulate the
  // reference board to well under a millimetre (the old check), while the
  // two orders put camera b some 250 mm apart.
  std::array<std::vector<cv::Point2f>, 2> c;
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat g = cv::imread(Sample(i == 0 ? "left" : "right", 1), cv::IMREAD_GRAYSCALE);
    ASSERT_TRUE(cv::findChessboardCorners(g, {kCols, kRows}, c[i]));
    cv::cornerSubPix(g, c[i], {5, 5}, {-1, -1},
                     {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4});
  }
  std::vector<cv::Point3f> board;
  for (int y = 0; y < kRows; ++y) {
    for (int x = 0; x < kCols; ++x) board.emplace_back(x * kSquareMm, y * kSquareMm, 0.f);
  }
  std::array<double, 2> baseline{0, 0}, rms_mm{0, 0};
  std::array<Vec3, 2> centre_b;
  for (int order = 0; order < 2; ++order) {
    std::vector<cv::Point2f> b = c[1];
    if (order == 1) std::reverse(b.begin(), b.end());
    CameraSetup trial = got;
    CameraModel& cam = trial.cameras[1];
    cv::Mat k, d(cam.distortion, true), rvec, tvec, r;
    cv::eigen2cv(cam.camera_matrix, k);
    cv::solvePnP(board, b, k, d, rvec, tvec);
    cv::Rodrigues(rvec, r);
    cv::cv2eigen(r, cam.rotation);
    cv::cv2eigen(tvec, cam.translation_mm);
    baseline[order] = (cam.CentreMm() - trial.cameras[0].CentreMm()).norm();
    centre_b[static_cast<std::size_t>(order)] = cam.CentreMm();
    double sq = 0;
    for (std::size_t j = 0; j < board.size(); ++j) {
      Vec3 p;
      ASSERT_TRUE(Triangulate(trial, {c[0][j].x, c[0][j].y}, {b[j].x, b[j].y}, &p, nullptr));
      sq += (p - Vec3(board[j].x, board[j].y, 0)).squaredNorm();
    }
    rms_mm[order] = std::sqrt(sq / static_cast<double>(board.size()));
  }
  std::printf(
      "[ trap ] camera b's pose from its reference corners alone, as found: centre (%.1f, %.1f, "
      "%.1f) mm, baseline %.1f mm, reference rms %.3f mm; reversed: centre (%.1f, %.1f, %.1f) mm, "
      "%.1f mm, %.3f mm\n",
      centre_b[0][0], centre_b[0][1], centre_b[0][2], baseline[0], rms_mm[0], centre_b[1][0],
      centre_b[1][1], centre_b[1][2], baseline[1], rms_mm[1]);
  EXPECT_LT(std::max(rms_mm[0], rms_mm[1]), 1.0);
  EXPECT_GT(std::abs(baseline[0] - baseline[1]), 100.0);
  // softik takes the order that agrees with OpenCV's stereo fit.
  EXPECT_NEAR(s.baseline_mm, ref.baseline_mm, 3.0);
  EXPECT_LT(s.centre_disagreement_mm, 5.0);

  // Either means decides alone: the squares' colours with the reference pair
  // only, the pairs' relative poses without colours.
  CameraCalibrationSummary by_colour, by_pose;
  CalibrateCameras(SampleViews(0), SampleOptions(), &by_colour);
  EXPECT_EQ(by_colour.order_by, "square colours");
  EXPECT_NEAR(by_colour.baseline_mm, ref.baseline_mm, 3.0);
  CameraCalibrationOptions no_colours = SampleOptions();
  no_colours.use_square_colours = false;
  CalibrateCameras(SampleViews(14), no_colours, &by_pose);
  EXPECT_EQ(by_pose.order_by, "paired poses");
  EXPECT_NEAR(by_pose.baseline_mm, ref.baseline_mm, 3.0);

  // Neither: the reference pair alone without colours is refused.
  try {
    CalibrateCameras(SampleViews(0), no_colours, nullptr);
    ADD_FAILURE() << "an ambiguous order was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("corner order is ambiguous"), std::string::npos)
        << e.what();
  }
  // A reference "pair" that is not one (camera b's view of another pose): its
  // relative pose disagrees with the other pairs'.
  CameraCalibrationViews wrong = SampleViews(14);
  wrong.reference[1] = Sample("right", 5);
  try {
    CalibrateCameras(wrong, SampleOptions(), nullptr);
    ADD_FAILURE() << "a mismatched reference pair was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("relative pose"), std::string::npos) << e.what();
  }
}

// OpenCV lists the sample's corners from the same end in both cameras. A
// camera (or a detector) that lists them from the other end is the case that
// fooled the old check: here camera b's corners are reversed in some pairs,
// the squares' colours following (BoardView::Reverse), and softik must
// reverse them back, find camera b where it is, or refuse.
TEST(StereoRealImages, CameraBCornersListedFromTheOtherEndAreReversedBackOrRefused) {
  REQUIRE_SAMPLES();
  const BoardViews found = FindBoards(SampleViews(14), SampleOptions());
  ASSERT_EQ(found.pairs.size(), 11u);
  ASSERT_TRUE(found.reference[1].has_value());
  EXPECT_NE(found.reference[0]->dark, 0) << "the colours of left01's squares are not read";
  EXPECT_NE(found.reference[1]->dark, 0) << "the colours of right01's squares are not read";
  CameraCalibrationSummary as_found;
  const CameraSetup want = CalibrateBoards(found, SampleOptions(), &as_found);
  EXPECT_EQ(as_found.reversed_b_pairs, 0);
  auto without_colours = [](BoardViews v) {
    for (auto* view : {&*v.reference[0], &*v.reference[1]}) view->dark = 0;
    for (auto& p : v.pairs) p[0].dark = p[1].dark = 0;
    return v;
  };
  CameraCalibrationOptions no_colours = SampleOptions();
  no_colours.use_square_colours = false;

  struct Case {
    const char* what;
    BoardViews views;
    CameraCalibrationOptions options;
    const char* order_by;
    int reversed;
  };
  std::vector<Case> cases;
  {
    BoardViews all = found;  // camera b upside down
    all.reference[1]->Reverse();
    for (auto& p : all.pairs) p[1].Reverse();
    cases.push_back({"every pair, colours and poses", all, SampleOptions(),
                     "square colours and paired poses", 12});
    BoardViews some = found;
    some.reference[1]->Reverse();
    for (std::size_t k = 0; k < some.pairs.size(); k += 2) some.pairs[k][1].Reverse();
    cases.push_back(
        {"some pairs, poses alone", without_colours(some), no_colours, "paired poses", 7});
    BoardViews only = found;
    only.reference[1]->Reverse();
    only.pairs.clear();
    only.held_out.reset();
    cases.push_back({"reference pair, colours alone", only, SampleOptions(), "square colours", 1});
  }
  for (const Case& c : cases) {
    CameraCalibrationSummary s;
    CameraSetup got;
    try {
      got = CalibrateBoards(c.views, c.options, &s);
    } catch (const Error& e) {
      ADD_FAILURE() << c.what << ": " << e.what();
      continue;
    }
    std::printf("[ reversed, %s ] baseline %.2f mm, %d of %d pairs reversed by %s\n", c.what,
                s.baseline_mm, s.reversed_b_pairs, s.stereo_pairs, s.order_by.c_str());
    EXPECT_EQ(s.order_by, c.order_by) << c.what;
    EXPECT_EQ(s.reversed_b_pairs, c.reversed) << c.what;
    EXPECT_NEAR(s.baseline_mm, Reference().baseline_mm, 3.0) << c.what;
    const double tol_mm = c.views.pairs.empty() ? 3.0 : 1e-6;  // the same corners: the same fit
    EXPECT_LT((got.cameras[1].CentreMm() - want.cameras[1].CentreMm()).norm(), tol_mm) << c.what;
  }

  // Refused: colours that contradict the poses (one pair's colours misread),
  auto refused = [](const BoardViews& v, const CameraCalibrationOptions& o, const char* why) {
    try {
      CalibrateBoards(v, o, nullptr);
      ADD_FAILURE() << "accepted; expected: " << why;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  BoardViews misread = found;
  std::reverse(misread.pairs[4][1].corners.begin(), misread.pairs[4][1].corners.end());
  refused(misread, SampleOptions(), "the squares' colours and the pairs' relative poses disagree");
  // and the reference pair alone with nothing to tell the orders apart.
  BoardViews alone = without_colours(found);
  alone.pairs.clear();
  alone.held_out.reset();
  refused(alone, no_colours, "corner order is ambiguous");
  alone.reference[1]->Reverse();
  refused(alone, no_colours, "corner order is ambiguous");
}

// Draws the marker (a 4 mm green disc) at rig point `p` as `cam` sees it.
void DrawMarker(cv::Mat* img, const CameraModel& cam, const Vec3& p) {
  const Eigen::Vector2d px = ProjectPoint(cam, p);
  const double depth = (cam.rotation * p + cam.translation_mm).z();
  const double r_px = 4.0 * cam.camera_matrix(0, 0) / depth;
  constexpr int kShift = 8;
  cv::circle(*img,
             cv::Point(static_cast<int>(std::lround(px.x() * (1 << kShift))),
                       static_cast<int>(std::lround(px.y() * (1 << kShift)))),
             static_cast<int>(std::lround(r_px * (1 << kShift))), cv::Scalar(40, 200, 40),
             cv::FILLED, cv::LINE_AA, kShift);
}

TEST(StereoRealImages, CliCalibratesAndTracksMarkersRenderedIntoTheSamplesWithinAMillimetre) {
  REQUIRE_SAMPLES();
  ScratchDir dir;
  std::string a_list, b_list;
  for (int k : kPairs) {
    a_list += " " + Sample("left", k);
    b_list += " " + Sample("right", k);
  }
  const std::string common = " --reference-a " + Sample("left", 1) + " --reference-b " +
                             Sample("right", 1) + " --board 9x6 --square-mm 25";
  RunResult r = RunSoftik("cameras calibrate --images-a" + a_list + " --images-b" + b_list +
                              common + " --out cameras.yml --json",
                          dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["baseline_mm"].get<double>(), Reference().baseline_mm, 3.0);
  EXPECT_EQ(j["stereo_pairs"].get<int>(), 12);
  EXPECT_LT(j["stereo_rms_px"].get<double>(), 0.5);
  EXPECT_NE(j["held_out"]["a"].get<std::string>().find("left14"), std::string::npos);
  EXPECT_LT(j["held_out"]["error_mm"].get<double>(), 2.0);
  const CameraSetup setup = ReadCameras(dir / "cameras.yml");

  // Markers at known points in front of the board, drawn into the sample
  // images (grey, so nothing else is green) with the calibrated cameras.
  const std::vector<Vec3> points{{100, 60, -40}, {30, 20, -100}, {170, 110, -10}, {80, 90, -150}};
  const std::vector<int> backgrounds{2, 5, 9, 13};
  double worst = 0;
  for (std::size_t n = 0; n < points.size(); ++n) {
    for (std::size_t i = 0; i < 2; ++i) {
      cv::Mat img = cv::imread(Sample(i == 0 ? "left" : "right", backgrounds[n]), cv::IMREAD_COLOR);
      const Eigen::Vector2d px = ProjectPoint(setup.cameras[i], points[n]);
      ASSERT_TRUE(px.x() > 20 && px.y() > 20 && px.x() < img.cols - 20 && px.y() < img.rows - 20)
          << points[n].transpose() << " leaves camera " << i << "'s view";
      DrawMarker(&img, setup.cameras[i], points[n]);
      cv::imwrite(dir / (i == 0 ? "a.png" : "b.png"), img);
    }
    r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b b.png --json", dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto t = nlohmann::json::parse(r.out);
    ASSERT_EQ(t["status"], "ok");
    const Vec3 got(t["x_mm"].get<double>(), t["y_mm"].get<double>(), t["z_mm"].get<double>());
    const double e = (got - points[n]).norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, 1.0) << points[n].transpose() << " tracked at " << got.transpose();
  }
  std::printf("[ tracker ] markers in the sample images: worst error %.3f mm over %zu points\n",
              worst, points.size());
  // Hidden in one view (behind a grey card drawn over it, or not in the
  // image at all): "not found", never a point.
  for (std::size_t hidden = 0; hidden < 2; ++hidden) {
    for (bool card : {true, false}) {
      for (std::size_t i = 0; i < 2; ++i) {
        cv::Mat img = cv::imread(Sample(i == 0 ? "left" : "right", 5), cv::IMREAD_COLOR);
        if (i != hidden || card) DrawMarker(&img, setup.cameras[i], points[0]);
        if (i == hidden && card) {
          const Eigen::Vector2d px = ProjectPoint(setup.cameras[i], points[0]);
          const cv::Point c(static_cast<int>(px.x()), static_cast<int>(px.y()));
          cv::rectangle(img, c - cv::Point(25, 25), c + cv::Point(25, 25),
                        cv::Scalar(128, 128, 128), cv::FILLED);
        }
        cv::imwrite(dir / (i == 0 ? "a.png" : "b.png"), img);
      }
      const std::string want =
          std::string("camera ") + (hidden == 0 ? "a" : "b") + ": marker not found";
      r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b b.png --json", dir.path());
      EXPECT_EQ(r.status, 1) << want;
      const auto t = nlohmann::json::parse(r.out);
      EXPECT_EQ(t["status"], "missing") << want;
      EXPECT_FALSE(t.contains("x_mm")) << want;
      EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
      r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b b.png", dir.path());
      EXPECT_EQ(r.status, 1) << want;
      EXPECT_EQ(r.out, "") << want;
      EXPECT_EQ(r.err, "softik: error: cameras track: " + want + "\n");
    }
  }

  // Pairs given out of step: refused with exit 2, nothing written.
  r = RunSoftik("cameras calibrate --images-a " + Sample("left", 3) + " " + Sample("left", 5) +
                    " " + Sample("left", 7) + " " + Sample("left", 9) + " --images-b " +
                    Sample("right", 5) + " " + Sample("right", 3) + " " + Sample("right", 7) + " " +
                    Sample("right", 9) + common + " --out bad.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("relative pose"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--unpaired"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.yml"));
  // Lists that cannot be pairs.
  r = RunSoftik("cameras calibrate --images-a " + Sample("left", 3) + " --images-b " +
                    Sample("right", 3) + " " + Sample("right", 5) + common + " --out bad.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--unpaired"), std::string::npos) << r.err;
}

// The summary `softik cameras calibrate` prints, and what it refuses: a
// held-out pair whose board does not triangulate to the board's geometry,
// and a camera b order that nothing in the images decides.
TEST(StereoRealImages, CliSummaryReportsTheChecksAndRefusesWhatDisagreesOrStaysAmbiguous) {
  REQUIRE_SAMPLES();
  ScratchDir dir;
  std::string a_list, b_list;
  for (int k : kPairs) {
    a_list += " " + Sample("left", k);
    b_list += " " + Sample("right", k);
  }
  const std::string boards = " --board 9x6 --square-mm 25";
  const std::string all = " --images-a" + a_list + " --images-b" + b_list + boards;
  const std::string reference =
      " --reference-a " + Sample("left", 1) + " --reference-b " + Sample("right", 1);
  RunResult r = RunSoftik("cameras calibrate" + all + reference + " --out cameras.yml", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  std::printf("[ cli ] summary:\n%s", r.out.c_str());
  auto number_after = [&](const std::string& text, const std::string& key) {
    const std::size_t at = text.find(key);
    EXPECT_NE(at, std::string::npos) << "'" << key << "' not in:\n" << text;
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size()));
  };
  const std::string stereo_line = r.out.substr(r.out.find("stereo: "));
  EXPECT_NEAR(number_after(stereo_line, "reprojection "), 0.22, 0.1);
  EXPECT_NEAR(number_after(stereo_line, "baseline "), Reference().baseline_mm, 3.0);
  EXPECT_EQ(number_after(stereo_line, "stereo: "), 12);
  const std::string held_line = r.out.substr(r.out.find("held-out pair "));
  EXPECT_NE(held_line.find("left14.jpg"), std::string::npos) << held_line;
  EXPECT_NEAR(number_after(held_line, "rows "), 200.0, 2.0);
  EXPECT_NEAR(number_after(held_line, "(board "), 200.0, 1e-9);
  EXPECT_NEAR(number_after(held_line, "columns "), 125.0, 2.0);
  EXPECT_NE(held_line.find(" mm (board 125.00)"), std::string::npos) << held_line;
  EXPECT_NE(stereo_line.find(" px (limit 1.000)"), std::string::npos) << stereo_line;
  EXPECT_NE(held_line.find(" mm (limit 2.00)"), std::string::npos) << held_line;
  EXPECT_NE(r.out.find("wrote cameras.yml"), std::string::npos) << r.out;

  // The same figures against tighter limits: refused, one line, exit 2,
  // nothing written.
  r = RunSoftik("cameras calibrate" + all + reference + " --max-stereo-rms-px 0.1 --out tight.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("the stereo reprojection error over the 12 pairs is 0.2"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("limit 0.100 px"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.out, "");
  r = RunSoftik("cameras calibrate" + all + reference + " --max-board-error-mm 0.1 --out tight.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("left14.jpg: held-out pair triangulated to rows"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("limit 0.10 mm"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "tight.yml"));
  r = RunSoftik("cameras calibrate" + all + reference + " --max-stereo-rms-px 0 --out tight.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("limits must be > 0"), std::string::npos) << r.err;

  // Pairs in which only one camera sees the board: each camera has its
  // views for the intrinsics, but no pair besides the reference checks the
  // relative pose: refused, unless the images are declared unpaired.
  {
    const cv::Mat grey(cv::imread(Sample("left", 2)).size(), CV_8UC3, cv::Scalar(128, 128, 128));
    ASSERT_TRUE(cv::imwrite(dir / "grey.png", grey));
    std::string a_half, b_half;
    for (int k : {2, 3, 4, 5, 6, 7}) {
      a_half += k < 5 ? " grey.png" : " " + Sample("left", k);
      b_half += k < 5 ? " " + Sample("right", k) : " grey.png";
    }
    const std::string half = " --images-a" + a_half + " --images-b" + b_half + boards + reference;
    r = RunSoftik("cameras calibrate" + half + " --out half.yml", dir.path());
    EXPECT_EQ(r.status, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("none of the 6 stereo pairs besides the reference shows the board to "
                         "both cameras"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "half.yml"));
    r = RunSoftik("cameras calibrate --unpaired" + half + " --out half.yml", dir.path());
    EXPECT_EQ(r.status, 0) << r.err;
  }

  // Unpaired images: the reference pair alone gives the relative pose, and
  // the summary says that no board was held out.
  r = RunSoftik("cameras calibrate --unpaired" + all + reference + " --out unpaired.yml --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  {
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["stereo_pairs"].get<int>(), 1);
    EXPECT_TRUE(j["held_out"].is_null());
    EXPECT_EQ(j["order_by"].get<std::string>(), "square colours");
    EXPECT_NEAR(j["baseline_mm"].get<double>(), Reference().baseline_mm, 3.0);
    EXPECT_DOUBLE_EQ(j["max_stereo_rms_px"].get<double>(), 1.0);
  }
  r = RunSoftik("cameras calibrate --unpaired" + all + reference + " --out unpaired.yml",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("held-out pair: none"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stereo: 1 pair (0 skipped)"), std::string::npos) << r.out;
  r = RunSoftik("cameras calibrate --unpaired" + all + reference + " --held-out " +
                    Sample("left", 3) + " " + Sample("right", 3) + " --out held.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--held-out: needs paired images"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "held.yml"));

  // Camera b's held-out image shifted 8 px sideways: the rays still meet
  // (the shift runs nearly along the epipolar lines), but at the wrong
  // depth, so the board's rows and columns come out several percent off.
  {
    const cv::Mat b = cv::imread(Sample("right", 3), cv::IMREAD_GRAYSCALE);
    cv::Mat shifted;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 8, 0, 1, 0);
    cv::warpAffine(b, shifted, m, b.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    ASSERT_TRUE(cv::imwrite(dir / "right03_shifted.png", shifted));
  }
  r = RunSoftik("cameras calibrate" + all + reference + " --held-out " + Sample("left", 3) +
                    " right03_shifted.png --out shifted.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("left03.jpg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("held-out pair triangulated to rows"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "shifted.yml"));
  // The same pair unshifted passes.
  r = RunSoftik("cameras calibrate" + all + reference + " --held-out " + Sample("left", 3) + " " +
                    Sample("right", 3) + " --out unshifted.yml",
                dir.path());
  EXPECT_EQ(r.status, 0) << r.err;

  // The reference pair at a tenth of its contrast: the board is still found,
  // its squares' colours are not read. Without other pairs (--unpaired)
  // nothing tells camera b's two corner orders apart: refused, nothing
  // written. With the paired views the pairs' relative poses decide.
  for (std::size_t i = 0; i < 2; ++i) {
    const cv::Mat g = cv::imread(Sample(i == 0 ? "left" : "right", 1), cv::IMREAD_GRAYSCALE);
    cv::Mat faint;
    g.convertTo(faint, CV_8U, 0.1, 100);
    cv::Mat found;
    ASSERT_TRUE(cv::findChessboardCorners(
        faint, {kCols, kRows}, found, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
        << "camera " << i;
    ASSERT_TRUE(cv::imwrite(dir / (i == 0 ? "faint_a.png" : "faint_b.png"), faint));
  }
  const std::string faint = " --reference-a faint_a.png --reference-b faint_b.png";
  r = RunSoftik("cameras calibrate --unpaired" + all + faint + " --out faint.yml", dir.path());
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("camera b's corner order is ambiguous"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("give paired views"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "faint.yml"));
  r = RunSoftik("cameras calibrate" + all + faint + " --out faint.yml --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["baseline_mm"].get<double>(), Reference().baseline_mm, 3.0);
  EXPECT_NE(j["order_by"].get<std::string>().find("paired poses"), std::string::npos)
      << j["order_by"];
}

// Camera b mounted upside down: every right image turned 180 degrees. The
// camera centres stay where they were (the image turns about the optical
// axis). Whichever end of the board OpenCV lists camera b's corners from in
// the turned images (OpenCV 4.6 keeps them matched to the board here),
// camera b must come out where it was through the CLI, and the held-out
// board at its size.
TEST(StereoRealImages, CliCameraBUpsideDownComesOutWhereItIs) {
  REQUIRE_SAMPLES();
  ScratchDir dir;
  std::string a_list, b_list, b_turned;
  for (int k : kPairs) {
    a_list += " " + Sample("left", k);
    b_list += " " + Sample("right", k);
    cv::Mat turned;
    cv::rotate(cv::imread(Sample("right", k), cv::IMREAD_GRAYSCALE), turned, cv::ROTATE_180);
    char name[32];
    std::snprintf(name, sizeof name, "right%02d_turned.png", k);
    ASSERT_TRUE(cv::imwrite(dir / name, turned));
    b_turned += std::string(" ") + name;
  }
  const std::string common = " --reference-a " + Sample("left", 1) +
                             " --board 9x6 --square-mm 25 --json --out cameras.yml";
  RunResult r = RunSoftik("cameras calibrate --images-a" + a_list + " --images-b" + b_list +
                              common + " --reference-b " + Sample("right", 1),
                          dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto upright = nlohmann::json::parse(r.out);
  r = RunSoftik("cameras calibrate --images-a" + a_list + " --images-b" + b_turned + common +
                    " --reference-b right01_turned.png",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto turned = nlohmann::json::parse(r.out);
  std::printf("[ upside down ] baseline %.2f mm (upright %.2f), %d of %d pairs reversed by %s\n",
              turned["baseline_mm"].get<double>(), upright["baseline_mm"].get<double>(),
              turned["reversed_b_pairs"].get<int>(), turned["stereo_pairs"].get<int>(),
              turned["order_by"].get<std::string>().c_str());
  EXPECT_EQ(upright["reversed_b_pairs"].get<int>(), 0);
  EXPECT_NEAR(turned["baseline_mm"].get<double>(), Reference().baseline_mm, 3.0);
  EXPECT_LT(turned["stereo_rms_px"].get<double>(), 0.5);
  Vec3 up_b, turned_b;
  for (int i = 0; i < 3; ++i) {
    up_b[i] = upright["centre_b_mm"][i].get<double>();
    turned_b[i] = turned["centre_b_mm"][i].get<double>();
  }
  EXPECT_LT((turned_b - up_b).norm(), 3.0) << turned_b.transpose() << " vs " << up_b.transpose();
  ASSERT_TRUE(turned["held_out"].is_object());
  EXPECT_NE(turned["held_out"]["a"].get<std::string>().find("left14"), std::string::npos);
  EXPECT_LT(turned["held_out"]["error_mm"].get<double>(), 2.0);
}

}  // namespace
}  // namespace softik::testing
