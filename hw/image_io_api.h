// The C table of functions the softik_image_io plugin exports
// (hw/image_io_plugin.cc) and hw/image_io.cc loads. cv::Mat crosses the
// boundary by pointer: both sides use the same libopencv_core.
#pragma once

#include <cstddef>

namespace cv {
class Mat;
}

extern "C" {

struct SoftikImageIoApi {
  int version;  // kSoftikImageIoApiVersion
  bool (*decode)(const void* data, std::size_t size, int mode, cv::Mat* out);
  void* (*capture_new)();
  void (*capture_delete)(void* capture);
  bool (*capture_open)(void* capture, const char* source, int device_index);  // -1: a path
  bool (*capture_grab)(void* capture);
  bool (*capture_retrieve)(void* capture, cv::Mat* out);
};

// The plugin's one exported symbol.
const SoftikImageIoApi* softik_image_io_api();
}

inline constexpr int kSoftikImageIoApiVersion = 1;
inline constexpr const char* kSoftikImageIoEntryPoint = "softik_image_io_api";
