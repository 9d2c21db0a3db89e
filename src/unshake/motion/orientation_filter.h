// Sensor fusion: the IMU's orientation over a whole log, from the gyro corrected by the
// accelerometer (gravity fixes tilt) and, when the log has one, the magnetometer (north fixes
// heading). A complementary filter in Mahony et al.'s form (2008): the gyro is trusted at high
// frequencies, the reference directions at low ones, and an integral term learns the gyro's
// bias, which is what drifts. The bias it learns is what the deblurring uses: over an
// exposure of tens of ms, orientation drift is the bias times the exposure.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "unshake/sensor/imu_log.h"

namespace unshake {

struct OrientationFilterOptions {
  // The reference directions pull the estimate with these time constants (s): the filter's
  // crossover between gyro and accelerometer/magnetometer.
  double tilt_time_constant_s = 1.0;
  double heading_time_constant_s = 5.0;
  // The bias integrator's time constant (s): how long the filter takes to learn a bias.
  double bias_time_constant_s = 5.0;
  // Accelerometer samples whose magnitude is further than this fraction from g are not
  // gravity alone (the hand is accelerating) and do not correct the tilt.
  double gravity_tolerance = 0.15;
  double max_bias_rad_s = 0.2;  // the learned bias is clamped to this (a gyro's bias is small)

  void Validate() const;
};

struct OrientationTrack {
  std::vector<int64_t> t_ns;                       // the gyro's sample times
  std::vector<Eigen::Quaterniond> world_from_imu;  // world: z up (against gravity)
  std::vector<Eigen::Vector3d> gyro_bias_rad_s;    // the bias learned by then, IMU axes
  int corrected_samples = 0;                       // samples the accelerometer corrected

  // The learned bias at t (the nearest sample at or before it).
  Eigen::Vector3d BiasAt(int64_t t_ns) const;
  Eigen::Quaterniond OrientationAt(int64_t t_ns) const;
};

// Runs the filter over the whole log. Needs the accelerometer; throws std::invalid_argument
// (naming the log) without one.
OrientationTrack FuseOrientation(const ImuLog& log, const OrientationFilterOptions& options = {});

}  // namespace unshake
