// A camera file (DESIGN.md's camera JSON or a Gyroflow lens profile), validated, and its lens
// used on the frame's corners as the kernel field does.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/sensor/camera.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".json", [](const std::filesystem::path& path) {
    const Camera camera = ReadCameraJson(path);
    camera.Validate();
    const Eigen::Vector2d corner(camera.width - 1, camera.height - 1);
    camera.RayToPixel(camera.PixelToRay(corner));
  });
}
