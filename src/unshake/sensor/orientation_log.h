// An orientation log: timestamped orientations of the device, as Android's rotation-vector
// sensor gives them (a unit quaternion world_from_device), for phones that record orientation
// and not the gyro's rates. Deblurring uses it as the gyro log of the constant rates that
// turn each orientation into the next (RatesFromOrientations): with only the orientations at
// an exposure's start and end, each pixel moves along the line from p to H·p,
// H = K·R(t₂)ᵀ·R(t₁)·K⁻¹, at constant speed (docs/photo.md has why not the seed's Gaussian).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "unshake/sensor/imu_log.h"

namespace unshake {

struct OrientationLog {
  std::vector<int64_t> t_ns;                          // increasing, on the IMU clock
  std::vector<Eigen::Quaterniond> world_from_device;  // unit, in the IMU's (device) axes

  // The orientation at t: slerp between the samples around it. Throws std::invalid_argument
  // where t lies outside the log (the message gives the log's span).
  Eigen::Quaterniond At(int64_t t_ns) const;
};

// A CSV with a header naming the columns: the time as `t`, `time` or `t_s` (seconds) or
// `timestamp`, `t_ns` or `timestamp [ns]` (nanoseconds); the quaternion as `qw,qx,qy,qz` or,
// as Android's rotation vector, `x,y,z,w`. Rows are normalized; a quaternion of norm far from
// 1 (beyond 10%), a time that does not increase or a missing column is a ParseError naming
// the line or the column.
OrientationLog ReadOrientationLog(const std::filesystem::path& path);

// The gyro log that integrates to `log`: between samples i and i+1 the constant body rate
// log(q_iᵀ·q_{i+1}) / Δt, held over the interval (a sample at its start and one 1 ns before
// its end). Intervals under 2 ns or turns beyond π between samples are refused.
ImuLog RatesFromOrientations(const OrientationLog& log,
                             const std::string& source = "orientation log");

}  // namespace unshake
