// Image decoding and frame capture for the cameras (OpenCV's imgcodecs and
// videoio), loaded on first use from the softik_image_io plugin. Those two
// libraries pull in some 240 shared libraries (codecs, GDAL, GStreamer, ...)
// whose loading and relocation cost every process about 0.2 s at start-up;
// behind dlopen, only the commands that read images or open cameras pay it.
// Private to hw/ (camera_boards.cc, stereo_tracker.cc) and its tests.
//
//   cv::Mat gray = image_io::Decode(bytes, image_io::kGray);   // empty: not an image
//   image_io::Capture cam;  if (cam.Open("0", true)) { cam.Grab(); cam.Retrieve(&frame); }
//
// The plugin is looked for, in order: $SOFTIK_IMAGE_IO_PLUGIN; beside the
// running executable; ../lib*/softik/ from it; the install prefix's
// libdir/softik; the build tree. When none loads, the first use throws a
// RuntimeError naming the places tried.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace softik::image_io {

enum DecodeMode { kColor = 1, kGray = 0 };  // cv::IMREAD_COLOR, cv::IMREAD_GRAYSCALE

// cv::imdecode of the encoded bytes (PNG, JPEG, ...): 8-bit BGR (kColor) or
// one channel (kGray); empty when the bytes are not an image OpenCV reads.
cv::Mat Decode(const std::string& bytes, DecodeMode mode);

// One cv::VideoCapture: a camera device index or a video file or image
// sequence pattern.
class Capture {
 public:
  Capture();
  ~Capture();
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  // `device`: source is a device index ("0"); otherwise a path or pattern.
  bool Open(const std::string& source, bool device);
  bool Grab();
  bool Retrieve(cv::Mat* frame);

 private:
  void* impl_ = nullptr;  // owned by the plugin
};

// The path the plugin was loaded from (loading it if need be); throws a
// RuntimeError when it cannot be loaded.
std::string PluginPath();

}  // namespace softik::image_io
