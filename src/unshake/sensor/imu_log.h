// An IMU recording: gyro always, accelerometer and magnetometer when the log has them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace unshake {

// Timestamped 3-vectors of one sensor, on the IMU clock.
struct SensorSeries {
  std::vector<int64_t> t_ns;
  std::vector<Eigen::Vector3d> values;

  bool empty() const { return t_ns.empty(); }
  std::size_t size() const { return t_ns.size(); }
};

// The largest rate a gyro measures: the fastest MEMS gyros have a ±4000 °/s (70 rad/s) full
// scale. A log beyond this holds wrong units or a wrong scale (a GPMF SCAL of 1).
constexpr double kMaxGyroRadPerS = 100;
// The largest acceleration: high-g MEMS accelerometers end at ±200 g.
constexpr double kMaxAccelMPerS2 = 2000;

// Validated on construction: equal lengths, strictly increasing times, finite values, gyro
// rates up to kMaxGyroRadPerS and accelerations up to kMaxAccelMPerS2 per axis, at least two
// gyro samples. Throws std::invalid_argument naming `source`.
class ImuLog {
 public:
  ImuLog(SensorSeries gyro_rad_s, SensorSeries accel_m_s2 = {}, SensorSeries mag_ut = {},
         std::string source = "IMU log");

  const SensorSeries& gyro_rad_s() const { return gyro_; }
  const SensorSeries& accel_m_s2() const { return accel_; }
  const SensorSeries& mag_ut() const { return mag_; }
  const std::string& source() const { return source_; }

  int64_t begin_ns() const { return gyro_.t_ns.front(); }
  int64_t end_ns() const { return gyro_.t_ns.back(); }
  // The median gyro sample interval.
  int64_t median_interval_ns() const { return median_interval_ns_; }

  // Throws std::invalid_argument (naming the source) unless the gyro covers
  // [begin_ns, end_ns] on the IMU clock without a gap longer than `max_gap_intervals`
  // median intervals inside it.
  void RequireCoverage(int64_t begin_ns, int64_t end_ns, double max_gap_intervals = 4.0) const;

  // The camera's rolling-shutter readout (first row to last) as the log states it (a .gcsv's
  // frame_readout_time); nullopt where the log says nothing.
  const std::optional<int64_t>& frame_readout_ns() const { return frame_readout_ns_; }
  void set_frame_readout_ns(int64_t readout_ns) { frame_readout_ns_ = readout_ns; }

  // Descriptions of gaps longer than `max_gap_intervals` anywhere (real logs have some).
  std::vector<std::string> Gaps(double max_gap_intervals = 4.0) const;

 private:
  SensorSeries gyro_, accel_, mag_;
  std::string source_;
  std::optional<int64_t> frame_readout_ns_;
  int64_t median_interval_ns_ = 0;
};

}  // namespace unshake
