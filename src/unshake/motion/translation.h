// Where the camera centre goes during an exposure (docs/translation.md). Either the camera turns
// about a point fixed in the world (a wrist, a tripod head) or its path is known from samples
// (the accelerometer, accel_integration.h; simulations).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace unshake {

class CameraTranslation {
 public:
  enum class Kind { kNone, kPivot, kSamples };

  CameraTranslation() = default;  // none: the camera only rotates about its optical centre
  // The camera turns about the point `pivot_cam_m` (camera axes, metres) that stays still in the
  // world, e.g. (0, 0.05, -0.25) for a wrist 25 cm behind and 5 cm below the lens.
  static CameraTranslation AboutPivot(const Eigen::Vector3d& pivot_cam_m);
  // The camera centre's position and velocity at increasing times (camera clock), in the world
  // axes of the CameraMotion it is given to; cubic Hermite between samples (exact for an
  // acceleration linear between samples), constant velocity outside.
  static CameraTranslation FromSamples(std::vector<int64_t> t_ns,
                                       std::vector<Eigen::Vector3d> position_world_m,
                                       std::vector<Eigen::Vector3d> velocity_world_m_s);

  Kind kind() const { return kind_; }
  const Eigen::Vector3d& pivot_cam_m() const { return pivot_cam_m_; }
  // For kSamples: the camera centre at camera time t, world axes, metres.
  Eigen::Vector3d PositionWorld(int64_t t_ns) const;

 private:
  Kind kind_ = Kind::kNone;
  Eigen::Vector3d pivot_cam_m_ = Eigen::Vector3d::Zero();
  std::vector<int64_t> t_ns_;
  std::vector<Eigen::Vector3d> position_, velocity_;
};

}  // namespace unshake
