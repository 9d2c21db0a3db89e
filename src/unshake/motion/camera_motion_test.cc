#include "unshake/motion/camera_motion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace unshake {
namespace {

constexpr int64_t kMs = 1000000;

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(CameraMotion, ConstantRateGivesAngleRateTimesTime) {
  const Eigen::Vector3d rate(0.3, -0.7, 1.1);  // rad/s
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> w;
  for (int i = 0; i <= 200; ++i) {  // 200 Hz for 1 s
    t.push_back(i * 5 * kMs);
    w.push_back(rate);
  }
  const CameraMotion motion(t, w);
  for (int64_t q : {0 * kMs, 1 * kMs, 333 * kMs, 1000 * kMs}) {
    const Eigen::Quaterniond expected = ExpMap(rate * (q * 1e-9));
    EXPECT_LT(AngleBetween(motion.WorldFromCam(q), expected), 1e-9) << q;
  }
  // Relative rotation between two times depends only on the interval.
  const Eigen::AngleAxisd rel(motion.RefFromCam(100 * kMs, 350 * kMs));
  EXPECT_NEAR(rel.angle(), rate.norm() * 0.25, 1e-9);
  EXPECT_LT((rel.axis() - rate.normalized()).norm(), 1e-9);
}

// Coning: R(t) = Rz(Ωt) Rx(α) Rz(-Ωt). Its body rate ω = Ω (R^T e_z - e_z) has a rotating axis,
// so a first-order integrator drifts; ours must follow the closed form.
TEST(CameraMotion, ConingMotionFollowsTheClosedForm) {
  const double omega = 2 * M_PI * 2.0, alpha = 0.2;
  auto truth = [&](double s) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(omega * s, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(-omega * s, Eigen::Vector3d::UnitZ()));
  };
  std::vector<int64_t> t;
  std::vector<Eigen::Vector3d> w;
  const int64_t dt = 5 * kMs;  // 200 Hz, like a phone
  for (int i = 0; i <= 200; ++i) {
    const double s = i * dt * 1e-9;
    t.push_back(i * dt);
    w.push_back(omega *
                (truth(s).conjugate() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()));
  }
  const CameraMotion motion(t, w);
  const Eigen::Quaterniond start = truth(0);
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const int64_t q = i * kMs;
    const Eigen::Quaterniond expected = start.conjugate() * truth(q * 1e-9);
    worst = std::max(worst, AngleBetween(motion.WorldFromCam(q), expected));
  }
  // Two full coning cycles at 200 Hz; a rectangle rule would drift by ~1e-3 rad.
  EXPECT_LT(worst, 2e-4);
}

TEST(CameraMotion, FromGyroAppliesAxesOffsetAndBias) {
  SensorSeries gyro;
  for (int i = 0; i <= 100; ++i) {
    gyro.t_ns.push_back(1000 * kMs + i * 10 * kMs);
    gyro.values.emplace_back(0.5 + 0.1, 0.0 - 0.2, 0.0);  // true (0.5, 0, 0) plus bias
  }
  const ImuLog log(gyro);
  GyroIntegrationOptions options;
  options.cam_from_imu << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // a quarter turn about z
  options.time_offset_ns = 30 * kMs;                   // camera = imu + 30 ms
  options.gyro_bias_rad_s = Eigen::Vector3d(0.1, -0.2, 0.0);
  const CameraMotion motion = CameraMotion::FromGyro(log, 1100 * kMs, 1500 * kMs, options);
  EXPECT_LT((motion.RateCam(1200 * kMs) - Eigen::Vector3d(0, 0.5, 0)).norm(), 1e-12);
  EXPECT_EQ(motion.begin_ns(), 1100 * kMs);  // the sample at imu 1070 ms is camera 1100 ms
  // Outside the log on the camera clock: imu 1000 ms is camera 1030 ms, so 1020 is not covered.
  EXPECT_THROW(CameraMotion::FromGyro(log, 1020 * kMs, 1500 * kMs, options), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
