// A biased gyro, for the tests that simulate one.
#pragma once

#include <Eigen/Core>

#include "unshake/sensor/imu_log.h"

namespace unshake::testing {

// The log a gyro with this constant bias would have recorded of `log`'s motion: every gyro
// sample plus `bias_rad_s`.
inline ImuLog WithGyroBias(const ImuLog& log, const Eigen::Vector3d& bias_rad_s) {
  SensorSeries gyro = log.gyro_rad_s();
  for (Eigen::Vector3d& w : gyro.values) w += bias_rad_s;
  return ImuLog(gyro, log.accel_m_s2(), log.mag_ut(), log.source() + " + bias");
}

}  // namespace unshake::testing
