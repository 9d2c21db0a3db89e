// Gyroflow .gcsv logs (docs.gyroflow.xyz, "GCSV format"):
//
//   GYROFLOW IMU LOG            (or CAMERA IMU LOG)
//   version,1.3
//   orientation,YxZ             (optional, default XYZ)
//   tscale,0.001                (required: seconds per t unit)
//   gscale,0.00122173047        (required: rad/s per gyro unit)
//   ascale,0.00048828125        (required with ax,ay,az: m/s^2 per unit, as Gyroflow stores it)
//   mscale,...                  (required with mx,my,mz)
//   t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]
//   0,39,86,183,-1137,-15689,-2986
//
// Other key,value lines (id, note, vendor, lens info, ...) are read and ignored. Columns are
// found by name. Physical value = raw x scale; time = t x tscale seconds.
//
// orientation: the i-th output axis is the input axis the i-th letter names, negated when the
// letter is lowercase, exactly as Gyroflow's telemetry-parser `orient()` does it:
// "YxZ" turns (gx, gy, gz) into (gy, -gx, gz). It is applied to gyro, accelerometer and
// magnetometer alike. The result is in the axes Gyroflow expects after orientation; those are not
// necessarily unshake's camera axes (x right, y down, z forward), so the camera JSON's
// imu_to_camera still maps them.
//
// Throws IoError if the file cannot be opened, ParseError(path, line, what) for a bad magic line,
// a bad or missing scale, a bad orientation string, a wrong column count, a non-number, a NaN or
// infinity, or timestamps that do not increase.
#pragma once

#include <filesystem>

#include "unshake/sensor/imu_log.h"

namespace unshake {

ImuLog ReadGcsv(const std::filesystem::path& path);

}  // namespace unshake
