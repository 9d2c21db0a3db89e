#include "unshake/motion/orientation_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

constexpr double kG = 9.80665;

// A hand that turns about all three axes for `seconds`, sampled at 200 Hz: the gyro reads the
// true rate plus `bias`, the accelerometer gravity alone, the magnetometer a fixed field.
ImuLog DriftingLog(const Eigen::Vector3d& bias, double seconds, bool with_mag,
                   std::vector<Eigen::Quaterniond>* truth) {
  SensorSeries gyro, accel, mag;
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0).normalized()));
  const Eigen::Vector3d field_world(20, 0, -40);  // µT, north and down
  const int n = static_cast<int>(seconds * 200);
  for (int i = 0; i < n; ++i) {
    const double t = i / 200.0;
    const Eigen::Vector3d rate(0.4 * std::sin(1.3 * t), 0.3 * std::sin(0.7 * t + 1),
                               0.5 * std::cos(0.9 * t));
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    gyro.t_ns.push_back(t_ns);
    gyro.values.push_back(rate + bias);
    accel.t_ns.push_back(t_ns);
    accel.values.push_back(q.conjugate() * Eigen::Vector3d(0, 0, kG));
    mag.t_ns.push_back(t_ns);
    mag.values.push_back(q.conjugate() * field_world);
    truth->push_back(q);
    q = (q * ExpMap(rate / 200.0)).normalized();
  }
  return ImuLog(gyro, accel, with_mag ? mag : SensorSeries{}, "simulated drift");
}

double TiltErrorDeg(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& truth) {
  const Eigen::Vector3d up_est = estimate.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0)) * 180 / M_PI;
}

TEST(OrientationFilter, LearnsTheGyroBiasWithTheMagnetometer) {
  const Eigen::Vector3d bias(0.02, -0.015, 0.01);
  std::vector<Eigen::Quaterniond> truth;
  const ImuLog log = DriftingLog(bias, 120, true, &truth);
  const OrientationTrack track = FuseOrientation(log);
  const Eigen::Vector3d learned = track.BiasAt(log.end_ns());
  // Measured: 1.4% of the bias off, 0.05° of tilt.
  EXPECT_LT((learned - bias).norm(), 0.05 * bias.norm()) << learned.transpose();
  EXPECT_LT(TiltErrorDeg(track.world_from_imu.back(), truth.back()), 0.2);
}

// Without a magnetometer, gravity alone still fixes the tilt, and the bias becomes observable
// as the hand turns each axis away from vertical.
TEST(OrientationFilter, KeepsTiltWhereTheGyroAloneDrifts) {
  const Eigen::Vector3d bias(0.02, -0.015, 0.01);
  std::vector<Eigen::Quaterniond> truth;
  const ImuLog log = DriftingLog(bias, 120, false, &truth);
  const OrientationTrack track = FuseOrientation(log);
  // The gyro alone: 120 s × 0.027 rad/s is about 185° of drift.
  Eigen::Quaterniond gyro_only = truth.front();
  const SensorSeries& g = log.gyro_rad_s();
  for (std::size_t i = 1; i < g.size(); ++i)
    gyro_only = (gyro_only * ExpMap(g.values[i - 1] / 200.0)).normalized();
  EXPECT_GT(TiltErrorDeg(gyro_only, truth.back()), 20);
  double worst_late_deg = 0;
  for (std::size_t i = g.size() / 2; i < g.size(); ++i) {
    worst_late_deg = std::max(worst_late_deg, TiltErrorDeg(track.world_from_imu[i], truth[i]));
  }
  // Measured: 0.18° at worst over the second minute, the bias 1.3% off.
  EXPECT_LT(worst_late_deg, 0.5);
  EXPECT_LT((track.BiasAt(log.end_ns()) - bias).norm(), 0.05 * bias.norm());
}

TEST(OrientationFilter, NeedsAnAccelerometer) {
  SensorSeries gyro;
  gyro.t_ns = {0, 5000000};
  gyro.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_THROW(FuseOrientation(ImuLog(gyro)), std::invalid_argument);
}

// The real Android log (500 Hz gyro and accelerometer, hand-held): the filter's "up" follows
// the accelerometer wherever the hand is not accelerating, and the learned bias stays small.
TEST(OrientationFilter, FollowsGravityOnTheRealAndroidLog) {
  UNSHAKE_REQUIRE_DATA(path, "android_capture/gyro_accel.csv");
  const ImuLog log = ReadImuLog(path);
  const OrientationTrack track = FuseOrientation(log);
  const SensorSeries& a = log.accel_m_s2();
  double sum_deg = 0;
  int n = 0;
  for (std::size_t i = a.size() / 2; i < a.size(); ++i) {
    if (std::fabs(a.values[i].norm() / kG - 1) > 0.05) continue;
    const Eigen::Vector3d up =
        track.OrientationAt(a.t_ns[i]).conjugate() * Eigen::Vector3d::UnitZ();
    sum_deg += std::acos(std::clamp(up.dot(a.values[i].normalized()), -1.0, 1.0)) * 180 / M_PI;
    ++n;
  }
  ASSERT_GT(n, 100);
  // Measured: 1.2° on average, a learned bias of 0.004 rad/s.
  EXPECT_LT(sum_deg / n, 2.0);
  EXPECT_LT(track.BiasAt(log.end_ns()).norm(), 0.02);
}

}  // namespace
}  // namespace unshake
