// A frame-times file: unshake's CSV, Android's movie_metadata.csv or DeepGyro's images.txt.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/sensor/frame_times.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".csv",
                        [](const std::filesystem::path& path) { ReadFrameTimes(path); });
}
