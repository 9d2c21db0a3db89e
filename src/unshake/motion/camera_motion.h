// Camera orientation over time from the gyro: R(t) maps camera coordinates to world
// coordinates and obeys dR/dt = R [ω_cam]× (DESIGN.md, "Conventions"). Optionally also the
// camera centre's translation and the scene depth it is seen against (docs/translation.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "unshake/motion/scene_depth.h"
#include "unshake/motion/translation.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct GyroIntegrationOptions {
  Eigen::Matrix3d cam_from_imu = Eigen::Matrix3d::Identity();
  int64_t time_offset_ns = 0;                                 // camera_time = imu_time + offset
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();  // in IMU axes, subtracted

  static GyroIntegrationOptions FromCamera(const Camera& camera);
};

class CameraMotion {
 public:
  // Integrates the gyro samples that cover [begin_ns, end_ns] on the camera clock (plus one
  // sample either side). The angular rate is linear between samples and each interval is
  // integrated in closed form to second order (exact for a constant rate).
  // Throws std::invalid_argument if the log does not cover the window.
  static CameraMotion FromGyro(const ImuLog& log, int64_t begin_ns, int64_t end_ns,
                               const GyroIntegrationOptions& options);

  // From samples already in camera axes and on the camera clock (tests, simulations).
  CameraMotion(std::vector<int64_t> t_ns, std::vector<Eigen::Vector3d> rate_cam_rad_s);

  // world_from_cam at camera time t; outside the samples the edge rate is held.
  Eigen::Quaterniond WorldFromCam(int64_t t_ns) const;
  // cam(t_ref)_from_cam(t) = R(t_ref)^T R(t).
  Eigen::Matrix3d RefFromCam(int64_t t_ref_ns, int64_t t_ns) const;
  // Angular rate in camera axes at t (linear between samples).
  Eigen::Vector3d RateCam(int64_t t_ns) const;

  // Adds translation. It moves the image by about f·|τ|/Z, so it needs the scene's depth; with
  // none or a far scene (the default) only rotation moves the image, exactly as before.
  void SetTranslation(CameraTranslation translation, SceneDepth depth);
  // Whether translation moves the image: a translation and a depth that is not far.
  bool has_translation() const;
  const CameraTranslation& translation() const { return translation_; }
  const SceneDepth& depth() const { return depth_; }
  // τ = R(t_ref)^T (c(t) - c(t_ref)): the camera centre's displacement from t_ref to t, in the
  // axes of the camera at t_ref, metres (zero without translation).
  Eigen::Vector3d RefDisplacement(int64_t t_ref_ns, int64_t t_ns) const;

  int64_t begin_ns() const { return t_ns_.front(); }
  int64_t end_ns() const { return t_ns_.back(); }

 private:
  std::vector<int64_t> t_ns_;
  std::vector<Eigen::Vector3d> rate_;
  std::vector<Eigen::Quaterniond> world_from_cam_;  // at t_ns_
  CameraTranslation translation_;
  SceneDepth depth_;
};

// The rotation exp([v]×), for a rotation vector v in radians.
Eigen::Quaterniond ExpMap(const Eigen::Vector3d& v);

}  // namespace unshake
