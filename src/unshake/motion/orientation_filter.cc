#include "unshake/motion/orientation_filter.h"

#include <algorithm>
#include <cmath>

#include "unshake/motion/camera_motion.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

constexpr double kGravity_m_s2 = 9.80665;

// The value of `series` at t, linear between samples and held at the ends.
Eigen::Vector3d Sample(const SensorSeries& series, std::size_t& cursor, int64_t t_ns) {
  while (cursor + 1 < series.size() && series.t_ns[cursor + 1] <= t_ns) ++cursor;
  if (cursor + 1 >= series.size() || t_ns <= series.t_ns[cursor]) return series.values[cursor];
  const double a = static_cast<double>(t_ns - series.t_ns[cursor]) /
                   static_cast<double>(series.t_ns[cursor + 1] - series.t_ns[cursor]);
  return (1 - a) * series.values[cursor] + a * series.values[cursor + 1];
}

// The orientation whose world z axis is the measured "up" (the accelerometer at rest reads
// +g along up), with an arbitrary heading.
Eigen::Quaterniond LevelOrientation(const Eigen::Vector3d& accel_imu) {
  return Eigen::Quaterniond::FromTwoVectors(accel_imu.normalized(), Eigen::Vector3d::UnitZ());
}

// The correction rate (IMU axes) that turns the estimate's predicted reference direction
// towards the measured one: their cross product, Mahony's error term.
Eigen::Vector3d DirectionError(const Eigen::Quaterniond& world_from_imu,
                               const Eigen::Vector3d& world_dir,
                               const Eigen::Vector3d& measured_imu) {
  const Eigen::Vector3d predicted_imu = world_from_imu.conjugate() * world_dir;
  return measured_imu.normalized().cross(predicted_imu);
}

}  // namespace

void OrientationFilterOptions::Validate() const {
  Require(tilt_time_constant_s > 0.01 && tilt_time_constant_s < 1e4,
          "orientation filter: tilt_time_constant_s must be in (0.01, 1e4)");
  Require(heading_time_constant_s > 0.01 && heading_time_constant_s < 1e4,
          "orientation filter: heading_time_constant_s must be in (0.01, 1e4)");
  Require(bias_time_constant_s > 0.01 && bias_time_constant_s < 1e4,
          "orientation filter: bias_time_constant_s must be in (0.01, 1e4)");
  Require(gravity_tolerance > 0 && gravity_tolerance < 1,
          "orientation filter: gravity_tolerance must be in (0, 1)");
  Require(max_bias_rad_s > 0 && max_bias_rad_s <= 10,
          "orientation filter: max_bias_rad_s must be in (0, 10]");
}

Eigen::Vector3d OrientationTrack::BiasAt(int64_t t) const {
  const auto it = std::upper_bound(t_ns.begin(), t_ns.end(), t);
  return gyro_bias_rad_s[std::max<std::ptrdiff_t>(0, it - t_ns.begin() - 1)];
}

Eigen::Quaterniond OrientationTrack::OrientationAt(int64_t t) const {
  const auto it = std::upper_bound(t_ns.begin(), t_ns.end(), t);
  return world_from_imu[std::max<std::ptrdiff_t>(0, it - t_ns.begin() - 1)];
}

OrientationTrack FuseOrientation(const ImuLog& log, const OrientationFilterOptions& options) {
  options.Validate();
  const SensorSeries& gyro = log.gyro_rad_s();
  const SensorSeries& accel = log.accel_m_s2();
  const SensorSeries& mag = log.mag_ut();
  if (accel.empty())
    throw std::invalid_argument(log.source() + ": sensor fusion needs the accelerometer");
  std::size_t accel_cursor = 0, mag_cursor = 0;
  // Proportional gains pull with the time constants; the integral gains give the bias its own
  // (k_i = k_p / τ_bias, a loop that settles in about τ_bias without ringing for τ_bias ≫ τ).
  const double kp_tilt = 1.0 / options.tilt_time_constant_s;
  const double kp_heading = 1.0 / options.heading_time_constant_s;
  const double ki_tilt = kp_tilt / options.bias_time_constant_s;
  const double ki_heading = kp_heading / options.bias_time_constant_s;
  OrientationTrack track;
  Eigen::Quaterniond q = LevelOrientation(Sample(accel, accel_cursor, gyro.t_ns.front()));
  // The world's north: the first magnetometer reading's horizontal part, in that frame.
  Eigen::Vector3d north_world = Eigen::Vector3d::UnitX();
  if (!mag.empty()) {
    const Eigen::Vector3d m = q * Sample(mag, mag_cursor, gyro.t_ns.front());
    if (std::hypot(m.x(), m.y()) > 1e-9)
      north_world = Eigen::Vector3d(m.x(), m.y(), 0).normalized();
  }
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    const int64_t t = gyro.t_ns[i];
    if (i > 0) {
      const double dt = (t - gyro.t_ns[i - 1]) * 1e-9;
      const Eigen::Vector3d a = Sample(accel, accel_cursor, t);
      Eigen::Vector3d correction = Eigen::Vector3d::Zero(), bias_rate = Eigen::Vector3d::Zero();
      if (std::fabs(a.norm() / kGravity_m_s2 - 1) < options.gravity_tolerance) {
        const Eigen::Vector3d e = DirectionError(q, Eigen::Vector3d::UnitZ(), a);
        correction += kp_tilt * e;
        bias_rate -= ki_tilt * e;
        ++track.corrected_samples;
      }
      if (!mag.empty()) {
        // Only the heading: the magnetometer's horizontal part, with tilt taken from the estimate.
        Eigen::Vector3d m_world = q * Sample(mag, mag_cursor, t);
        m_world.z() = 0;
        if (m_world.norm() > 1e-9) {
          const Eigen::Vector3d e =
              DirectionError(q, north_world, q.conjugate() * m_world.normalized());
          correction += kp_heading * e;
          bias_rate -= ki_heading * e;
        }
      }
      bias = (bias + bias_rate * dt)
                 .cwiseMax(-options.max_bias_rad_s)
                 .cwiseMin(options.max_bias_rad_s);
      const Eigen::Vector3d rate = gyro.values[i - 1] - bias + correction;
      q = (q * ExpMap(rate * dt)).normalized();
    }
    track.t_ns.push_back(t);
    track.world_from_imu.push_back(q);
    track.gyro_bias_rad_s.push_back(bias);
  }
  return track;
}

}  // namespace unshake
