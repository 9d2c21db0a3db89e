#include "unshake/motion/accel_integration.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {

AccelIntegrationOptions AccelIntegrationOptions::FromGyro(const GyroIntegrationOptions& gyro) {
  AccelIntegrationOptions o;
  o.cam_from_imu = gyro.cam_from_imu;
  o.time_offset_ns = gyro.time_offset_ns;
  o.gyro_bias_rad_s = gyro.gyro_bias_rad_s;
  return o;
}

void AccelIntegrationOptions::Validate() const {
  Require(window_ns >= 0, "accelerometer integration: the window must not be negative");
  Require(cam_from_imu.allFinite() && gyro_bias_rad_s.allFinite() &&
              initial_velocity_cam_m_s.allFinite(),
          "accelerometer integration: options must be finite");
}

AccelIntegrationResult IntegrateAccelerometer(const ImuLog& log, const CameraMotion& motion,
                                              int64_t begin_ns, int64_t end_ns,
                                              const AccelIntegrationOptions& options) {
  options.Validate();
  Require(begin_ns <= end_ns, "accelerometer integration: empty interval");
  const SensorSeries& accel = log.accel_m_s2();
  Require(accel.size() >= 2,
          "translation from the accelerometer needs accelerometer samples in " + log.source());
  const int64_t offset = options.time_offset_ns;
  const int64_t a_first = accel.t_ns.front() + offset, a_last = accel.t_ns.back() + offset;
  Require(a_first <= begin_ns && a_last >= end_ns,
          "the accelerometer of " + log.source() + " does not cover the exposure");
  // The window: centred on the interval, at least the interval, inside both sensors' logs.
  const int64_t mid = begin_ns + (end_ns - begin_ns) / 2;
  int64_t w0 =
      std::max({std::min(begin_ns, mid - options.window_ns / 2), a_first, log.begin_ns() + offset});
  int64_t w1 =
      std::min({std::max(end_ns, mid + options.window_ns / 2), a_last, log.end_ns() + offset});
  GyroIntegrationOptions gyro;
  gyro.cam_from_imu = options.cam_from_imu;
  gyro.time_offset_ns = offset;
  gyro.gyro_bias_rad_s = options.gyro_bias_rad_s;
  // The rotation over the whole window (a gyro gap outside the exposure shrinks it back).
  CameraMotion rotation = [&] {
    try {
      return CameraMotion::FromGyro(log, w0, w1, gyro);
    } catch (const std::invalid_argument&) {
      w0 = begin_ns;
      w1 = end_ns;
      return CameraMotion::FromGyro(log, w0, w1, gyro);
    }
  }();
  // Accelerometer samples spanning [w0, w1], on the camera clock.
  const auto& ta = accel.t_ns;
  std::size_t lo = std::upper_bound(ta.begin(), ta.end(), w0 - offset) - ta.begin();
  if (lo > 0) --lo;
  std::size_t hi = std::lower_bound(ta.begin(), ta.end(), w1 - offset) - ta.begin();
  hi = std::min(hi + 1, ta.size());
  if (hi - lo < 2) {
    lo = std::min(lo, ta.size() - 2);
    hi = lo + 2;
  }
  const std::size_t n = hi - lo;
  std::vector<int64_t> t(n);
  std::vector<Eigen::Vector3d> a(n);  // first the specific force in world axes
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = ta[lo + k] + offset;
    a[k] = rotation.WorldFromCam(t[k]) * (options.cam_from_imu * accel.values[lo + k]);
  }
  // Gravity: minus the mean specific force (time-weighted; the mean acceleration is zero).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const double span_s = (t.back() - t.front()) * 1e-9;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    mean += 0.5 * (a[k] + a[k + 1]) * ((t[k + 1] - t[k]) * 1e-9);
  }
  const Eigen::Vector3d gravity = -mean / span_s;
  for (auto& v : a) v += gravity;
  // Twice, in closed form for an acceleration linear between samples, from rest at t[0].
  std::vector<Eigen::Vector3d> velocity(n, Eigen::Vector3d::Zero()),
      position(n, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double h = (t[k + 1] - t[k]) * 1e-9;
    velocity[k + 1] = velocity[k] + 0.5 * h * (a[k] + a[k + 1]);
    position[k + 1] = position[k] + h * velocity[k] + h * h / 6.0 * (2 * a[k] + a[k + 1]);
  }
  // Velocity at `begin` of the path so far (inside its interval, by the same closed form).
  std::size_t b = std::upper_bound(t.begin(), t.end(), begin_ns) - t.begin();
  b = std::clamp<std::size_t>(b, 1, n - 1) - 1;
  auto velocity_at = [&](std::size_t k, int64_t when) {
    const double h = (t[k + 1] - t[k]) * 1e-9, s = (when - t[k]) * 1e-9;
    return Eigen::Vector3d(velocity[k] + a[k] * s + (a[k + 1] - a[k]) * (s * s / (2 * h)));
  };
  // The unknown initial velocity, constant over the window: no mean velocity (the camera ends
  // the window where it began), or what is known at `begin`.
  const Eigen::Quaterniond world_from_begin = rotation.WorldFromCam(begin_ns);
  const Eigen::Vector3d v0 =
      options.known_initial_velocity
          ? Eigen::Vector3d(world_from_begin * options.initial_velocity_cam_m_s -
                            velocity_at(b, begin_ns))
          : Eigen::Vector3d(-(position.back() - position.front()) / span_s);
  for (std::size_t k = 0; k < n; ++k) {
    velocity[k] += v0;
    position[k] += v0 * ((t[k] - t[0]) * 1e-9);
  }
  AccelIntegrationResult result;
  result.gravity_cam_m_s2 = world_from_begin.conjugate() * gravity;
  result.initial_velocity_cam_m_s = world_from_begin.conjugate() * velocity_at(b, begin_ns);
  result.window_begin_ns = t.front();
  result.window_end_ns = t.back();
  result.samples = static_cast<int>(n);
  // Keep the samples spanning the exposure, in the world axes of `motion`.
  std::size_t e = std::lower_bound(t.begin(), t.end(), end_ns) - t.begin();
  e = std::min(e, n - 1);
  const Eigen::Matrix3d motion_from_window =
      (motion.WorldFromCam(begin_ns) * world_from_begin.conjugate()).toRotationMatrix();
  std::vector<int64_t> kept_t;
  std::vector<Eigen::Vector3d> kept_position, kept_velocity;
  for (std::size_t k = b; k <= e; ++k) {
    kept_t.push_back(t[k]);
    kept_position.push_back(motion_from_window * position[k]);
    kept_velocity.push_back(motion_from_window * velocity[k]);
  }
  result.translation = CameraTranslation::FromSamples(std::move(kept_t), std::move(kept_position),
                                                      std::move(kept_velocity));
  const Eigen::Vector3d start = result.translation.PositionWorld(begin_ns);
  for (std::size_t k = b; k <= e; ++k) {
    const int64_t when = std::clamp(t[k], begin_ns, end_ns);
    result.max_displacement_m = std::max(result.max_displacement_m,
                                         (result.translation.PositionWorld(when) - start).norm());
  }
  return result;
}

}  // namespace unshake
