// Gyroflow .gcsv logs: a header of key,value lines (tscale, gscale, ascale, mscale,
// orientation), then t,gx,gy,gz[,ax,ay,az[,mx,my,mz]] rows of raw integers.
#pragma once

#include <filesystem>

#include "unshake/sensor/imu_log.h"

namespace unshake {

ImuLog ReadGcsv(const std::filesystem::path& path);

}  // namespace unshake
