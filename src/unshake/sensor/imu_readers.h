// Readers for the IMU log formats unshake understands. Each throws IoError for a missing
// file and ParseError naming the file and line for malformed content (NaNs, bad columns,
// timestamps that do not increase).
#pragma once

#include <filesystem>

#include "unshake/sensor/imu_log.h"

namespace unshake {

enum class ImuFormat {
  kAuto,         // from the content, never the extension: MP4/MOV/LRV boxes or "DEVC" (GPMF),
                 // the gcsv magic line, else the first data line of a text file
  kCsv,          // a header naming the columns and their units (sensor/csv_columns.h: EuRoC,
                 // rostopic echo -p, Sensor Logger, ...); else DESIGN.md's positions
                 // t,gx,gy,gz[,ax,ay,az[,mx,my,mz]] in s, rad/s, m/s^2, uT
  kAndroid,      // "type t_ns x y z" rows, type 1 accel, 2 mag, 4 gyro (DeepGyro's imu.txt)
  kNsTsv,        // "t_ns wx wy wz", whitespace-separated (GyroDeblurNet's gyro logs)
  kLai,          // "ax ay az wx wy wz t_s", accelerations in g (Lai et al. 2016 gyro.txt)
  kGcsv,         // Gyroflow .gcsv
  kGpmf,         // GoPro GPMF: an .mp4 with a gpmd track or a raw payload (.raw/.bin)
  kOrientation,  // a CSV of orientations (qw,qx,qy,qz or Android's x,y,z,w; no gyro
                 // columns), read as the rates that integrate to them (orientation_log.h)
};

// Reads `path` in `format`.
ImuLog ReadImuLog(const std::filesystem::path& path, ImuFormat format = ImuFormat::kAuto);

// The format kAuto resolves to for this file. Throws ParseError for a ROS bag or MCAP (naming the
// conversion to CSV) and for a binary file of no known format (listing the known ones).
ImuFormat DetectImuFormat(const std::filesystem::path& path);

// Parses a format name as the command line spells it: auto, csv, android, tsv, lai, gcsv, gpmf,
// orientation.
ImuFormat ParseImuFormat(const std::string& name);

}  // namespace unshake
