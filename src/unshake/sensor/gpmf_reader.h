// GoPro GPMF telemetry: the GYRO and ACCL streams of an .mp4's gpmd track, or of one raw
// payload. Values are scaled by SCAL and put in the camera-body axes the stream names.
#pragma once

#include <filesystem>

#include "unshake/sensor/imu_log.h"

namespace unshake {

ImuLog ReadGpmf(const std::filesystem::path& path);

}  // namespace unshake
