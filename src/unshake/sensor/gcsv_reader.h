// Gyroflow .gcsv logs (docs.gyroflow.xyz, "GCSV format"):
//
//   GYROFLOW IMU LOG            (or CAMERA IMU LOG)
//   version,1.3
//   orientation,YxZ             (optional, default XYZ)
//   frame_readout_time,15.23    (optional: rolling-shutter readout, milliseconds)
//   frame_readout_direction,0   (optional: only 0, top to bottom, is accepted)
//   tscale,0.001                (seconds per t unit; default 0.001, as Gyroflow's)
//   gscale,0.00122173047        (rad/s per gyro unit; default 1)
//   ascale,0.00048828125        (g per accelerometer unit, as the spec says; default 1)
//   mscale,...                  (gauss per magnetometer unit; default 1)
//   t,gx,gy,gz[,ax,ay,az[,mx,my,mz]]     (the time column may be called "time")
//   0,39,86,183,-1137,-15689,-2986
//
// Other key,value lines (id, note, vendor, lens info, ...) are read and ignored. Columns are
// found by name. Physical value = raw x scale (accelerometer g -> m/s^2 x 9.80665, magnetometer
// gauss -> uT x 100); time = t x tscale seconds. The readout is the log's frame_readout_ns().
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
