#include "unshake/sensor/gcsv_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  return testing::WriteTestFile("unshake_gcsv_test", name, text);
}

void ExpectParseError(const std::filesystem::path& path, int line, const std::string& needle) {
  testing::ExpectParseError([](const std::filesystem::path& p) { ReadGcsv(p); }, path, line,
                            needle);
}

const char kHeader[] =
    "GYROFLOW IMU LOG\n"
    "version,1.3\n"
    "id,custom_logger_name\n"
    "orientation,XYZ\n"
    "note,a note, with a comma\n"
    "tscale,0.001\n"
    "gscale,0.5\n"
    "ascale,0.25\n";

TEST(GcsvReader, ScalesTimeGyroAndAccel) {
  const auto path = Write("basic.gcsv", std::string(kHeader) +
                                            "t,gx,gy,gz,ax,ay,az\n"
                                            "0,2,4,6,4,8,12\n"
                                            "1,-2,0,2,0,0,40\n"
                                            "3,1,1,1,1,1,1\n");
  const ImuLog log = ReadGcsv(path);
  ASSERT_EQ(log.gyro_rad_s().size(), 3u);
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 0);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 1000000);
  EXPECT_EQ(log.gyro_rad_s().t_ns[2], 3000000);
  EXPECT_EQ(log.gyro_rad_s().values[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(log.gyro_rad_s().values[1], Eigen::Vector3d(-1, 0, 1));
  ASSERT_EQ(log.accel_m_s2().size(), 3u);
  // ascale gives g (spec v1.3): 40 x 0.25 = 10 g.
  EXPECT_TRUE(log.accel_m_s2().values[1].isApprox(Eigen::Vector3d(0, 0, 10 * 9.80665)));
  EXPECT_FALSE(log.frame_readout_ns().has_value());
  EXPECT_TRUE(log.mag_ut().empty());
  // ReadImuLog dispatches on the extension and on the magic line.
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kGcsv);
  const auto renamed = Write("basic.log", std::string(kHeader) + "t,gx,gy,gz\n0,1,1,1\n1,1,1,1\n");
  EXPECT_EQ(DetectImuFormat(renamed), ImuFormat::kGcsv);
  EXPECT_EQ(ReadImuLog(renamed).gyro_rad_s().size(), 2u);
  const auto neutral = Write("neutral.csv",
                             "CAMERA IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n"
                             "0,1,1,1\n1,1,1,1\n");
  EXPECT_EQ(DetectImuFormat(neutral), ImuFormat::kGcsv);
}

TEST(GcsvReader, GyroOnlyAndMagnetometer) {
  const auto gyro_only = Write("gyro.gcsv",
                               "CAMERA IMU LOG\ntscale,1e-6\ngscale,1\nt,gx,gy,gz\n"
                               "1000000,1,2,3\n1002000,4,5,6\n");
  const ImuLog g = ReadGcsv(gyro_only);
  EXPECT_EQ(g.gyro_rad_s().t_ns[0], 1000000000);
  EXPECT_EQ(g.gyro_rad_s().t_ns[1], 1002000000);
  EXPECT_TRUE(g.accel_m_s2().empty());

  const auto with_mag = Write("mag.gcsv", std::string(kHeader) +
                                              "mscale,0.1\n"
                                              "t,gx,gy,gz,ax,ay,az,mx,my,mz\n"
                                              "0,0,0,0,0,0,0,10,20,30\n"
                                              "1,0,0,0,0,0,0,10,20,30\n");
  const ImuLog m = ReadGcsv(with_mag);
  ASSERT_EQ(m.mag_ut().size(), 2u);
  // mscale gives gauss; 1 gauss = 100 uT.
  EXPECT_TRUE(m.mag_ut().values[0].isApprox(Eigen::Vector3d(100, 200, 300)));
}

// What Gyroflow assumes where a line is left out: tscale 0.001 s, gscale and ascale 1; a "time"
// column is the "t" column; frame_readout_time is milliseconds.
TEST(GcsvReader, DefaultsTimeColumnAndReadout) {
  const auto path = Write("defaults.gcsv",
                          "GYROFLOW IMU LOG\nversion,1.3\nframe_readout_time,15.25\n"
                          "frame_readout_direction,0\ntime,gx,gy,gz,ax,ay,az\n"
                          "10,0.5,0,0,0,0,1\n20,0.5,0,0,0,0,1\n");
  const ImuLog log = ReadGcsv(path);
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 10000000);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 20000000);
  EXPECT_EQ(log.gyro_rad_s().values[0], Eigen::Vector3d(0.5, 0, 0));
  EXPECT_DOUBLE_EQ(log.accel_m_s2().values[0].z(), 9.80665);
  ASSERT_TRUE(log.frame_readout_ns().has_value());
  EXPECT_EQ(*log.frame_readout_ns(), 15250000);
}

TEST(GcsvReader, OrientationPermutesAndNegatesAxes) {
  auto read = [](const std::string& orientation) {
    const auto path = Write("orient_" + orientation + ".gcsv",
                            "GYROFLOW IMU LOG\norientation," + orientation +
                                "\ntscale,1\ngscale,1\nascale,1\nt,gx,gy,gz,ax,ay,az\n"
                                "0,1,2,3,10,20,30\n1,1,2,3,10,20,30\n");
    return ReadGcsv(path);
  };
  // Output axis i is the input axis named by letter i; lowercase negates (Gyroflow's orient()).
  EXPECT_EQ(read("XYZ").gyro_rad_s().values[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(read("YxZ").gyro_rad_s().values[0], Eigen::Vector3d(2, -1, 3));
  EXPECT_EQ(read("zXy").gyro_rad_s().values[0], Eigen::Vector3d(-3, 1, -2));
  EXPECT_EQ(read("xyz").gyro_rad_s().values[0], Eigen::Vector3d(-1, -2, -3));
  // The accelerometer turns with the gyro.
  EXPECT_TRUE(read("YxZ").accel_m_s2().values[0].isApprox(Eigen::Vector3d(20, -10, 30) * 9.80665));
  // Not a permutation.
  for (const std::string bad : {"XXZ", "XY", "ABC", "XYZW"}) {
    const auto path = Write("orient_bad.gcsv", "GYROFLOW IMU LOG\norientation," + bad +
                                                   "\ntscale,1\ngscale,1\nt,gx,gy,gz\n0,1,2,3\n"
                                                   "1,1,2,3\n");
    ExpectParseError(path, 2, "orientation");
  }
}

TEST(GcsvReader, MalformedContentNamesTheLine) {
  ExpectParseError(Write("magic.gcsv", "t,gx,gy,gz\n0,1,2,3\n"), 1, "GYROFLOW IMU LOG");
  ExpectParseError(Write("zeroscale.gcsv", "GYROFLOW IMU LOG\ngscale,0\nt,gx,gy,gz\n0,1,2,3\n"), 2,
                   "gscale");
  ExpectParseError(Write("readout.gcsv", "GYROFLOW IMU LOG\nframe_readout_time,fast\nt,gx,gy,gz\n"),
                   2, "frame_readout_time");
  ExpectParseError(Write("direction.gcsv",
                         "GYROFLOW IMU LOG\nframe_readout_time,10\n"
                         "frame_readout_direction,1\nt,gx,gy,gz\n"),
                   3, "frame_readout_direction");
  ExpectParseError(
      Write("badscale.gcsv", "GYROFLOW IMU LOG\ntscale,fast\ngscale,1\nt,gx,gy,gz\n0,1,2,3\n"), 2,
      "tscale");
  ExpectParseError(Write("nan.gcsv",
                         "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n"
                         "0,1,2,3\n1,nan,2,3\n2,1,2,3\n"),
                   6, "not finite");
  ExpectParseError(Write("order.gcsv",
                         "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n"
                         "0,1,2,3\n2,1,2,3\n2,1,2,3\n"),
                   7, "increase");
  ExpectParseError(Write("cols.gcsv",
                         "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n"
                         "0,1,2,3\n1,1,2\n"),
                   6, "columns");
  ExpectParseError(Write("word.gcsv",
                         "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n"
                         "0,1,2,3\n1,1,x2,3\n"),
                   6, "not a number");
  ExpectParseError(Write("noheader.gcsv", "GYROFLOW IMU LOG\ntscale,1\ngscale,1\n"), 3,
                   "column header");
  ExpectParseError(Write("nogyro.gcsv",
                         "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,ax,ay,az\n"
                         "0,1,2,3\n"),
                   4, "gx,gy,gz");
  ExpectParseError(Write("one.gcsv", "GYROFLOW IMU LOG\ntscale,1\ngscale,1\nt,gx,gy,gz\n0,1,2,3\n"),
                   0, "two gyro samples");
  EXPECT_THROW(ReadGcsv("/nonexistent/log.gcsv"), IoError);
}

}  // namespace
}  // namespace unshake
