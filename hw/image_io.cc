#include "hw/internal/image_io.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "hw/image_io_api.h"

namespace softik::image_io {
namespace {

constexpr const char* kPluginFile = "softik_image_io.so";

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

std::vector<std::string> Candidates() {
  std::vector<std::string> c;
  if (const char* env = std::getenv("SOFTIK_IMAGE_IO_PLUGIN"); env != nullptr && *env != '\0') {
    c.emplace_back(env);
    return c;  // an explicit choice: nothing else
  }
  const std::filesystem::path dir = ExecutableDir();
  if (!dir.empty()) {
    c.push_back((dir / kPluginFile).string());
    c.push_back((dir / ".." / SOFTIK_INSTALL_LIBDIR / "softik" / kPluginFile).lexically_normal().string());
  }
  c.emplace_back(SOFTIK_INSTALLED_PLUGIN);
  c.emplace_back(SOFTIK_BUILD_PLUGIN);
  return c;
}

struct Loaded {
  const SoftikImageIoApi* api = nullptr;
  std::string path;
  std::string error;
};

Loaded Load() {
  Loaded l;
  std::string tried;
  for (const std::string& path : Candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept to exit
    if (handle == nullptr) {
      const char* why = dlerror();
      l.error = "cameras: cannot load the image plugin " + path + ": " + (why ? why : "dlopen failed");
      return l;
    }
    using Entry = const SoftikImageIoApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kSoftikImageIoEntryPoint));
    const SoftikImageIoApi* api = entry != nullptr ? entry() : nullptr;
    if (api == nullptr || api->version != kSoftikImageIoApiVersion) {
      l.error = "cameras: " + path + " is not a softik image plugin of this version";
      return l;
    }
    l.api = api;
    l.path = path;
    return l;
  }
  l.error = std::string("cameras: the image plugin ") + kPluginFile +
            " (OpenCV image decoding and capture) was not found; tried " + tried +
            " (set SOFTIK_IMAGE_IO_PLUGIN to its path)";
  return l;
}

const Loaded& State() {
  static const Loaded loaded = Load();
  return loaded;
}

const SoftikImageIoApi& Api() {
  const Loaded& l = State();
  if (l.api == nullptr) throw RuntimeError(l.error);
  return *l.api;
}

}  // namespace

cv::Mat Decode(const std::string& bytes, DecodeMode mode) {
  const SoftikImageIoApi& api = Api();
  cv::Mat out;
  if (bytes.empty() || !api.decode(bytes.data(), bytes.size(), static_cast<int>(mode), &out)) {
    return cv::Mat();
  }
  return out;
}

Capture::Capture() = default;

Capture::~Capture() {
  if (impl_ != nullptr) State().api->capture_delete(impl_);  // impl_ implies a loaded plugin
}

bool Capture::Open(const std::string& source, bool device) {
  const SoftikImageIoApi& api = Api();
  if (impl_ == nullptr) impl_ = api.capture_new();
  int index = -1;
  if (device) {
    try {
      index = std::stoi(source);
    } catch (const std::exception&) {
      return false;
    }
  }
  return api.capture_open(impl_, source.c_str(), index);
}

bool Capture::Grab() { return impl_ != nullptr && Api().capture_grab(impl_); }

bool Capture::Retrieve(cv::Mat* frame) {
  return impl_ != nullptr && Api().capture_retrieve(impl_, frame);
}

std::string PluginPath() {
  Api();
  return State().path;
}

}  // namespace softik::image_io
