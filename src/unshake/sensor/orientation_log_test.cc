#include "unshake/sensor/orientation_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "unshake/sensor/imu_readers.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

// Android's rotation vector (x, y, z, w) with times in ns; slerp in between.
TEST(OrientationLog, ReadsAndroidRotationVectorsAndInterpolates) {
  const double s = std::sin(0.05), c = std::cos(0.05);  // 0.1 rad about z
  const auto path =
      Write("unshake_orient_android.csv", "timestamp,x,y,z,w\n1000000000,0,0,0,1\n1100000000,0,0," +
                                              std::to_string(s) + "," + std::to_string(c) + "\n");
  const OrientationLog log = ReadOrientationLog(path);
  ASSERT_EQ(log.t_ns.size(), 2u);
  const Eigen::Quaterniond mid = log.At(1050000000);
  EXPECT_NEAR(Eigen::AngleAxisd(mid).angle(), 0.05, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(mid).axis().z(), 1.0, 1e-6);
  EXPECT_THROW(log.At(2000000000), std::invalid_argument);
}

TEST(OrientationLog, ReadsSecondsAndScalarFirst) {
  const auto path =
      Write("unshake_orient_s.csv", "t,qw,qx,qy,qz\n0.5,1,0,0,0\n0.6,-1,0,0,0\n0.7,1,0,0,0\n");
  const OrientationLog log = ReadOrientationLog(path);
  ASSERT_EQ(log.t_ns.size(), 3u);
  EXPECT_EQ(log.t_ns[0], 500000000);
  // −q is the same rotation, flipped into the previous sample's hemisphere.
  EXPECT_GT(log.world_from_device[1].w(), 0);
}

// Sensor Logger's Orientation.csv: `time` in ns since the epoch, quaternion in any order.
TEST(OrientationLog, ReadsSensorLoggerOrientation) {
  const auto path = Write("unshake_orient_sl.csv",
                          "time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw\n"
                          "1700000000000000000,0.0,0,0,0,1,0,0,0\n"
                          "1700000000010000000,0.01,0.5,0,0,0.8660254,0,0,0\n");
  const OrientationLog log = ReadOrientationLog(path);
  ASSERT_EQ(log.t_ns.size(), 2u);
  // Epoch nanoseconds pass through a double (53 bits): ~0.1 µs of rounding at 1.7e18.
  EXPECT_NEAR(log.t_ns[1] - log.t_ns[0], 10000000, 1000);
  EXPECT_NEAR(log.world_from_device[1].z(), 0.5, 1e-6);  // 0.8660254 is rounded to 7 digits
}

TEST(OrientationLog, RefusesMalformedLogs) {
  EXPECT_THROW(ReadOrientationLog(Write("unshake_orient_a.csv", "t,qw,qx,qy\n0,1,0,0\n1,1,0,0\n")),
               ParseError);
  EXPECT_THROW(
      ReadOrientationLog(Write("unshake_orient_b.csv", "t,qw,qx,qy,qz\n0,2,0,0,0\n1,1,0,0,0\n")),
      ParseError);
  EXPECT_THROW(
      ReadOrientationLog(Write("unshake_orient_c.csv", "t,qw,qx,qy,qz\n1,1,0,0,0\n0,1,0,0,0\n")),
      ParseError);
  EXPECT_THROW(
      ReadOrientationLog(Write("unshake_orient_d.csv", "a,qw,qx,qy,qz\n1,1,0,0,0\n2,1,0,0,0\n")),
      ParseError);
  EXPECT_THROW(ReadOrientationLog(
                   Write("unshake_orient_e.csv", "t,qw,qx,qy,qz\n1e300,1,0,0,0\n2e300,1,0,0,0\n")),
               ParseError);
}

// The rates integrate back to the orientations (CameraMotion's closed-form integration is an
// independent computation of the same rotation).
TEST(OrientationLog, RatesIntegrateBackToTheOrientations) {
  OrientationLog log;
  for (int i = 0; i < 6; ++i) {
    log.t_ns.push_back(1000000000LL + i * 20000000LL);
    log.world_from_device.push_back(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i * i, Eigen::Vector3d(1, 2, 3).normalized())) *
        Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())));
  }
  const ImuLog imu = RatesFromOrientations(log);
  const SensorSeries& g = imu.gyro_rad_s();
  ASSERT_EQ(g.size(), 10u);
  // Integrate the held rate over each interval: q_{i+1} = q_i · exp(ω Δt).
  Eigen::Quaterniond q = log.world_from_device[0];
  for (std::size_t i = 0; i + 1 < log.t_ns.size(); ++i) {
    const Eigen::Vector3d w = g.values[2 * i] * ((log.t_ns[i + 1] - log.t_ns[i]) * 1e-9);
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
    EXPECT_LT(q.angularDistance(log.world_from_device[i + 1]), 1e-9) << i;
  }
}

// --imu takes an orientation log by its header, as the rates between its orientations.
TEST(OrientationLog, ReadImuLogFindsItByItsHeader) {
  const double s = std::sin(0.05), c = std::cos(0.05);  // 0.1 rad about z in 0.1 s
  const auto path =
      Write("unshake_orient_imu.csv", "timestamp,x,y,z,w\n1000000000,0,0,0,1\n1100000000,0,0," +
                                          std::to_string(s) + "," + std::to_string(c) + "\n");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kOrientation);
  const ImuLog log = ReadImuLog(path);
  ASSERT_EQ(log.gyro_rad_s().size(), 2u);
  EXPECT_NEAR(log.gyro_rad_s().values[0].z(), 1.0, 1e-5);
  EXPECT_NEAR(log.gyro_rad_s().values[0].head<2>().norm(), 0, 1e-9);
  const auto gyro = Write("unshake_orient_gyro.csv", "t,gx,gy,gz\n0,0,0,0\n0.01,0,0,0\n");
  EXPECT_EQ(DetectImuFormat(gyro), ImuFormat::kCsv);
}

}  // namespace
}  // namespace unshake
