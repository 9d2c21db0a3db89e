// The camera centre's path from the accelerometer (docs/translation.md): the specific force is
// turned into world axes with the gyro's R(t), gravity is removed and the rest integrated twice.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "unshake/motion/camera_motion.h"
#include "unshake/motion/translation.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct AccelIntegrationOptions {
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
  int64_t time_offset_ns = 0;  // camera_time = imu_time + offset
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  // Gravity (with the accelerometer's bias, which looks the same) and the velocity are unknown.
  // Over this window around the exposure the camera is taken to have no mean acceleration and
  // no mean velocity: a hand-held camera shakes about a still pose.
  int64_t window_ns = 500000000;
  // Or the velocity at the exposure's start is known (camera axes at that time, m/s).
  bool known_initial_velocity = false;
  Eigen::Vector3d initial_velocity_cam_m_s = Eigen::Vector3d::Zero();

  static AccelIntegrationOptions FromGyro(const GyroIntegrationOptions& gyro);
  void Validate() const;
};

struct AccelIntegrationResult {
  CameraTranslation translation;  // in the world axes of the motion given
  Eigen::Vector3d gravity_cam_m_s2 = Eigen::Vector3d::Zero();  // estimated, camera axes at begin
  Eigen::Vector3d initial_velocity_cam_m_s = Eigen::Vector3d::Zero();  // at begin
  double max_displacement_m = 0;  // the largest |c(t) - c(begin)| over [begin, end]
  int64_t window_begin_ns = 0, window_end_ns = 0;  // the window used, camera clock
  int samples = 0;                                 // accelerometer samples in it
};

// The translation over [begin_ns, end_ns] (camera clock) for `motion` (the gyro's R(t) over the
// same interval). Throws std::invalid_argument if the log has no accelerometer or it does not
// cover the interval.
AccelIntegrationResult IntegrateAccelerometer(const ImuLog& log, const CameraMotion& motion,
                                              int64_t begin_ns, int64_t end_ns,
                                              const AccelIntegrationOptions& options);

}  // namespace unshake
