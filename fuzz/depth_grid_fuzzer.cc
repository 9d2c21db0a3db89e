// A scene-depth grid: a CSV of rows of depths in metres (--depth-grid).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/motion/scene_depth.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".csv",
                        [](const std::filesystem::path& path) { SceneDepth::ReadGrid(path); });
}
