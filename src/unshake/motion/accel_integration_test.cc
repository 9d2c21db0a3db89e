#include "unshake/motion/accel_integration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

// A synthetic hand-held capture: the camera turns at a constant rate, gravity is tilted in the
// world, and the camera centre oscillates (5 Hz, like hand tremor) and drifts at `drift_m_s`.
// The IMU's axes differ from the camera's, and its clock is offset.
struct Capture {
  Eigen::Vector3d rate_cam = Eigen::Vector3d(0.3, -0.5, 0.2);  // rad/s
  Eigen::Vector3d amplitude_m = Eigen::Vector3d(0.002, -0.0015, 0.001);
  Eigen::Vector3d drift_m_s = Eigen::Vector3d::Zero();
  double frequency_hz = 5.0, phase = 0.7;
  Eigen::Vector3d gravity_world =
      9.81 * Eigen::Vector3d(0.3, 0.9, -0.2).normalized();  // not along any axis
  Eigen::Matrix3d cam_from_imu;
  int64_t offset_ns = 7 * kMs;

  Capture() { cam_from_imu << 0, -1, 0, 1, 0, 0, 0, 0, 1; }

  // World = camera axes at camera time 0.
  Eigen::Quaterniond WorldFromCam(double s) const { return ExpMap(rate_cam * s); }
  Eigen::Vector3d Position(double s) const {
    const double w = 2 * M_PI * frequency_hz;
    return amplitude_m * std::sin(w * s + phase) + drift_m_s * s;
  }
  Eigen::Vector3d Acceleration(double s) const {
    const double w = 2 * M_PI * frequency_hz;
    return -w * w * amplitude_m * std::sin(w * s + phase);
  }
  // 200 Hz gyro and accelerometer over [0, 1] s of camera time.
  ImuLog Log() const {
    SensorSeries gyro, accel;
    for (int i = 0; i <= 200; ++i) {
      const double s = i * 0.005;
      const int64_t imu_t = i * 5 * kMs - offset_ns;
      gyro.t_ns.push_back(imu_t);
      gyro.values.push_back(cam_from_imu.transpose() * rate_cam);
      // Specific force f = a - g, in camera axes, then IMU axes.
      const Eigen::Vector3d f_cam = WorldFromCam(s).conjugate() * (Acceleration(s) - gravity_world);
      accel.t_ns.push_back(imu_t);
      accel.values.push_back(cam_from_imu.transpose() * f_cam);
    }
    return ImuLog(gyro, accel);
  }
  AccelIntegrationOptions Options() const {
    AccelIntegrationOptions o;
    o.cam_from_imu = cam_from_imu;
    o.time_offset_ns = offset_ns;
    return o;
  }
};

// The largest error of the recovered displacement τ(t) = R_ref^T (c(t) - c_ref) over the window.
double WorstDisplacementError(const Capture& c, const AccelIntegrationOptions& options,
                              int64_t begin, int64_t end, double* largest,
                              AccelIntegrationResult* out = nullptr) {
  const ImuLog log = c.Log();
  GyroIntegrationOptions gyro;
  gyro.cam_from_imu = c.cam_from_imu;
  gyro.time_offset_ns = c.offset_ns;
  CameraMotion motion = CameraMotion::FromGyro(log, begin, end, gyro);
  AccelIntegrationResult r = IntegrateAccelerometer(log, motion, begin, end, options);
  motion.SetTranslation(r.translation, SceneDepth::Constant(1.0));
  const int64_t ref = (begin + end) / 2;
  double worst = 0;
  *largest = 0;
  for (int64_t t = begin; t <= end; t += kMs) {
    const Eigen::Vector3d truth =
        c.WorldFromCam(ref * 1e-9).conjugate() * (c.Position(t * 1e-9) - c.Position(ref * 1e-9));
    worst = std::max(worst, (motion.RefDisplacement(ref, t) - truth).norm());
    *largest = std::max(*largest, truth.norm());
  }
  if (out) *out = r;
  return worst;
}

TEST(AccelIntegration, RecoversTheDisplacementWithTiltedGravityAndAnInitialVelocity) {
  const Capture c;
  const int64_t begin = 400 * kMs, end = 500 * kMs;  // a 100 ms exposure
  AccelIntegrationOptions o = c.Options();
  o.window_ns = 400 * kMs;  // two whole tremor periods: their mean velocity is zero
  double largest;
  AccelIntegrationResult r;
  const double worst = WorstDisplacementError(c, o, begin, end, &largest, &r);
  // The camera really moves (millimetres) and starts the exposure moving.
  const double w = 2 * M_PI * c.frequency_hz;
  const Eigen::Vector3d v_begin_world = w * c.amplitude_m * std::cos(w * 0.4 + c.phase);
  ASSERT_GT(largest, 1e-3);
  ASSERT_GT(v_begin_world.norm(), 0.02);
  // Measured: 7.8 µm of 3.8 mm (0.21%); asserted at twice that.
  EXPECT_LT(worst, 0.004 * largest);
  const Eigen::Vector3d v_begin_cam = c.WorldFromCam(0.4).conjugate() * v_begin_world;
  EXPECT_LT((r.initial_velocity_cam_m_s - v_begin_cam).norm(), 0.01 * v_begin_cam.norm());
  const Eigen::Vector3d g_cam = c.WorldFromCam(0.4).conjugate() * c.gravity_world;
  EXPECT_LT((r.gravity_cam_m_s2 - g_cam).norm(), 0.01);
  EXPECT_NEAR(r.max_displacement_m, largest, 0.5 * largest);
}

TEST(AccelIntegration, AWrongKnownVelocityIsNoticed) {
  // The same capture, told a wrong start velocity: the check above can fail.
  const Capture c;
  AccelIntegrationOptions o = c.Options();
  o.window_ns = 400 * kMs;
  o.known_initial_velocity = true;
  o.initial_velocity_cam_m_s = Eigen::Vector3d(0.05, 0, 0);
  double largest;
  const double worst = WorstDisplacementError(c, o, 400 * kMs, 500 * kMs, &largest);
  EXPECT_GT(worst, 0.1 * largest);
}

TEST(AccelIntegration, AKnownInitialVelocityRecoversADrift) {
  // A steady 5 cm/s drift cannot be told from rest by the window: it must be given.
  Capture c;
  c.drift_m_s = Eigen::Vector3d(0.05, 0.0, -0.02);
  const int64_t begin = 400 * kMs, end = 480 * kMs;
  AccelIntegrationOptions o = c.Options();
  o.window_ns = 400 * kMs;
  const double w = 2 * M_PI * c.frequency_hz;
  const Eigen::Vector3d v_world = w * c.amplitude_m * std::cos(w * 0.4 + c.phase) + c.drift_m_s;
  o.known_initial_velocity = true;
  o.initial_velocity_cam_m_s = c.WorldFromCam(0.4).conjugate() * v_world;
  double largest;
  const double known = WorstDisplacementError(c, o, begin, end, &largest);
  EXPECT_LT(known, 0.01 * largest);
  o.known_initial_velocity = false;  // the zero-mean-velocity assumption misses the drift
  const double assumed = WorstDisplacementError(c, o, begin, end, &largest);
  EXPECT_GT(assumed, 0.2 * largest);
}

TEST(AccelIntegration, NeedsAnAccelerometerCoveringTheExposure) {
  const Capture c;
  const ImuLog with = c.Log();
  const ImuLog gyro_only(with.gyro_rad_s());
  const CameraMotion motion = CameraMotion::FromGyro(with, 400 * kMs, 500 * kMs, {});
  EXPECT_THROW(IntegrateAccelerometer(gyro_only, motion, 400 * kMs, 500 * kMs, {}),
               std::invalid_argument);
  SensorSeries short_accel;
  for (int i = 0; i < 50; ++i) {
    short_accel.t_ns.push_back(with.accel_m_s2().t_ns[i]);
    short_accel.values.push_back(with.accel_m_s2().values[i]);
  }
  const ImuLog partial(with.gyro_rad_s(), short_accel);
  EXPECT_THROW(IntegrateAccelerometer(partial, motion, 400 * kMs, 500 * kMs, {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace unshake
