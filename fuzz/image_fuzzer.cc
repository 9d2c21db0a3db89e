// PNG, JPEG, TIFF and PNM through the codecs (the format comes from the bytes, so one target
// serves the four; each gets its own corpus), then to linear float as the commands read photos.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/image/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".img",
                        [](const std::filesystem::path& path) { ReadImage(path); });
}
