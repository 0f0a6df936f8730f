// The softik_image_io plugin (a MODULE library): OpenCV's imgcodecs and
// videoio behind the C table of hw/image_io_api.h. Loaded by hw/image_io.cc.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "hw/image_io_api.h"

namespace {

bool Decode(const void* data, std::size_t size, int mode, cv::Mat* out) {
  try {
    const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<void*>(data));
    *out = cv::imdecode(buffer, mode == 0 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    return !out->empty();
  } catch (const cv::Exception&) {
    return false;
  }
}

void* CaptureNew() { return new cv::VideoCapture(); }
void CaptureDelete(void* c) { delete static_cast<cv::VideoCapture*>(c); }

bool CaptureOpen(void* c, const char* source, int device_index) {
  try {
    auto* cap = static_cast<cv::VideoCapture*>(c);
    return device_index >= 0 ? cap->open(device_index) : cap->open(source);
  } catch (const cv::Exception&) {
    return false;
  }
}

bool CaptureGrab(void* c) {
  try {
    return static_cast<cv::VideoCapture*>(c)->grab();
  } catch (const cv::Exception&) {
    return false;
  }
}

bool CaptureRetrieve(void* c, cv::Mat* out) {
  try {
    return static_cast<cv::VideoCapture*>(c)->retrieve(*out);
  } catch (const cv::Exception&) {
    return false;
  }
}

const SoftikImageIoApi kApi = {kSoftikImageIoApiVersion, Decode,      CaptureNew, CaptureDelete,
                               CaptureOpen,              CaptureGrab, CaptureRetrieve};

}  // namespace

extern "C" __attribute__((visibility("default"))) const SoftikImageIoApi* softik_image_io_api() {
  return &kApi;
}
