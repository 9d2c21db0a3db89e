// Checked time conversions, fractions, and the exposure-in-log check with its unit suggestion.
#include "unshake/sensor/time_values.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace unshake {
namespace {

std::string Message(const ImuLog& log, double start_s, double end_s, double offset_s) {
  try {
    RequireExposureInLog(log, start_s, end_s, offset_s, "--exposure-start");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// 100 Hz from 767.700 s to 768.000 s on the IMU clock.
ImuLog Log() {
  SensorSeries gyro;
  for (int i = 0; i <= 30; ++i) {
    gyro.t_ns.push_back(767700000000 + i * 10000000LL);
    gyro.values.emplace_back(0, 0, 0);
  }
  return ImuLog(gyro, {}, {}, "imu.txt");
}

TEST(TimeValues, ConversionsRefuseWhatHasNoInt64Nanoseconds) {
  EXPECT_EQ(TrySecondsToNs(767.767659), 767767659000);
  EXPECT_EQ(TrySecondsToNs(-1.5), -1500000000);
  EXPECT_FALSE(TrySecondsToNs(767767659000.0));  // 7.7e20 ns > INT64_MAX (9.2e18)
  EXPECT_FALSE(TrySecondsToNs(std::nan("")));
  EXPECT_FALSE(TrySecondsToNs(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(TrySecondsToNs(-1e300));
  EXPECT_THROW(CheckedSecondsToNs(1e300, "--exposure"), std::invalid_argument);
  EXPECT_EQ(CheckedSecondsToNs(0.02, "--exposure"), 20000000);
}

TEST(TimeValues, DurationsAsDecimalsOrFractions) {
  EXPECT_DOUBLE_EQ(ParseDurationText("0.02"), 0.02);
  EXPECT_DOUBLE_EQ(ParseDurationText("1/50"), 0.02);
  EXPECT_DOUBLE_EQ(ParseDurationText("1/8000"), 1.0 / 8000);
  EXPECT_TRUE(std::isnan(ParseDurationText("fast")));
  EXPECT_TRUE(std::isnan(ParseDurationText("1/fifty")));
  EXPECT_TRUE(std::isnan(ParseDurationText("0.02s")));
  EXPECT_TRUE(std::isinf(ParseDurationText("1/0")));  // refused by the callers' range checks
}

TEST(TimeValues, ExposureOutsideTheLogSuggestsTheUnit) {
  const ImuLog log = Log();
  EXPECT_EQ(Message(log, 767.8, 767.82, 0), "");
  // The camera clock is the IMU clock + the offset: 0.1 s later here.
  EXPECT_EQ(Message(log, 768.05, 768.07, 0.1), "");
  const std::string ns = Message(log, 767767659000.0, 767767659000.02, 0);
  EXPECT_NE(ns.find("the log covers 767.700-768.000 s"), std::string::npos) << ns;
  EXPECT_NE(ns.find("did you mean 767.767659 (nanoseconds?)"), std::string::npos) << ns;
  const std::string ms = Message(log, 767767.659, 767767.679, 0);
  EXPECT_NE(ms.find("did you mean 767.767659 (milliseconds?)"), std::string::npos) << ms;
  // Just past the end: no unit to suggest, but where the exposure ends.
  const std::string late = Message(log, 767.99, 768.01, 0);
  EXPECT_NE(late.find("ends at 768.01 s"), std::string::npos) << late;
  EXPECT_EQ(late.find("did you mean"), std::string::npos) << late;
  EXPECT_NE(Message(log, std::nan(""), std::nan(""), 0), "");
}

}  // namespace
}  // namespace unshake
