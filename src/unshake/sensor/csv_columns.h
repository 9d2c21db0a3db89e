// CSV IMU logs whose header names the columns and their units: unshake's own `t,gx,gy,gz,...`,
// EuRoC/Kalibr (`#timestamp [ns],w_RS_S_x [rad s^-1],...,a_RS_S_x [m s^-2],...`), `rostopic echo
// -p` of sensor_msgs/Imu (`%time,field.header.seq,field.header.stamp,...,
// field.angular_velocity.x,...,field.linear_acceleration.x,...`, times in ns), Android capture
// apps (`Timestamp[nanosec], gx[rad/s], ...`) and Sensor Logger: Android's Gyroscope.csv
// (`time,seconds_elapsed,z,y,x`, time in ns since the epoch, rad/s) and the iOS export
// (`SamplingTime, AccelerationX, ..., GyroX, ..., MagneticFieldX, ...`, seconds, rad/s, m/s^2,
// uT; the column names telemetry-parser reads).
//
// Units come from the names: a bracketed or parenthesised unit (`[ns]`, `(deg/s)`, `[g]`) or a
// suffix (`t_ns`, `time_ms`, `gx_dps`); without one, time is seconds, rotation rad/s,
// acceleration m/s^2, the magnetic field uT (DESIGN.md). Other columns (strings included, such as
// rostopic's frame_id) are skipped.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "unshake/sensor/imu_log.h"

namespace unshake {

struct CsvLayout {
  std::string dialect;  // "EuRoC/Kalibr", "rostopic echo -p", "Sensor Logger", "named columns"
  int time = -1;
  double time_unit_s = 1;
  std::array<int, 3> gyro{-1, -1, -1};
  double gyro_unit_rad_s = 1;
  std::optional<std::array<int, 3>> accel;
  double accel_unit_m_s2 = 1;
  std::optional<std::array<int, 3>> mag;
  double mag_unit_ut = 1;
};

// The first non-blank line of `path` split at its commas, when it is a header (not numbers);
// a leading '#' or '%' is kept on the first name. Empty if there is no such line.
std::vector<std::string> ReadCsvHeaderLine(const std::filesystem::path& path);

// The layout the names give, or nullopt when they name no time and gyro columns. Throws
// ParseError (line 1) for a unit it does not know or a gyro/accelerometer triple that is
// incomplete.
std::optional<CsvLayout> LayoutFromHeader(const std::filesystem::path& path,
                                          const std::vector<std::string>& header);

// Reads the rows after the header with `layout`. ParseError names the line of a missing or
// malformed field, a NaN, or a time that does not increase.
ImuLog ReadNamedCsv(const std::filesystem::path& path, const CsvLayout& layout);

}  // namespace unshake
