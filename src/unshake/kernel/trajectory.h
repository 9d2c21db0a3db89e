// Where a pixel's light comes from during its exposure: d(t) = p - q(t), with
// q(t) = π(K R(t_ref)^T R(t) K^-1 p) (DESIGN.md, "Conventions"), plus the parallax of the
// camera's translation when the motion has one (docs/translation.md). With a distorting lens
// the pixel is undistorted to its ray, turned, and distorted back (docs/photo.md, "Lenses").
#pragma once

#include <Eigen/Core>
#include <memory>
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
  double MaxExtentPx() const;      // the largest |d| component
  double SpanPx() const;           // the bounding box's longer side (the kernel's extent)
  Eigen::Vector2d MeanPx() const;  // unweighted
  void ShiftBy(const Eigen::Vector2d& offset);  // every displacement minus `offset`
};

// One sample time's warp p -> q = π(h). With A = K R(t_ref)^T R(t) K^-1, τ the camera centre's
// displacement (cam(t_ref) axes) and ρ = 1/Z the inverse depth of the fronto-parallel scene
// plane the pixel sees: h = A p + (A p)_z ρ / (1 - ρ τ_z) K τ. Without translation, h = A p.
// Through a distorting lens, p is replaced by K times the ray the lens gives pixel p, and q is
// where the lens puts the ray K⁻¹ h (h is linear in p, so the ray's scale does not matter).
struct RowWarp {
  Eigen::Matrix3d rotation_px;                               // A
  Eigen::Vector3d translation_px = Eigen::Vector3d::Zero();  // K τ (px·m)
  double translation_z_m = 0;                                // τ_z
  // The camera whose lens distorts; null for a pinhole camera, whose warps are plain matrices.
  std::shared_ptr<const Camera> lens_camera;

  Eigen::Vector2d Apply(const Eigen::Vector2d& p, double inverse_depth_m) const {
    if (lens_camera) return ApplyToLensRay(LensRayPx(*lens_camera, p), inverse_depth_m);
    Eigen::Vector3d h = rotation_px * Eigen::Vector3d(p.x(), p.y(), 1.0);
    if (inverse_depth_m != 0) {
      h += (h.z() * inverse_depth_m / (1 - inverse_depth_m * translation_z_m)) * translation_px;
    }
    return h.head<2>() / h.z();
  }

  // K times the ray the lens gives pixel `p`: what the lens warps take, the same at every
  // sample time (so a trajectory undistorts its pixel once).
  static Eigen::Vector3d LensRayPx(const Camera& camera, const Eigen::Vector2d& p);
  // The warp of a pixel through the lens, given its LensRayPx.
  Eigen::Vector2d ApplyToLensRay(const Eigen::Vector3d& ray_px, double inverse_depth_m) const;
};

// The warps at `samples` midpoint times t_j of the exposure window of row `y`. Pixels of one
// row share them.
std::vector<RowWarp> RowWarps(const CameraMotion& motion, const Camera& camera,
                              const Exposure& exposure, double y, int samples);

// The inverse depth the warps use at pixel `p`: the motion's scene depth there, or 0 (far)
// when the motion has no translation.
double WarpInverseDepth(const CameraMotion& motion, const Camera& camera, const Eigen::Vector2d& p);

// The displacements d_j = p - q_j of pixel `p`, seeing the scene at `inverse_depth_m`.
Trajectory WarpTrajectory(const std::vector<RowWarp>& warps, const Eigen::Vector2d& p,
                          double inverse_depth_m = 0);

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
