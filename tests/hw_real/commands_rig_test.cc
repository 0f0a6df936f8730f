// The real rig's commands through the softik executable: import tracker,
// cameras track and calibrate (their errors), rig check on an exec rig.
#include <gtest/gtest.h>
#include <algorithm>
#include <cstdlib>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <nlohmann/json.hpp>
#include <filesystem>

#include "core/dataset.h"
#include "hw/cameras.h"
#include "test_util.h"

namespace softik::testing {
namespace {

TEST(ImportTrackerCommand, MergesViewsIntoSamples) {
  ScratchDir dir;
  WriteText(dir / "front.txt", "mass A\nt\tx\ty\n0\t0\t0.21\n1\t0.01\t0.2\n");
  WriteText(dir / "side.txt", "mass A\nt;x;y\n0;0;0,21\n1;-0,02;0,2\n");
  WriteText(dir / "p.csv", "p1_kpa,p2_kpa,p3_kpa,t_s\n0,0,0,0\n0,80,0,1\n");
  RunResult r = RunSoftik(
      "import tracker --view front.txt --view side.txt --axes x,z --axes y,z --pressures p.csv "
      "--scale-mm 1000 --out s.csv",
      dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const SampleFile s = ReadSamples(dir / "s.csv");
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_LT((s.rows[1].tip_mm - Vec3(10, -20, 200)).norm(), 1e-9);
  EXPECT_EQ(s.rows[1].pressures_kpa, Vec3(0, 80, 0));
  // A malformed table: exit 2, one line naming file, line and column; no output.
  WriteText(dir / "bad.txt", "mass A\nt,x,y\n0,0,oops\n");
  r = RunSoftik("import tracker --view bad.txt --view side.txt --pressures p.csv --out t.csv",
                dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "softik: error: bad.txt:3:5: 'y' is not a number: 'oops'\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "t.csv"));
  r = RunSoftik("import tracker --view front.txt --axes x,x --pressures p.csv --out t.csv",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
}

TEST(CamerasCommand, TrackAndCalibrateErrors) {
  ScratchDir dir;
  CameraSetup setup;
  for (std::size_t i = 0; i < 2; ++i) {
    CameraModel& c = setup.cameras[i];
    c.width_px = 640;
    c.height_px = 480;
    c.camera_matrix << 700, 0, 320, 0, 700, 240, 0, 0, 1;
    c.source = std::to_string(i);
  }
  // a looks along +y from y = -500; b along -x from x = +500 (image y down = -z).
  setup.cameras[0].rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  setup.cameras[0].translation_mm = -setup.cameras[0].rotation * Vec3(0, -500, 200);
  setup.cameras[1].rotation << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  setup.cameras[1].translation_mm = -setup.cameras[1].rotation * Vec3(500, 0, 200);
  WriteCameras(dir / "cameras.yml", setup);
  const Vec3 tip(5, -3, 210);
  for (std::size_t i = 0; i < 2; ++i) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(50, 50, 50));
    const Eigen::Vector2d px = ProjectPoint(setup.cameras[i], tip);
    cv::circle(img, cv::Point(static_cast<int>(px.x() * 256), static_cast<int>(px.y() * 256)),
               8 * 256, cv::Scalar(40, 200, 40), cv::FILLED, cv::LINE_AA, 8);
    cv::imwrite(dir / (i == 0 ? "a.png" : "b.png"), img);
  }
  cv::imwrite(dir / "empty.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(50, 50, 50)));
  RunResult r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b b.png --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_NEAR(j["x_mm"].get<double>(), 5, 0.2);
  EXPECT_NEAR(j["z_mm"].get<double>(), 210, 0.2);
  // Without its image plugin a camera command fails with one line naming it;
  // commands without images do not need it.
  ::setenv("SOFTIK_IMAGE_IO_PLUGIN", (dir / "missing.so").c_str(), 1);
  r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b b.png", dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("softik: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("the image plugin softik_image_io.so"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.so"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(RunSoftik("collect grid --out g.csv --levels 0:200:100 --repeats 1", dir.path()).status, 0);
  ::unsetenv("SOFTIK_IMAGE_IO_PLUGIN");
  r = RunSoftik("cameras track --cameras cameras.yml --a a.png --b empty.png", dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "softik: error: cameras track: camera b: marker not found\n");
  r = RunSoftik("cameras track --cameras missing.yml --a a.png --b b.png", dir.path());
  EXPECT_EQ(r.status, 2);
  // Calibration without boards in the images: exit 2, nothing written.
  r = RunSoftik(
      "cameras calibrate --images-a a.png b.png empty.png --images-b a.png b.png empty.png "
      "--reference-a a.png --reference-b b.png --out out.yml",
      dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("at least 3 are needed"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.yml"));
  r = RunSoftik("cameras calibrate --images-a . --images-b . --reference-a a.png --reference-b b.png "
                "--board 9by6 --out out.yml",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
}

TEST(RigCheckCommand, ReportsAnExecRig) {
  ScratchDir dir;
  const char* python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  RunResult r = RunSoftik(std::string("rig check --rig 'exec:") + python + " " + SOFTIK_SOURCE_DIR +
                              "/hw/examples/rig_adapter.py'",
                          dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rig-adapter 1.0 protocol 1 limits 0:200"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tip: 0.000 0.000 210.000 mm"), std::string::npos) << r.out;
  r = RunSoftik("rig check --rig 'exec:exit 3'", dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("exit status 3"), std::string::npos) << r.err;
  // A simulator's own stderr does not add lines: its last line is quoted.
  r = RunSoftik("rig check --rig 'exec:echo starting >&2; echo model file not found >&2; exit 4'",
                dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("exit status 4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("its stderr ends: model file not found"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("starting"), r.err.rfind("starting")) << r.err;  // only in the command
  r = RunSoftik("rig check --rig serial:/dev/does-not-exist", dir.path());
  EXPECT_EQ(r.status, 2);
  r = RunSoftik("rig check --rig bogus", dir.path());
  EXPECT_EQ(r.status, 2);
}

}  // namespace
}  // namespace softik::testing
