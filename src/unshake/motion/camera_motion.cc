#include "unshake/motion/camera_motion.h"

#include <algorithm>

#include "unshake/util/errors.h"

namespace unshake {

Eigen::Quaterniond ExpMap(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1, v.x() / 2, v.y() / 2, v.z() / 2).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

GyroIntegrationOptions GyroIntegrationOptions::FromCamera(const Camera& camera) {
  GyroIntegrationOptions o;
  o.cam_from_imu = camera.cam_from_imu;
  o.time_offset_ns = camera.time_offset_ns;
  return o;
}

// Rotation vector of one interval of length tau whose rate goes linearly from a to b:
// the mean rate plus the second-order (coning) term.
static Eigen::Vector3d IntervalRotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        double tau_s) {
  return 0.5 * (a + b) * tau_s + (tau_s * tau_s / 12.0) * a.cross(b);
}

CameraMotion::CameraMotion(std::vector<int64_t> t_ns, std::vector<Eigen::Vector3d> rate)
    : t_ns_(std::move(t_ns)), rate_(std::move(rate)) {
  Require(t_ns_.size() >= 2 && t_ns_.size() == rate_.size(),
          "camera motion needs at least two samples of time and rate");
  world_from_cam_.resize(t_ns_.size());
  world_from_cam_[0] = Eigen::Quaterniond::Identity();
  for (std::size_t i = 1; i < t_ns_.size(); ++i) {
    Require(t_ns_[i] > t_ns_[i - 1], "camera motion times must increase");
    const double dt = (t_ns_[i] - t_ns_[i - 1]) * 1e-9;
    world_from_cam_[i] =
        (world_from_cam_[i - 1] * ExpMap(IntervalRotation(rate_[i - 1], rate_[i], dt)))
            .normalized();
  }
}

CameraMotion CameraMotion::FromGyro(const ImuLog& log, int64_t begin_ns, int64_t end_ns,
                                    const GyroIntegrationOptions& options) {
  Require(begin_ns <= end_ns, "motion window must not be empty");
  const int64_t offset = options.time_offset_ns;
  // Times past +-292 years (a nanosecond time typed as seconds) would wrap around and pass the
  // coverage check with begin after end, then walk past the log's end.
  int64_t imu_begin_ns = 0, imu_end_ns = 0;
  Require(!__builtin_sub_overflow(begin_ns, offset, &imu_begin_ns) &&
              !__builtin_sub_overflow(end_ns, offset, &imu_end_ns) && imu_begin_ns <= imu_end_ns,
          "the exposure's time minus the time offset is out of range (a time in ns given as s?)");
  log.RequireCoverage(imu_begin_ns, imu_end_ns);
  const auto& t = log.gyro_rad_s().t_ns;
  const auto& w = log.gyro_rad_s().values;
  auto lo = std::upper_bound(t.begin(), t.end(), imu_begin_ns);
  if (lo != t.begin()) --lo;
  auto hi = std::lower_bound(t.begin(), t.end(), imu_end_ns);
  if (hi != t.end()) ++hi;
  std::vector<int64_t> times;
  std::vector<Eigen::Vector3d> rates;
  for (auto it = lo; it != hi; ++it) {
    const std::size_t i = it - t.begin();
    times.push_back(t[i] + offset);
    rates.push_back(options.cam_from_imu * (w[i] - options.gyro_bias_rad_s));
  }
  if (times.size() < 2) {  // a window inside one interval still needs its two ends
    const std::size_t i = std::min<std::size_t>(lo - t.begin(), t.size() - 2);
    times = {t[i] + offset, t[i + 1] + offset};
    rates = {options.cam_from_imu * (w[i] - options.gyro_bias_rad_s),
             options.cam_from_imu * (w[i + 1] - options.gyro_bias_rad_s)};
  }
  return CameraMotion(std::move(times), std::move(rates));
}

Eigen::Vector3d CameraMotion::RateCam(int64_t t) const {
  if (t <= t_ns_.front()) return rate_.front();
  if (t >= t_ns_.back()) return rate_.back();
  const std::size_t i = std::upper_bound(t_ns_.begin(), t_ns_.end(), t) - t_ns_.begin() - 1;
  const double a = static_cast<double>(t - t_ns_[i]) / (t_ns_[i + 1] - t_ns_[i]);
  return (1 - a) * rate_[i] + a * rate_[i + 1];
}

Eigen::Quaterniond CameraMotion::WorldFromCam(int64_t t) const {
  if (t <= t_ns_.front()) {
    return (world_from_cam_.front() * ExpMap(rate_.front() * ((t - t_ns_.front()) * 1e-9)))
        .normalized();
  }
  if (t >= t_ns_.back()) {
    return (world_from_cam_.back() * ExpMap(rate_.back() * ((t - t_ns_.back()) * 1e-9)))
        .normalized();
  }
  const std::size_t i = std::upper_bound(t_ns_.begin(), t_ns_.end(), t) - t_ns_.begin() - 1;
  const double tau = (t - t_ns_[i]) * 1e-9;
  return (world_from_cam_[i] * ExpMap(IntervalRotation(rate_[i], RateCam(t), tau))).normalized();
}

Eigen::Matrix3d CameraMotion::RefFromCam(int64_t t_ref_ns, int64_t t_ns) const {
  return (WorldFromCam(t_ref_ns).conjugate() * WorldFromCam(t_ns)).toRotationMatrix();
}

void CameraMotion::SetTranslation(CameraTranslation translation, SceneDepth depth) {
  translation_ = std::move(translation);
  depth_ = std::move(depth);
}

bool CameraMotion::has_translation() const {
  return translation_.kind() != CameraTranslation::Kind::kNone && !depth_.is_far();
}

Eigen::Vector3d CameraMotion::RefDisplacement(int64_t t_ref_ns, int64_t t_ns) const {
  switch (translation_.kind()) {
    case CameraTranslation::Kind::kNone:
      return Eigen::Vector3d::Zero();
    case CameraTranslation::Kind::kPivot: {
      // The pivot r stays still: R(t) r + c(t) = const, so τ = (I - R_ref^T R(t)) r.
      const Eigen::Vector3d& r = translation_.pivot_cam_m();
      return r - RefFromCam(t_ref_ns, t_ns) * r;
    }
    case CameraTranslation::Kind::kSamples:
      return WorldFromCam(t_ref_ns).conjugate() *
             (translation_.PositionWorld(t_ns) - translation_.PositionWorld(t_ref_ns));
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace unshake
