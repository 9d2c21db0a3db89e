// A blur kernel as a CSV of numbers or an image (UNSHAKE_FUZZ_EXTENSION: .csv or .png).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/kernel/kernel_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, UNSHAKE_FUZZ_EXTENSION,
                        [](const std::filesystem::path& path) { ReadKernel(path); });
}
