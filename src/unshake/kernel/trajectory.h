// Where a pixel's light comes from during its exposure: d(t) = p - q(t), with
// q(t) = π(K R(t_ref)^T R(t) K^-1 p) (DESIGN.md, "Conventions").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

// Displacements at equally spaced times over one pixel's exposure window, each with a weight
// (1 for a plain exposure; a flutter code's chops can weight them 0 or 1).
struct Trajectory {
  std::vector<Eigen::Vector2d> displacement_px;
  std::vector<double> weight;

  double MaxStepPx() const;
  double MaxExtentPx() const;  // the largest |d| component
};

// The warps p -> q(t) = π(H_j p), H_j = K R(t_ref)^T R(t_j) K^-1, at `samples` midpoint times
// t_j of the exposure window of row `y`. Pixels of one row share them.
std::vector<Eigen::Matrix3d> RowWarps(const CameraMotion& motion, const Camera& camera,
                                      const Exposure& exposure, double y, int samples);

// The displacements d_j = p - q_j of pixel `p` under those warps.
Trajectory WarpTrajectory(const std::vector<Eigen::Matrix3d>& warps, const Eigen::Vector2d& p);

// The samples needed so that consecutive displacements are at most `max_step_px` apart, given
// a trajectory of `probe_samples` samples whose largest step was `probe_step_px`.
int DenseSampleCount(int probe_samples, double probe_step_px, double max_step_px);

// The displacement of pixel `p` at `samples` midpoint times over its row's window.
Trajectory PixelTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p, int samples);

// The same with enough samples that consecutive displacements are at most `max_step_px` apart.
Trajectory DenseTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p,
                           double max_step_px = 0.25);

}  // namespace unshake
