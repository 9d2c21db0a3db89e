// DeepGyro's capture files: images.txt (frame times), then its calibration.txt read from the same
// bytes (both are key/number text, and neither may take the other's shape down).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/sensor/deepgyro_capture.h"
#include "unshake/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".txt", [](const std::filesystem::path& path) {
    try {
      ReadDeepGyroFrames(path);
    } catch (const ParseError&) {
    } catch (const IoError&) {
    }
    ReadDeepGyroCalibration(path, 1920, 1080, 0, 0);
  });
}
