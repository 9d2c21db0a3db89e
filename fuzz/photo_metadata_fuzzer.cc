// A photo's EXIF / XMP through Exiv2 (focal length, exposure, orientation): every photo the
// commands read goes through it first.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/image/photo_metadata.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, UNSHAKE_FUZZ_EXTENSION,
                        [](const std::filesystem::path& path) { ReadPhotoMetadata(path); });
}
