#include "unshake/sensor/imu_readers.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/testing/test_data.h"
#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  return testing::WriteTestFile("unshake_imu_readers_test", name, text);
}

void ExpectParseError(const std::filesystem::path& path, int line, const std::string& needle) {
  testing::ExpectParseError([](const std::filesystem::path& p) { ReadImuLog(p); }, path, line,
                            needle);
}

double RateHz(const SensorSeries& s) {
  return (static_cast<double>(s.size()) - 1) / ((s.t_ns.back() - s.t_ns.front()) * 1e-9);
}

TEST(CsvReader, FourColumnsWithoutHeader) {
  const auto path = Write("four.csv", "# a comment\n0.0,0.1,0.2,0.3\n\n0.005,-0.1,0,1\n");
  const ImuLog log = ReadImuLog(path);
  ASSERT_EQ(log.gyro_rad_s().size(), 2u);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 5000000);
  EXPECT_EQ(log.gyro_rad_s().values[0], Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_TRUE(log.accel_m_s2().empty());
  EXPECT_TRUE(log.mag_ut().empty());
}

TEST(CsvReader, SevenAndTenColumnsWithHeaderAndComments) {
  const auto seven = Write("seven.csv",
                           "# recorded by hand\nt,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.8\n"
                           "# in between\n0.01,1,2,3,4,5,6\n");
  const ImuLog a = ReadImuLog(seven);
  ASSERT_EQ(a.accel_m_s2().size(), 2u);
  EXPECT_EQ(a.accel_m_s2().values[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(a.accel_m_s2().t_ns[1], 10000000);
  EXPECT_TRUE(a.mag_ut().empty());

  const auto ten = Write("ten.csv",
                         "t,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,0,10,20,30\n"
                         "1,0,0,0,0,0,0,11,21,31\n");
  const ImuLog m = ReadImuLog(ten);
  ASSERT_EQ(m.mag_ut().size(), 2u);
  EXPECT_EQ(m.mag_ut().values[1], Eigen::Vector3d(11, 21, 31));
  EXPECT_EQ(m.gyro_rad_s().t_ns[1], 1000000000);
}

TEST(CsvReader, ErrorsNameTheLine) {
  ExpectParseError(Write("nan.csv", "t,gx,gy,gz\n0,0,0,0\n0.01,nan,0,0\n0.02,0,0,0\n"), 3,
                   "not finite");
  ExpectParseError(Write("order.csv", "0,0,0,0\n0.01,0,0,0\n# c\n0.01,0,0,0\n"), 4, "increase");
  ExpectParseError(Write("back.csv", "0,0,0,0\n0.02,0,0,0\n0.01,0,0,0\n"), 3, "increase");
  ExpectParseError(Write("cols.csv", "0,0,0,0\n0.01,0,0,0,1\n"), 2, "columns");
  ExpectParseError(Write("text.csv", "t,gx,gy,gz\n0,0,0,0\n0.01,zero,0,0\n"), 3, "number");
  EXPECT_THROW(ReadImuLog("/nonexistent/imu.csv"), IoError);
}

TEST(AndroidReader, DeepGyroShieldTablet) {
  UNSHAKE_REQUIRE_DATA(path, "deepgyro/raw_shield_tablet/imu/imu.txt");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kAndroid);
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 23u);
  EXPECT_EQ(log.accel_m_s2().size(), 23u);
  EXPECT_EQ(log.mag_ut().size(), 23u);
  EXPECT_NEAR(log.median_interval_ns() * 1e-6, 10.0, 0.5);
  // The gyro's first sample opens the log (type 4 rows are the gyro).
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], log.begin_ns());
  EXPECT_TRUE(log.gyro_rad_s().values[0].allFinite());
  // Gravity is in the accelerometer (mean norm 10.41 m/s^2 per SOURCES.md).
  double norm = 0;
  for (const auto& a : log.accel_m_s2().values) norm += a.norm() / 23;
  EXPECT_NEAR(norm, 10.41, 0.05);
}

TEST(NsTsvReader, PhoneGyroTrainRateAndOneGap) {
  UNSHAKE_REQUIRE_DATA(path, "phone_gyro/gyro_train.txt");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kNsTsv);
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 39116u);
  EXPECT_NEAR(1e9 / log.median_interval_ns(), 210.2, 0.5);
  EXPECT_NEAR((log.end_ns() - log.begin_ns()) * 1e-9, 186.4, 0.2);
  const auto gaps = log.Gaps();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_NE(gaps[0].find("gap of 25 ms"), std::string::npos) << gaps[0];
}

TEST(LaiReader, Gyro01) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/gyro/gyro_01/gyro.txt");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kLai);
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 105u);
  EXPECT_NEAR(log.median_interval_ns() * 1e-6, 10.72, 0.05);
  // First row: "-0.057660 0.031929 -0.007588 -0.127935 -0.092301 -0.108141 46807.164650".
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 46807164650000);
  EXPECT_DOUBLE_EQ(log.gyro_rad_s().values[0].x(), -0.127935);
  EXPECT_NEAR(log.accel_m_s2().values[0].x(), -0.057660 * 9.80665, 1e-12);  // g -> m/s^2
}

TEST(CsvReader, AndroidCaptureNanosecondHeader) {
  UNSHAKE_REQUIRE_DATA(path, "android_capture/gyro_accel.csv");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kCsv);
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 1067u);
  EXPECT_EQ(log.accel_m_s2().size(), 1067u);
  // "Timestamp[nanosec]": the first row's 1560489219555 is in ns, not seconds.
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 1560489219555);
  EXPECT_NEAR(RateHz(log.gyro_rad_s()), 497.7, 1.0);
  EXPECT_NEAR((log.end_ns() - log.begin_ns()) * 1e-9, 2.142, 0.01);
}

// Rates no gyro measures (wrong units, a scale of 1) and accelerations beyond any accelerometer
// are refused with the sample and the range, before they become kilometre-long blurs.
TEST(ImuLog, ValuesBeyondTheSensorsAreRefused) {
  ExpectParseError(Write("fast.csv", "t,gx,gy,gz\n0,0,0,0\n0.01,0,150,0\n"), 0,
                   "gyro sample 1 is 150 rad/s, outside [-100, 100] rad/s");
  ExpectParseError(Write("hard.csv", "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.8\n0.01,0,0,0,0,-3e3,0\n"),
                   0, "accelerometer sample 1 is 3000 m/s^2, outside [-2000, 2000] m/s^2");
  EXPECT_NO_THROW(ReadImuLog(Write("spin.csv", "t,gx,gy,gz\n0,0,0,69.8\n0.01,0,0,-69.8\n")));
}

// Found by fuzz_android: a sensor type of 6.7e46 was cast to int (undefined behaviour, UBSan).
// It is no sensor unshake reads, so its row is skipped like any other Android sensor's.
TEST(AndroidReader, SensorTypeBeyondIntIsSkipped) {
  const ImuLog log = ReadImuLog(Write("type.txt",
                                      "4 100000000 0.1 0.2 0.3\n6.7e46 100000000 1 2 3\n"
                                      "4 105000000 0.1 0.2 0.3\n"),
                                ImuFormat::kAndroid);
  EXPECT_EQ(log.gyro_rad_s().size(), 2u);
}

TEST(ImuLog, RequireCoverage) {
  SensorSeries gyro;
  // 1 kHz from 0 to 100 ms, then a 20 ms gap, then 1 kHz to 200 ms.
  for (int64_t t_ms = 0; t_ms <= 200; ++t_ms) {
    if (t_ms > 100 && t_ms < 120) continue;
    gyro.t_ns.push_back(t_ms * 1000000);
    gyro.values.emplace_back(0, 0, 0);
  }
  const ImuLog log(gyro, {}, {}, "my_gyro.csv");
  EXPECT_NO_THROW(log.RequireCoverage(10000000, 90000000));
  EXPECT_NO_THROW(log.RequireCoverage(125000000, 200000000));
  auto message = [&](int64_t begin_ns, int64_t end_ns) -> std::string {
    try {
      log.RequireCoverage(begin_ns, end_ns);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const std::string before = message(-1000000, 50000000);
  EXPECT_NE(before.find("my_gyro.csv"), std::string::npos) << before;
  EXPECT_NE(before.find("does not cover"), std::string::npos) << before;
  const std::string after = message(150000000, 201000000);
  EXPECT_NE(after.find("my_gyro.csv"), std::string::npos) << after;
  const std::string gap = message(90000000, 130000000);
  EXPECT_NE(gap.find("my_gyro.csv"), std::string::npos) << gap;
  EXPECT_NE(gap.find("gap of 20 ms"), std::string::npos) << gap;
  // The same gap is only reported, not an error, outside an exposure.
  ASSERT_EQ(log.Gaps().size(), 1u);
}

}  // namespace
}  // namespace unshake
