// A flutter-shutter code file (UNSHAKE_FUZZ_EXTENSION: .txt rows or a jeweler .json catalog).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/kernel/flutter_code.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, UNSHAKE_FUZZ_EXTENSION,
                        [](const std::filesystem::path& path) { ReadFlutterCodes(path); });
}
