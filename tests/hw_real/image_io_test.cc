// The image plugin (hw/internal/image_io.h): images decode through it as through
// OpenCV itself, and the softik executable does not load OpenCV's imgcodecs
// or videoio at start-up.
#include "hw/internal/image_io.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "test_util.h"

namespace softik {
namespace {

std::string Encode(const cv::Mat& img) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".png", img, buf));
  return std::string(buf.begin(), buf.end());
}

TEST(ImageIo, DecodesAsOpenCvDoesAndRefusesWhatIsNotAnImage) {
  cv::Mat img(24, 32, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  const std::string png = Encode(img);
  const cv::Mat color = image_io::Decode(png, image_io::kColor);
  ASSERT_EQ(color.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(color, img, cv::NORM_INF), 0.0);
  const cv::Mat gray = image_io::Decode(png, image_io::kGray);
  ASSERT_EQ(gray.type(), CV_8UC1);
  const cv::Mat expected =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::norm(gray, expected, cv::NORM_INF), 0.0);
  EXPECT_TRUE(image_io::Decode("not an image at all", image_io::kColor).empty());
  EXPECT_TRUE(image_io::Decode("", image_io::kGray).empty());

  const std::filesystem::path plugin = image_io::PluginPath();
  EXPECT_EQ(plugin.filename(), "softik_image_io.so");
  EXPECT_TRUE(std::filesystem::exists(plugin));

}

// A camera source can be an image sequence (cameras.yml `source:
// frames/a_%04d.png`): its frames come back in order, as written.
TEST(ImageIo, CaptureReadsAnImageSequenceInOrder) {
  testing::ScratchDir dir;
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 3; ++k) {
    cv::Mat img(20, 30, CV_8UC3, cv::Scalar(10 + 60 * k, 200 - 50 * k, 90));
    img.at<cv::Vec3b>(k, 2 * k) = cv::Vec3b(255, 0, 255);
    char name[32];
    std::snprintf(name, sizeof name, "a_%04d.png", k);
    ASSERT_TRUE(cv::imwrite(dir / name, img));
    frames.push_back(img);
  }
  image_io::Capture capture;
  EXPECT_FALSE(capture.Grab());  // not opened
  ASSERT_TRUE(capture.Open(dir / "a_%04d.png", false));
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(capture.Grab()) << "frame " << k;
    cv::Mat m;
    ASSERT_TRUE(capture.Retrieve(&m)) << "frame " << k;
    ASSERT_EQ(m.type(), CV_8UC3);
    EXPECT_EQ(cv::norm(m, frames[k], cv::NORM_INF), 0.0) << "frame " << k;
  }
  EXPECT_FALSE(capture.Grab());  // the sequence has ended
}

TEST(ImageIo, TheExecutableStartsWithoutImgcodecsOrVideoio) {
  const char* exe = std::getenv("SOFTIK_EXE");
  ASSERT_NE(exe, nullptr) << "run through ctest";
  const std::string cmd = std::string("ldd '") + exe + "'";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  ASSERT_EQ(::pclose(p), 0) << out;
  EXPECT_NE(out.find("libopencv_core"), std::string::npos) << out;  // ldd did list the libraries
  EXPECT_EQ(out.find("libopencv_imgcodecs"), std::string::npos) << out;
  EXPECT_EQ(out.find("libopencv_videoio"), std::string::npos) << out;
}

}  // namespace
}  // namespace softik
