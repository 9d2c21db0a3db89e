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

std::vector<Eigen::Matrix3d> RowWarps(const CameraMotion& motion, const Camera& camera,
                                      const Exposure& exposure, double y, int samples) {
  Require(samples > 0, "trajectory needs at least one sample");
  const Eigen::Matrix3d K = camera.K();
  const Eigen::Matrix3d K_inv = K.inverse();
  const int64_t t_ref = exposure.reference_ns();
  const int64_t row_start = exposure.RowStartNs(y, camera.height);
  std::vector<Eigen::Matrix3d> warps(samples);
  for (int j = 0; j < samples; ++j) {
    const int64_t t =
        row_start + std::llround((j + 0.5) / samples * static_cast<double>(exposure.duration_ns));
    warps[j] = K * motion.RefFromCam(t_ref, t) * K_inv;
  }
  return warps;
}

Trajectory WarpTrajectory(const std::vector<Eigen::Matrix3d>& warps, const Eigen::Vector2d& p) {
  Trajectory trajectory;
  trajectory.displacement_px.resize(warps.size());
  trajectory.weight.assign(warps.size(), 1.0);
  const Eigen::Vector3d ph(p.x(), p.y(), 1.0);
  for (std::size_t j = 0; j < warps.size(); ++j) {
    const Eigen::Vector3d h = warps[j] * ph;
    trajectory.displacement_px[j] = p - h.head<2>() / h.z();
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
  return WarpTrajectory(RowWarps(motion, camera, exposure, p.y(), samples), p);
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
