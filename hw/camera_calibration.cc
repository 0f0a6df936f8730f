// CalibrateBoards (hw/cameras.h) as named steps: the intrinsics, the stereo
// pairs' relative poses, camera b's order (camera_order.cc), the stereo fit,
// the cameras' poses in the rig frame, and the checks of the reference and
// held-out pairs.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "hw/cameras.h"
#include "hw/internal/camera_cv.h"
#include "hw/internal/camera_order.h"

namespace softik {

using camera_internal::DistortionMat;
using camera_internal::PairPoses;
using camera_internal::Pose;
using camera_internal::ToCv;

CameraSetup CalibrateCameras(const CameraCalibrationViews& views,
                             const CameraCalibrationOptions& options,
                             CameraCalibrationSummary* summary) {
  return CalibrateBoards(FindBoards(views, options), options, summary);
}

namespace {

// A board found in one image, as OpenCV takes it: its corners in OpenCV's
// order, and which of the two checker parities of the inner squares is dark
// (+1: the squares whose row + column is even; -1: odd; 0: undecided).
struct Detected {
  std::vector<cv::Point2f> corners;
  int dark = 0;
};

void Reverse(Detected* d) {
  std::reverse(d->corners.begin(), d->corners.end());
  d->dark = -d->dark;  // 0 stays 0; a symmetric board never decides
}

Detected FromView(const BoardView& v) {
  Detected d;
  for (const Eigen::Vector2d& c : v.corners) {
    d.corners.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  }
  d.dark = v.dark;
  return d;
}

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

// The board's inner corners: on the board (mm, row by row from the first)
// and in the rig frame (where the reference views show them).
struct Board {
  std::vector<cv::Point3f> points;
  Mat3 rig_from_board;
  std::vector<Vec3> in_rig;

  // Throws an input Error naming the image of a view with another number of corners.
  void CheckCount(const BoardView& v) const {
    if (v.corners.size() != points.size()) {
      throw InputError("cameras calibrate: " + v.image + ": " + std::to_string(v.corners.size()) +
                       " corners where the board has " + std::to_string(points.size()));
    }
  }
};

Board MakeBoard(const CameraCalibrationOptions& options) {
  Board b;
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.cols; ++c) {
      b.points.emplace_back(static_cast<float>(c * options.square_mm),
                            static_cast<float>(r * options.square_mm), 0.f);
    }
  }
  const Vec3 ex = options.x_axis.normalized();
  const Vec3 ey = (options.y_axis - options.y_axis.dot(ex) * ex).normalized();
  b.rig_from_board << ex, ey, ex.cross(ey);
  for (const auto& p : b.points)
    b.in_rig.push_back(options.origin_mm + b.rig_from_board * Vec3(p.x, p.y, 0));
  return b;
}

// Each camera's intrinsics from its views (cv::calibrateCamera) into
// *setup, and the corners of its reference view, camera a's reversed when
// the options say so. Throws an input Error when fewer than 3 views of a
// camera show the board, or its reference view does not.
std::array<Detected, 2> CalibrateIntrinsics(const BoardViews& views,
                                            const CameraCalibrationOptions& options,
                                            const Board& board, CameraSetup* setup,
                                            CameraCalibrationSummary* s) {
  std::array<Detected, 2> reference;
  for (std::size_t i = 0; i < 2; ++i) {
    const char* name = i == 0 ? "a" : "b";
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    for (const BoardView& v : views.intrinsics[i]) {
      board.CheckCount(v);
      obj.push_back(board.points);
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
    s->rms_px[i] = cv::calibrateCamera(obj, img, size, k, d, rvecs, tvecs, cv::CALIB_FIX_K3);
    s->views_used[i] = static_cast<int>(obj.size());
    CameraModel& cam = setup->cameras[i];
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
    board.CheckCount(*views.reference[i]);
    reference[i] = FromView(*views.reference[i]);
  }
  if (options.reverse_a) Reverse(&reference[0]);
  return reference;
}

// The stereo pairs, the reference first: each pair's boards (camera a's,
// camera b's) and relative poses.
struct StereoPairs {
  std::vector<std::array<Detected, 2>> boards;
  std::vector<PairPoses> poses;
};

// Camera a's corners in each pair are put in the reference's order where
// the colours tell (the relative pose does not depend on it, the pairs'
// listing does).
StereoPairs MakePairs(const BoardViews& views, const std::array<Detected, 2>& reference,
                      const Board& board, const CameraSetup& setup) {
  StereoPairs pv;
  pv.boards.push_back(reference);
  pv.poses.push_back({views.reference[0]->image, {}, -1});
  for (const auto& p : views.pairs) {
    board.CheckCount(p[0]);
    board.CheckCount(p[1]);
    pv.boards.push_back({FromView(p[0]), FromView(p[1])});
    pv.poses.push_back({p[0].image, {}, -1});
    Detected& a = pv.boards.back()[0];
    if (a.dark != 0 && reference[0].dark != 0 && a.dark != reference[0].dark) Reverse(&a);
  }
  for (std::size_t k = 0; k < pv.boards.size(); ++k) {
    const Detected& a = pv.boards[k][0];
    const Detected& b = pv.boards[k][1];
    PairPoses& v = pv.poses[k];
    if (a.dark != 0 && b.dark != 0) v.colour_flip = a.dark != b.dark ? 1 : 0;
    const Pose pa = SolvePose(board.points, a.corners, setup.cameras[0]);
    Detected reversed = b;
    Reverse(&reversed);
    v.rel[0] = Relative(pa, SolvePose(board.points, b.corners, setup.cameras[1]));
    v.rel[1] = Relative(pa, SolvePose(board.points, reversed.corners, setup.cameras[1]));
  }
  return pv;
}

// The relative pose over all pairs (camera b's corners in camera a's
// order), by cv::stereoCalibrate. Throws an input Error when its
// reprojection error, or a pair's own relative pose, exceeds the limits.
Pose FitStereo(const StereoPairs& pv, const std::vector<int>& flip, const Board& board,
               const BoardViews& views, const CameraSetup& setup,
               const CameraCalibrationOptions& options, CameraCalibrationSummary* s) {
  std::vector<std::vector<cv::Point3f>> obj(pv.boards.size(), board.points);
  std::vector<std::vector<cv::Point2f>> img_a, img_b;
  for (const std::array<Detected, 2>& v : pv.boards) {
    img_a.push_back(v[0].corners);
    img_b.push_back(v[1].corners);
  }
  cv::Mat ka = ToCv(setup.cameras[0].camera_matrix), da = DistortionMat(setup.cameras[0]);
  cv::Mat kb = ToCv(setup.cameras[1].camera_matrix), db = DistortionMat(setup.cameras[1]);
  cv::Mat r_ba, t_ba, e, f;
  s->stereo_rms_px = cv::stereoCalibrate(
      obj, img_a, img_b, ka, da, kb, db, cv::Size(views.size_px[0][0], views.size_px[0][1]), r_ba,
      t_ba, e, f, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  s->stereo_pairs = static_cast<int>(pv.boards.size());
  Pose fit;
  r_ba.convertTo(r_ba, CV_64F);
  t_ba.convertTo(t_ba, CV_64F);
  cv::cv2eigen(r_ba, fit.r);
  cv::cv2eigen(t_ba, fit.t);
  s->baseline_mm = fit.t.norm();
  char num[200];
  if (!(s->stereo_rms_px <= options.max_stereo_rms_px)) {
    std::snprintf(num, sizeof num, "%.3f px, limit %.3f px", s->stereo_rms_px,
                  options.max_stereo_rms_px);
    throw InputError(std::string("cameras calibrate: the stereo reprojection error over the ") +
                     std::to_string(pv.boards.size()) + " pairs is " + num +
                     ": blurred or mismatched pairs, or a camera moved");
  }
  for (std::size_t k = 0; k < pv.poses.size(); ++k) {
    double deg, mm;
    const double d = camera_internal::PoseOffset(pv.poses[k].rel[static_cast<std::size_t>(flip[k])],
                                                 fit, options, &deg, &mm);
    s->pair_rotation_deg = std::max(s->pair_rotation_deg, deg);
    s->pair_translation_mm = std::max(s->pair_translation_mm, mm);
    if (d > 1) {
      std::snprintf(
          num, sizeof num, "%.2f deg, %.1f mm (limits %.2f deg, %.1f%% of the %.1f mm baseline)",
          deg, mm, options.max_pair_rotation_deg, options.max_pair_translation_pct, s->baseline_mm);
      throw InputError("cameras calibrate: the pair of " + pv.poses[k].name +
                       " disagrees with the stereo fit by " + num +
                       ": did a camera move, or is it not a pair taken together?");
    }
  }
  return fit;
}

// Poses in the rig frame: camera a's from the reference view, camera b's
// through the stereo fit.
void PlaceCameras(const Detected& reference_a, const Pose& fit, const Board& board,
                  const CameraCalibrationOptions& options, CameraSetup* setup) {
  const Pose pa = SolvePose(board.points, reference_a.corners, setup->cameras[0]);
  CameraModel& a = setup->cameras[0];
  a.rotation = pa.r * board.rig_from_board.transpose();
  a.translation_mm = pa.t - a.rotation * options.origin_mm;
  CameraModel& b = setup->cameras[1];
  b.rotation = fit.r * a.rotation;
  b.translation_mm = fit.r * a.translation_mm + fit.t;
  // Orthonormalise against rounding.
  const Eigen::JacobiSVD<Mat3> svd(b.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  b.rotation = svd.matrixU() * svd.matrixV().transpose();
}

// The reference pair (camera b's corners in camera a's order) against the
// board's known pose: each camera's reprojection of the corners, camera b's
// centre by its own view against the fit's, the corners triangulated.
// Throws an input Error when camera b's centre is beyond the limit or the
// corners do not triangulate.
void CheckReference(const std::array<Detected, 2>& ref, const Board& board,
                    const CameraSetup& setup, const CameraCalibrationOptions& options,
                    CameraCalibrationSummary* s) {
  for (std::size_t i = 0; i < 2; ++i) {
    double sq = 0;
    for (std::size_t j = 0; j < board.points.size(); ++j) {
      const cv::Point2f& c = ref[i].corners[j];
      sq += (ProjectPoint(setup.cameras[i], board.in_rig[j]) - Eigen::Vector2d(c.x, c.y))
                .squaredNorm();
    }
    s->reference_rms_px[i] = std::sqrt(sq / static_cast<double>(board.points.size()));
  }
  {
    const Pose pb = SolvePose(board.points, ref[1].corners, setup.cameras[1]);
    const Vec3 own = options.origin_mm + board.rig_from_board * (-pb.r.transpose() * pb.t);
    s->centre_disagreement_mm = (own - setup.cameras[1].CentreMm()).norm();
    if (!(s->centre_disagreement_mm <= options.max_centre_disagreement_mm)) {
      char num[200];
      std::snprintf(num, sizeof num, "%.1f mm from where the stereo fit puts it (limit %.1f mm)",
                    s->centre_disagreement_mm, options.max_centre_disagreement_mm);
      throw InputError("cameras calibrate: camera b's reference view places camera b " +
                       std::string(num) + ": was the board moved between the reference images?");
    }
  }
  double sq = 0;
  for (std::size_t j = 0; j < board.points.size(); ++j) {
    Vec3 p;
    const cv::Point2f& ca = ref[0].corners[j];
    const cv::Point2f& cb = ref[1].corners[j];
    if (!Triangulate(setup, Eigen::Vector2d(ca.x, ca.y), Eigen::Vector2d(cb.x, cb.y), &p,
                     nullptr)) {
      throw InputError(
          "cameras calibrate: the reference corners do not triangulate in front of "
          "both cameras");
    }
    sq += (p - board.in_rig[j]).squaredNorm();
  }
  s->stereo_rms_mm = std::sqrt(sq / static_cast<double>(board.points.size()));
}

// The held-out pair: its corners triangulated, camera b's in the order whose
// corners meet camera a's, the board's rows and columns measured. Throws an
// input Error naming camera a's image when the corners do not triangulate,
// the squares' colours contradict the order, or the lengths are off by more
// than the limit.
void CheckHeldOut(const std::array<BoardView, 2>& held, const Board& board,
                  const CameraSetup& setup, const CameraCalibrationOptions& options,
                  CameraCalibrationSummary* s) {
  const std::array<Detected, 2> h{FromView(held[0]), FromView(held[1])};
  const std::string& held_name = held[0].image;
  board.CheckCount(held[0]);
  board.CheckCount(held[1]);
  const std::size_t n = board.points.size();
  std::array<std::vector<Vec3>, 2> points;
  std::array<double, 2> rms{std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity()};
  std::array<double, 2> worst{0, 0};
  for (std::size_t order = 0; order < 2; ++order) {
    Detected b = h[1];
    if (order == 1) Reverse(&b);
    double sq = 0;
    bool ok = true;
    for (std::size_t j = 0; j < n && ok; ++j) {
      Vec3 p;
      double px = 0;
      ok = Triangulate(setup, Eigen::Vector2d(h[0].corners[j].x, h[0].corners[j].y),
                       Eigen::Vector2d(b.corners[j].x, b.corners[j].y), &p, &px);
      points[order].push_back(p);
      sq += px * px;
      worst[order] = std::max(worst[order], px);
    }
    if (ok) rms[order] = std::sqrt(sq / static_cast<double>(n));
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
    worst_err = std::max(worst_err, std::abs(len - s->board_row_mm));
  }
  for (int c = 0; c < options.cols; ++c) {
    const double len = (at(options.rows - 1, c) - at(0, c)).norm();
    col_sum += len;
    worst_err = std::max(worst_err, std::abs(len - s->board_col_mm));
  }
  s->held_out = true;
  s->held_out_name = held_name;
  s->held_out_row_mm = row_sum / options.rows;
  s->held_out_col_mm = col_sum / options.cols;
  s->held_out_error_mm = worst_err;
  s->held_out_reprojection_px = worst[order];
  if (!(worst_err <= options.max_board_error_mm)) {
    char num[200];
    std::snprintf(num, sizeof num,
                  "rows %.2f mm and columns %.2f mm against the board's %.2f and %.2f (worst "
                  "%.2f mm, limit %.2f mm)",
                  s->held_out_row_mm, s->held_out_col_mm, s->board_row_mm, s->board_col_mm,
                  worst_err, options.max_board_error_mm);
    throw FileError(held_name, 0, 0,
                    std::string("held-out pair triangulated to ") + num +
                        ": check --square-mm and the board's flatness, or give more varied views");
  }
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
  const Board board = MakeBoard(options);

  CameraSetup setup;
  const std::array<Detected, 2> reference = CalibrateIntrinsics(views, options, board, &setup, &s);
  if (views.pairs.empty() && !views.held_out && views.pairs_skipped > 0) {
    throw InputError("cameras calibrate: none of the " + std::to_string(views.pairs_skipped) +
                     " stereo pairs besides the reference shows the board to both cameras: "
                     "nothing checks the cameras' relative pose (retake the pairs with the board "
                     "in both views, or add --unpaired)");
  }
  StereoPairs pairs = MakePairs(views, reference, board, setup);
  const std::vector<int> flip = camera_internal::OrderCameraB(pairs.poses, options, &s.order_by);
  for (std::size_t k = 0; k < pairs.boards.size(); ++k) {
    if (flip[k]) {
      Reverse(&pairs.boards[k][1]);
      ++s.reversed_b_pairs;
    }
  }
  const Pose fit = FitStereo(pairs, flip, board, views, setup, options, &s);
  PlaceCameras(reference[0], fit, board, options, &setup);
  CheckReference(pairs.boards[0], board, setup, options, &s);
  if (views.held_out) CheckHeldOut(*views.held_out, board, setup, options, &s);

  for (std::size_t i = 0; i < 2; ++i) s.centres_mm[i] = setup.cameras[i].CentreMm();
  if (!setup.IsValid(&why)) throw RuntimeError("cameras calibrate: " + why);
  if (summary) *summary = s;
  return setup;
}

}  // namespace softik
