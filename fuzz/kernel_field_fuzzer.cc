// A kernel-field file: a JSON header line, then float32 kernels (docs/kernel_field.md).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/kernel/kernel_field_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, ".kfield",
                        [](const std::filesystem::path& path) { ReadKernelField(path); });
}
