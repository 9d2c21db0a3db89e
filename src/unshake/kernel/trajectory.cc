#include "unshake/kernel/trajectory.h"

#include <algorithm>
#include <cmath>

#include "unshake/util/errors.h"

namespace unshake {

double Trajectory::MaxStepPx() const {
  double step = 0;
  for (std::size_t i = 1; i < displacement_px.size(); ++i) {
    step = std::max(step, (displacement_px[i] - displacement_px[i - 1]).norm());
  }
  return step;
}

double Trajectory::MaxExtentPx() const {
  double extent = 0;
  for (const auto& d : displacement_px) extent = std::max(extent, d.cwiseAbs().maxCoeff());
  return extent;
}

double Trajectory::SpanPx() const {
  if (displacement_px.empty()) return 0;
  Eigen::Vector2d lo = displacement_px.front(), hi = lo;
  for (const auto& d : displacement_px) {
    lo = lo.cwiseMin(d);
    hi = hi.cwiseMax(d);
  }
  return (hi - lo).maxCoeff();
}

Eigen::Vector2d Trajectory::MeanPx() const {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& d : displacement_px) mean += d;
  return displacement_px.empty()
             ? mean
             : Eigen::Vector2d(mean / static_cast<double>(displacement_px.size()));
}

void Trajectory::ShiftBy(const Eigen::Vector2d& offset) {
  for (auto& d : displacement_px) d -= offset;
}

Eigen::Vector3d RowWarp::LensRayPx(const Camera& c, const Eigen::Vector2d& p) {
  const Eigen::Vector3d ray = c.PixelToRay(p);
  return {c.fx * ray.x() + c.cx * ray.z(), c.fy * ray.y() + c.cy * ray.z(), ray.z()};
}

Eigen::Vector2d RowWarp::ApplyToLensRay(const Eigen::Vector3d& ray_px,
                                        double inverse_depth_m) const {
  const Camera& c = *lens_camera;
  Eigen::Vector3d h = rotation_px * ray_px;
  if (inverse_depth_m != 0) {
    h += (h.z() * inverse_depth_m / (1 - inverse_depth_m * translation_z_m)) * translation_px;
  }
  return c.RayToPixel({(h.x() - c.cx * h.z()) / c.fx, (h.y() - c.cy * h.z()) / c.fy, h.z()});
}

std::vector<RowWarp> RowWarps(const CameraMotion& motion, const Camera& camera,
                              const Exposure& exposure, double y, int samples) {
  Require(samples > 0, "trajectory needs at least one sample");
  const Eigen::Matrix3d K = camera.K();
  const Eigen::Matrix3d K_inv = K.inverse();
  const int64_t t_ref = exposure.reference_ns();
  const int64_t row_start = exposure.RowStartNs(y, camera.height);
  const bool translation = motion.has_translation();
  // One copy of the camera for the row's warps, only where the lens needs it.
  const std::shared_ptr<const Camera> lens_camera =
      camera.lens.is_pinhole() ? nullptr : std::make_shared<const Camera>(camera);
  std::vector<RowWarp> warps(samples);
  for (int j = 0; j < samples; ++j) {
    const int64_t t =
        row_start + std::llround((j + 0.5) / samples * static_cast<double>(exposure.duration_ns));
    warps[j].rotation_px = K * motion.RefFromCam(t_ref, t) * K_inv;
    warps[j].lens_camera = lens_camera;
    if (translation) {
      const Eigen::Vector3d tau = motion.RefDisplacement(t_ref, t);
      warps[j].translation_px = K * tau;
      warps[j].translation_z_m = tau.z();
    }
  }
  return warps;
}

double WarpInverseDepth(const CameraMotion& motion, const Camera& camera,
                        const Eigen::Vector2d& p) {
  return motion.has_translation() ? motion.depth().InverseDepthAt(p, camera.width, camera.height)
                                  : 0.0;
}

Trajectory WarpTrajectory(const std::vector<RowWarp>& warps, const Eigen::Vector2d& p,
                          double inverse_depth_m) {
  Trajectory trajectory;
  trajectory.displacement_px.resize(warps.size());
  trajectory.weight.assign(warps.size(), 1.0);
  if (!warps.empty() && warps[0].lens_camera) {
    const Eigen::Vector3d ray_px = RowWarp::LensRayPx(*warps[0].lens_camera, p);
    for (std::size_t j = 0; j < warps.size(); ++j) {
      trajectory.displacement_px[j] = p - warps[j].ApplyToLensRay(ray_px, inverse_depth_m);
    }
    return trajectory;
  }
  for (std::size_t j = 0; j < warps.size(); ++j) {
    trajectory.displacement_px[j] = p - warps[j].Apply(p, inverse_depth_m);
  }
  return trajectory;
}

int DenseSampleCount(int probe_samples, double probe_step_px, double max_step_px) {
  constexpr int kMaxSamples = 1 << 16;
  if (probe_step_px <= max_step_px) return probe_samples;
  // The path is smooth at the probe's scale: scaling the count scales the step (10% spare).
  return std::min(kMaxSamples,
                  static_cast<int>(std::ceil(probe_samples * probe_step_px / max_step_px * 1.1)));
}

Trajectory PixelTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p, int samples) {
  return WarpTrajectory(RowWarps(motion, camera, exposure, p.y(), samples), p,
                        WarpInverseDepth(motion, camera, p));
}

Trajectory DenseTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p, double max_step_px) {
  constexpr int kProbe = 64;
  Trajectory probe = PixelTrajectory(motion, camera, exposure, p, kProbe);
  const int samples = DenseSampleCount(kProbe, probe.MaxStepPx(), max_step_px);
  if (samples == kProbe) return probe;
  return PixelTrajectory(motion, camera, exposure, p, samples);
}

}  // namespace unshake
