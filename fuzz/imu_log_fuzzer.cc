// An IMU log in one format (UNSHAKE_FUZZ_IMU_FORMAT: CSV, Android, TSV, Lai, gcsv, GPMF payload or
// MP4, orientation CSV, or auto-detection), then validated as the commands use it.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_file.h"
#include "unshake/sensor/imu_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace unshake;
  return fuzz::FuzzFile(data, size, UNSHAKE_FUZZ_EXTENSION, [](const std::filesystem::path& path) {
    ReadImuLog(path, ImuFormat::UNSHAKE_FUZZ_IMU_FORMAT);
  });
}
