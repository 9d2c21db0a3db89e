#include "unshake/calib/log_bias.h"

#include <gtest/gtest.h>

#include <cmath>

#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/biased_log.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

// A camera that swings back and forth about all three axes (whole periods: no net rotation),
// seen by a gyro with a constant bias, sampled at 200 Hz over `seconds`.
ImuLog SwingingLog(double seconds, const Eigen::Vector3d& bias) {
  SensorSeries gyro;
  const int n = static_cast<int>(seconds * 200) + 1;
  for (int i = 0; i < n; ++i) {
    const double t = i / 200.0;
    gyro.t_ns.push_back(static_cast<int64_t>(std::llround(t * 1e9)));
    gyro.values.push_back(bias + Eigen::Vector3d(0.5 * std::cos(2 * M_PI * t),
                                                 -0.3 * std::sin(4 * M_PI * t),
                                                 0.2 * std::cos(M_PI * t)));
  }
  return ImuLog(gyro);
}

TEST(LogBias, IsTheGyroMeanOfACameraThatEndsWhereItStarted) {
  const Eigen::Vector3d bias(0.02, -0.015, 0.007);
  const LogBias b = EstimateLogBias(SwingingLog(60, bias));
  EXPECT_TRUE(b.usable);
  EXPECT_NEAR(b.span_s, 60, 1e-9);
  EXPECT_LT((b.bias_rad_s - bias).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(LogBias, AShortLogIsNotUsable) {
  const LogBias b = EstimateLogBias(SwingingLog(5, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(b.usable);
  EXPECT_NEAR(b.span_s, 5, 1e-9);
  EXPECT_THROW(EstimateLogBias(SwingingLog(5, Eigen::Vector3d::Zero()), -1), std::invalid_argument);
}

// A gap counts at its length: 1 rad/s sampled each second for 9 s, 3 rad/s from 10 s on, and no
// sample between 10 and 20 s. The gap weighs its 10 s at 3 rad/s (30 rad), not its one sample:
// (9 × 1 + 2 for the 9-10 s step + 30) / 20 s = 2.05 rad/s, where the samples' own mean is 1.33.
TEST(LogBias, WeighsSamplesByTime) {
  SensorSeries gyro;
  for (int i = 0; i <= 9; ++i) {
    gyro.t_ns.push_back(i * 1'000'000'000LL);
    gyro.values.push_back(Eigen::Vector3d::Constant(1.0));
  }
  for (int64_t t_ns : {10'000'000'000LL, 20'000'000'000LL}) {
    gyro.t_ns.push_back(t_ns);
    gyro.values.push_back(Eigen::Vector3d::Constant(3.0));
  }
  const LogBias b = EstimateLogBias(ImuLog(gyro), 0);
  EXPECT_NEAR(b.bias_rad_s.x(), 2.05, 1e-12);
  EXPECT_NEAR(b.span_s, 20, 1e-12);
}

// The premise on a real phone's log: over its 186 s the recorded gyro's mean is within
// 0.003 rad/s of zero, so a bias added to it is found to that.
TEST(LogBias, FindsABiasAddedToARealPhoneLog) {
  UNSHAKE_REQUIRE_DATA(path, "phone_gyro/gyro_train.txt");
  const ImuLog raw = ReadImuLog(path);
  const Eigen::Vector3d bias(0.025, -0.01, 0.018);
  const LogBias b = EstimateLogBias(testing::WithGyroBias(raw, bias));
  ASSERT_TRUE(b.usable);
  EXPECT_LT((b.bias_rad_s - bias).cwiseAbs().maxCoeff(), 0.003);
}

}  // namespace
}  // namespace unshake
