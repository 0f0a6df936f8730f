// libFuzzer harness for loading cameras.yml (hw/cameras.h ReadCameras, an
// OpenCV FileStorage document): any bytes load as a valid camera setup or
// give an input Error naming the file. A setup that loads writes back to a
// file that loads and writes again byte for byte, projects a point in front
// of the cameras, and triangulates without throwing.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "core/file_util.h"
#include "fuzz_util.h"
#include "hw/cameras.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softik;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string path = fuzz::ScratchFile(text, "cameras.yml");
  fuzz::ExpectInputErrorsOnly([&] {
    const CameraSetup setup = ReadCameras(path);
    std::string why;
    if (!setup.IsValid(&why)) fuzz::Fail("an invalid setup loaded: " + why);
    std::string once, twice;
    try {
      WriteCameras(path, setup);
      once = ReadFileOrThrow(path);
      WriteCameras(path, ReadCameras(path));
      twice = ReadFileOrThrow(path);
    } catch (const Error& e) {
      fuzz::Fail(std::string("a setup as written does not load: ") + e.what());
    }
    if (once != twice) fuzz::Fail("cameras do not write back as read:\n" + once + "\n--\n" + twice);
    const Vec3 tip(0, 0, 210);
    const Eigen::Vector2d a = ProjectPoint(setup.cameras[0], tip);
    const Eigen::Vector2d b = ProjectPoint(setup.cameras[1], tip);
    Vec3 point;
    double reprojection_px = 0;
    Triangulate(setup, a, b, &point, &reprojection_px);
  });
  return 0;
}
