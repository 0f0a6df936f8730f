// The real rig's commands (hw/README_real_rig.md): `softik cameras calibrate`
// and `softik cameras track` for the stereo cameras, `softik import tracker`
// for tables exported by Tracker, and `softik rig check` for a first look at
// a rig (serial, exec or sim). Parsing and printing only.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_common.h"
#include "app/commands.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/cameras.h"
#include "hw/rig_factory.h"
#include "hw/stereo_tracker.h"
#include "hw/tracker_import.h"

namespace softik::app {
namespace {

// "X,Y,Z" -> a vector; an input Error naming `what` otherwise.
Vec3 ParseVec3(const std::string& text, const std::string& what) {
  Vec3 v;
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) throw InputError(what + ": expected X,Y,Z, got '" + text + "'");
    try {
      std::size_t used = 0;
      const std::string part = text.substr(pos, end - pos);
      v[i] = std::stod(part, &used);
      if (used != part.size() || !std::isfinite(v[i])) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw InputError(what + ": expected X,Y,Z, got '" + text + "'");
    }
    pos = end + 1;
  }
  return v;
}

// Files given, or every image in a directory given alone, sorted.
std::vector<std::string> ExpandImages(const std::vector<std::string>& args, const std::string& what) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(a, ec)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() &&
            (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
             ext == ".tiff")) {
          found.push_back(e.path().string());
        }
      }
      std::sort(found.begin(), found.end());
      if (found.empty()) throw InputError(what + ": no images in directory '" + a + "'");
      out.insert(out.end(), found.begin(), found.end());
    } else {
      out.push_back(a);
    }
  }
  return out;
}

struct CalibrateArgs {
  std::vector<std::string> images_a, images_b;
  std::string reference_a, reference_b, out;
  std::string board = "9x6";
  double square_mm = 20.0;
  std::string origin = "0,0,0", x_axis = "1,0,0", y_axis = "0,1,0";
  std::string source_a = "0", source_b = "1";
  double length_at_rest_mm = 0.0;
  bool reverse_a = false;
  bool unpaired = false;
  std::vector<std::string> held_out;
  double max_board_error_mm = 2.0;
  double max_stereo_rms_px = 1.0;
  bool json = false;
};

void RegisterCameras(CLI::App& app) {
  CLI::App* cameras = app.add_subcommand("cameras", "the real rig's stereo cameras");
  cameras->require_subcommand(1);

  auto c = std::make_shared<CalibrateArgs>();
  CLI::App* cal = cameras->add_subcommand(
      "calibrate", "calibrate both cameras from checkerboard images and write cameras.yml");
  cal->add_option("--images-a", c->images_a,
                  "camera a's board images (files, or one directory); the i-th with camera b's "
                  "i-th is a stereo pair")
      ->required();
  cal->add_option("--images-b", c->images_b, "camera b's board images (files, or one directory)")
      ->required();
  cal->add_flag("--unpaired", c->unpaired,
                "the images are not pairs taken together: the reference pair alone gives the "
                "cameras' relative pose, and no board is held out");
  cal->add_option("--held-out", c->held_out,
                  "A B: a pair kept out of the fit whose board is triangulated as a check "
                  "(default: the last pair whose board both cameras found)")
      ->expected(2);
  cal->add_option("--max-board-error-mm", c->max_board_error_mm,
                  "refuse when the held-out board's rows or columns are off by more, mm")
      ->capture_default_str();
  cal->add_option("--max-stereo-rms-px", c->max_stereo_rms_px,
                  "refuse when the stereo reprojection error over the pairs is larger, px")
      ->capture_default_str();
  cal->add_option("--reference-a", c->reference_a, "camera a's image of the board at its known pose")
      ->required();
  cal->add_option("--reference-b", c->reference_b, "camera b's image of the board at the same pose")
      ->required();
  cal->add_option("--out", c->out, "cameras file to write (cameras.yml)")->required();
  cal->add_option("--board", c->board, "inner corners COLSxROWS")->capture_default_str();
  cal->add_option("--square-mm", c->square_mm, "square size, mm")->capture_default_str();
  cal->add_option("--board-origin", c->origin, "reference pose: first inner corner X,Y,Z in mm (rig frame)")
      ->capture_default_str();
  cal->add_option("--board-x-axis", c->x_axis, "reference pose: direction along a row of corners")
      ->capture_default_str();
  cal->add_option("--board-y-axis", c->y_axis, "reference pose: direction down a column of corners")
      ->capture_default_str();
  cal->add_option("--source-a", c->source_a, "camera a's frames: device index, video or image pattern")
      ->capture_default_str();
  cal->add_option("--source-b", c->source_b, "camera b's frames")->capture_default_str();
  cal->add_option("--length-at-rest-mm", c->length_at_rest_mm,
                  "base-to-marker length at rest, stored for Table 1 (0: unknown)")
      ->capture_default_str();
  cal->add_flag("--reverse-a", c->reverse_a, "camera a found the reference corners from the far end");
  AddJsonFlag(cal, &c->json);
  cal->callback([c] {
    CameraCalibrationOptions o;
    const auto x = c->board.find('x');
    try {
      if (x == std::string::npos) throw std::invalid_argument(c->board);
      std::size_t u1 = 0, u2 = 0;
      o.cols = std::stoi(c->board.substr(0, x), &u1);
      o.rows = std::stoi(c->board.substr(x + 1), &u2);
      if (u1 != x || u2 != c->board.size() - x - 1) throw std::invalid_argument(c->board);
    } catch (const std::exception&) {
      throw InputError("--board: expected COLSxROWS inner corners like 9x6, got '" + c->board + "'");
    }
    o.square_mm = c->square_mm;
    o.origin_mm = ParseVec3(c->origin, "--board-origin");
    o.x_axis = ParseVec3(c->x_axis, "--board-x-axis");
    o.y_axis = ParseVec3(c->y_axis, "--board-y-axis");
    o.reverse_a = c->reverse_a;
    o.max_board_error_mm = c->max_board_error_mm;
    o.max_stereo_rms_px = c->max_stereo_rms_px;
    if (!(c->length_at_rest_mm >= 0)) throw InputError("--length-at-rest-mm must be >= 0");
    CameraCalibrationViews views;
    views.images[0] = ExpandImages(c->images_a, "--images-a");
    views.images[1] = ExpandImages(c->images_b, "--images-b");
    views.reference = {c->reference_a, c->reference_b};
    views.sources = {c->source_a, c->source_b};
    if (!c->unpaired) {
      if (views.images[0].size() != views.images[1].size()) {
        throw InputError("cameras calibrate: --images-a has " + std::to_string(views.images[0].size()) +
                         " images and --images-b " + std::to_string(views.images[1].size()) +
                         ": give stereo pairs (the same count, in the same order) or add --unpaired");
      }
      for (std::size_t i = 0; i < views.images[0].size(); ++i) {
        views.pairs.push_back({views.images[0][i], views.images[1][i]});
      }
    }
    if (!c->held_out.empty()) {
      if (c->unpaired) throw InputError("--held-out: needs paired images (drop --unpaired)");
      views.held_out = {c->held_out[0], c->held_out[1]};
    }
    CameraCalibrationSummary s;
    CameraSetup setup = CalibrateCameras(views, o, &s);
    setup.length_at_rest_mm = c->length_at_rest_mm;
    WriteCameras(c->out, setup);
    if (c->json) {
      nlohmann::ordered_json j;
      j["views_a"] = s.views_used[0];
      j["views_b"] = s.views_used[1];
      j["rms_px_a"] = JsonDouble(s.rms_px[0]);
      j["rms_px_b"] = JsonDouble(s.rms_px[1]);
      j["reference_rms_px_a"] = JsonDouble(s.reference_rms_px[0]);
      j["reference_rms_px_b"] = JsonDouble(s.reference_rms_px[1]);
      j["stereo_rms_mm"] = JsonDouble(s.stereo_rms_mm);
      for (int i = 0; i < 2; ++i) {
        const Vec3& p = s.centres_mm[static_cast<std::size_t>(i)];
        j[i == 0 ? "centre_a_mm" : "centre_b_mm"] = {p[0], p[1], p[2]};
      }
      j["stereo_pairs"] = s.stereo_pairs;
      j["pairs_skipped"] = s.pairs_skipped;
      j["stereo_rms_px"] = JsonDouble(s.stereo_rms_px);
      j["max_stereo_rms_px"] = JsonDouble(s.limit_stereo_rms_px);
      j["baseline_mm"] = JsonDouble(s.baseline_mm);
      j["pair_rotation_deg"] = JsonDouble(s.pair_rotation_deg);
      j["pair_translation_mm"] = JsonDouble(s.pair_translation_mm);
      j["centre_disagreement_mm"] = JsonDouble(s.centre_disagreement_mm);
      j["order_by"] = s.order_by;
      j["reversed_b_pairs"] = s.reversed_b_pairs;
      if (s.held_out) {
        j["held_out"] = {{"a", s.held_out_name},
                         {"row_mm", JsonDouble(s.held_out_row_mm)},
                         {"board_row_mm", JsonDouble(s.board_row_mm)},
                         {"col_mm", JsonDouble(s.held_out_col_mm)},
                         {"board_col_mm", JsonDouble(s.board_col_mm)},
                         {"error_mm", JsonDouble(s.held_out_error_mm)},
                         {"max_error_mm", JsonDouble(s.limit_board_error_mm)},
                         {"reprojection_px", JsonDouble(s.held_out_reprojection_px)}};
      } else {
        j["held_out"] = nullptr;
      }
      PrintJson(j);
    } else {
      std::cout << s.BriefReport() << "wrote " << c->out << "\n";
    }
  });

  struct TrackArgs {
    std::string cameras, a, b;
    bool json = false;
  };
  auto t = std::make_shared<TrackArgs>();
  CLI::App* track = cameras->add_subcommand("track", "find the tip in one image pair (a bench check)");
  track->add_option("--cameras", t->cameras, "cameras.yml")->required();
  track->add_option("--a", t->a, "camera a's image")->required();
  track->add_option("--b", t->b, "camera b's image")->required();
  AddJsonFlag(track, &t->json);
  track->callback([t] {
    const StereoTracker tracker(ReadCameras(t->cameras));
    const TrackResult r = tracker.Track(ReadImageBgr(t->a), ReadImageBgr(t->b));
    if (t->json) {
      nlohmann::ordered_json j;
      j["status"] = std::string(ToString(r.status));
      if (r.status == TrackStatus::kOk) {
        j["x_mm"] = r.tip_mm[0];
        j["y_mm"] = r.tip_mm[1];
        j["z_mm"] = r.tip_mm[2];
        j["reprojection_px"] = r.reprojection_px;
      } else {
        j["message"] = r.message;
      }
      PrintJson(j);
    }
    if (r.status != TrackStatus::kOk) throw RuntimeError("cameras track: " + r.message);
    if (!t->json) {
      std::printf("tip %.3f %.3f %.3f mm (reprojection %.3f px)\n", r.tip_mm[0], r.tip_mm[1],
                  r.tip_mm[2], r.reprojection_px);
    }
  });
}

struct ImportArgs {
  std::vector<std::string> views, axes;
  std::string pressures, out;
  std::string match = "time";
  double max_dt_s = 0.05;
  double scale_mm = 1.0;
  std::string origin = "0,0,0";
  std::string limits = "0:200";
};

void RegisterImport(CLI::App& app) {
  CLI::App* import = app.add_subcommand("import", "bring data from other tools into DATA.md's files");
  import->require_subcommand(1);
  auto a = std::make_shared<ImportArgs>();
  CLI::App* tracker = import->add_subcommand(
      "tracker", "merge Tracker's exported tables (one per camera view) with the commanded pressures");
  tracker->add_option("--view", a->views, "a table exported by Tracker, once per view")->required();
  tracker->add_option("--axes", a->axes,
                      "per view, the rig axes of Tracker's x and y (default: x,z then y,z)");
  tracker->add_option("--pressures", a->pressures,
                      "the commanded pressures: CSV with p1_kpa,p2_kpa,p3_kpa[,t_s][,rep]")
      ->required();
  tracker->add_option("--out", a->out, "samples file to write (CSV, DATA.md)")->required();
  tracker->add_option("--match", a->match, "time (nearest frame to t_s) | row (row i with row i)")
      ->capture_default_str();
  tracker->add_option("--max-dt-s", a->max_dt_s, "time matching: largest frame offset, s")
      ->capture_default_str();
  tracker->add_option("--scale-mm", a->scale_mm, "mm per Tracker unit (1000 if it exported metres)")
      ->capture_default_str();
  tracker->add_option("--origin-mm", a->origin, "the rig point X,Y,Z at Tracker's origin, mm")
      ->capture_default_str();
  AddLimitsOption(tracker, &a->limits);
  tracker->callback([a] {
    const PressureLimits limits = ParseLimits(a->limits, "--limits");
    std::vector<std::pair<std::string, std::string>> inputs = {{"--pressures", a->pressures}};
    for (const std::string& v : a->views) inputs.emplace_back("--view", v);
    CheckOutputFile("--out", a->out, inputs);
    TrackerImportOptions o;
    if (a->match == "time") {
      o.match = TrackerImportOptions::Match::kTime;
    } else if (a->match == "row") {
      o.match = TrackerImportOptions::Match::kRow;
    } else {
      throw InputError("--match: expected time or row, got '" + a->match + "'");
    }
    o.max_dt_s = a->max_dt_s;
    o.scale_to_mm = a->scale_mm;
    o.origin_mm = ParseVec3(a->origin, "--origin-mm");
    std::vector<std::string> axes = a->axes;
    if (axes.empty()) {
      const char* defaults[] = {"x,z", "y,z"};
      for (std::size_t i = 0; i < a->views.size() && i < 2; ++i) axes.emplace_back(defaults[i]);
    }
    if (axes.size() != a->views.size()) {
      throw InputError("--axes: give one per --view (" + std::to_string(a->views.size()) + ")");
    }
    std::vector<TrackerView> views;
    for (std::size_t i = 0; i < a->views.size(); ++i) {
      views.push_back({ReadTrackerTable(a->views[i]), ParseViewAxes(axes[i], "--axes")});
    }
    SampleFile s = MergeTrackerViews(views, ReadSchedule(a->pressures, limits), o);
    s.comments.insert(s.comments.begin() + 1, "pressures: " + a->pressures);
    WriteSamples(a->out, s);
    std::cout << "wrote " << s.rows.size() << " samples to " << a->out << "\n";
  });
}

void RegisterRigCheck(CLI::App& app) {
  CLI::App* rig = app.add_subcommand("rig", "look at a rig");
  rig->require_subcommand(1);
  auto a = std::make_shared<RigArgs>();
  CLI::App* check = rig->add_subcommand(
      "check", "connect, print what the rig reports, read the sensors and the tip, vent");
  AddRigArgs(check, a.get(), true);
  check->callback([a] {
    std::unique_ptr<Rig> rig = MakeRig(MakeRigOptions(*a, 1));
    rig->Vent();
    std::cout << "rig: " << rig->Describe() << "\n";
    std::cout << "limits: " << rig->limits().ToString() << " kPa\n";
    const Vec3 m = rig->ReadPressures();
    std::printf("sensors: %.2f %.2f %.2f kPa\n", m[0], m[1], m[2]);
    try {
      const Vec3 tip = rig->MeasureTip();
      std::printf("tip: %.3f %.3f %.3f mm (length at rest %.3f mm)\n", tip[0], tip[1], tip[2],
                  rig->length_at_rest_mm());
    } catch (const Error& e) {
      std::cout << "tip: not measured: " << e.what() << "\n";
    }
  });
}

}  // namespace

void RegisterRigCommands(CLI::App& app) {
  RegisterCameras(app);
  RegisterImport(app);
  RegisterRigCheck(app);
}

}  // namespace softik::app
