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

Trajectory PixelTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p, int samples) {
  Require(samples > 0, "trajectory needs at least one sample");
  const Eigen::Matrix3d K = camera.K();
  const Eigen::Matrix3d K_inv = K.inverse();
  const int64_t t_ref = exposure.reference_ns();
  const int64_t row_start = exposure.RowStartNs(p.y(), camera.height);
  const Eigen::Vector3d ray = K_inv * Eigen::Vector3d(p.x(), p.y(), 1.0);
  Trajectory trajectory;
  trajectory.displacement_px.resize(samples);
  trajectory.weight.assign(samples, 1.0);
  for (int j = 0; j < samples; ++j) {
    const int64_t t =
        row_start + std::llround((j + 0.5) / samples * static_cast<double>(exposure.duration_ns));
    const Eigen::Vector3d h = K * (motion.RefFromCam(t_ref, t) * ray);
    trajectory.displacement_px[j] = p - h.head<2>() / h.z();
  }
  return trajectory;
}

Trajectory DenseTrajectory(const CameraMotion& motion, const Camera& camera,
                           const Exposure& exposure, const Eigen::Vector2d& p,
                           double max_step_px) {
  constexpr int kProbe = 64, kMaxSamples = 1 << 16;
  Trajectory probe = PixelTrajectory(motion, camera, exposure, p, kProbe);
  const double step = probe.MaxStepPx();
  if (step <= max_step_px) return probe;
  // The path is smooth at this scale: scaling the count scales the step.
  const int samples = std::min(kMaxSamples, static_cast<int>(std::ceil(kProbe * step / max_step_px * 1.1)));
  return PixelTrajectory(motion, camera, exposure, p, samples);
}

}  // namespace unshake
