// CSV logs read by their column names and units, and the choice of reader by content.
#include "unshake/sensor/csv_columns.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"
#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  return testing::WriteTestFile("unshake_csv_columns_test", name, text);
}

void ExpectParseError(const std::filesystem::path& path, int line, const std::string& needle) {
  testing::ExpectParseError([](const std::filesystem::path& p) { ReadImuLog(p); }, path, line,
                            needle);
}

TEST(NamedCsv, EuRoCKalibrNanosecondsAndUnits) {
  const auto path = Write("imu0.csv",
                          "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],"
                          "w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
                          "a_RS_S_z [m s^-2]\n"
                          "1403636579758555392,-0.099134701513277898,0.14730578886832138,"
                          "0.02722713633111154,8.1476917083333333,-0.37592158333333331,"
                          "-2.4026292499999999\n"
                          "1403636579763555584,-0.099134701513277898,0.14032447186034408,"
                          "0.029321531433504733,8.033280791666666,-0.40861041666666664,"
                          "-2.4026292499999999\n");
  EXPECT_EQ(DetectImuFormat(path), ImuFormat::kCsv);
  const ImuLog log = ReadImuLog(path);
  ASSERT_EQ(log.gyro_rad_s().size(), 2u);
  // Integer nanoseconds are kept exactly (a double would round them to 256 ns).
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 1403636579758555392);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 1403636579763555584);
  EXPECT_DOUBLE_EQ(log.gyro_rad_s().values[1].y(), 0.14032447186034408);
  EXPECT_DOUBLE_EQ(log.accel_m_s2().values[0].x(), 8.1476917083333333);
}

TEST(NamedCsv, RostopicEchoImuUsesTheHeaderStamp) {
  const auto path = Write("imu_rostopic.csv",
                          "%time,field.header.seq,field.header.stamp,field.header.frame_id,"
                          "field.orientation.x,field.orientation.y,field.orientation.z,"
                          "field.orientation.w,field.angular_velocity.x,field.angular_velocity.y,"
                          "field.angular_velocity.z,field.linear_acceleration.x,"
                          "field.linear_acceleration.y,field.linear_acceleration.z\n"
                          "1500000000100000000,1,1500000000000000000,imu_link,0,0,0,1,0.1,0.2,0.3,"
                          "0,0,9.8\n"
                          "1500000000105000000,2,1500000000005000000,imu_link,0,0,0,1,0.4,0.5,0.6,"
                          "0,0,9.8\n");
  const ImuLog log = ReadImuLog(path);
  ASSERT_EQ(log.gyro_rad_s().size(), 2u);
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 1500000000000000000);  // the stamp, not %time
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 1500000000005000000);
  EXPECT_EQ(log.gyro_rad_s().values[1], Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(log.accel_m_s2().values[0], Eigen::Vector3d(0, 0, 9.8));
}

TEST(NamedCsv, SensorLoggerGyroscopeColumnsInAnyOrder) {
  const auto path = Write("Gyroscope.csv",
                          "time,seconds_elapsed,z,y,x\n"
                          "1700000000000000000,0.0,0.3,0.2,0.1\n"
                          "1700000000010000000,0.01,0.6,0.5,0.4\n");
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 1700000000010000000);
  EXPECT_EQ(log.gyro_rad_s().values[0], Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_TRUE(log.accel_m_s2().empty());
}

TEST(NamedCsv, SensorLoggerIosExport) {
  const auto path =
      Write("sensorlogger_ios.csv",
            "SamplingTime, AccelerationX, AccelerationY, AccelerationZ, GyroX, GyroY, "
            "GyroZ, MagneticFieldX, MagneticFieldY, MagneticFieldZ\n"
            "1700000000.000, 0, -9.8, 0, 0.1, 0.2, 0.3, 20, 30, 40\n"
            "1700000000.010, 0, -9.8, 0, 0.4, 0.5, 0.6, 20, 30, 40\n");
  const ImuLog log = ReadImuLog(path);
  EXPECT_NEAR(log.gyro_rad_s().t_ns[1] * 1e-9, 1700000000.010, 1e-6);
  EXPECT_EQ(log.gyro_rad_s().values[1], Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(log.accel_m_s2().values[0], Eigen::Vector3d(0, -9.8, 0));
  EXPECT_EQ(log.mag_ut().values[0], Eigen::Vector3d(20, 30, 40));
}

TEST(NamedCsv, UnitsFromBracketsAndSuffixes) {
  const auto path = Write("units.csv",
                          "time_ms,gx [deg/s],gy [deg/s],gz [deg/s],ax [g],ay [g],az [g]\n"
                          "1000,180,0,-90,0,0,1\n1005,180,0,-90,0,0,1\n");
  const ImuLog log = ReadImuLog(path);
  EXPECT_EQ(log.gyro_rad_s().t_ns[0], 1000000000);
  EXPECT_EQ(log.gyro_rad_s().t_ns[1], 1005000000);
  EXPECT_DOUBLE_EQ(log.gyro_rad_s().values[0].x(), M_PI);
  EXPECT_DOUBLE_EQ(log.gyro_rad_s().values[0].z(), -M_PI / 2);
  EXPECT_DOUBLE_EQ(log.accel_m_s2().values[0].z(), 9.80665);
  // A plain "t" is seconds (DESIGN.md).
  const ImuLog plain = ReadImuLog(Write("plain.csv", "t,gx,gy,gz\n1.5,0,0,0\n1.505,0,0,0\n"));
  EXPECT_EQ(plain.gyro_rad_s().t_ns[1], 1505000000);
}

TEST(NamedCsv, BadNamesAndValuesNameTheLine) {
  ExpectParseError(Write("fortnight.csv", "t [fortnight],gx,gy,gz\n0,0,0,0\n1,0,0,0\n"), 1,
                   "time unit");
  ExpectParseError(Write("furlong.csv", "t,gx [furlong],gy,gz\n0,0,0,0\n1,0,0,0\n"), 1,
                   "gyro unit");
  ExpectParseError(Write("two_axes.csv", "t,gx,gy,gz,ax,ay\n0,0,0,0,0,0\n1,0,0,0,0,0\n"), 1,
                   "x, y and z");
  ExpectParseError(Write("short.csv", "t,gx,gy,gz\n0,0,0,0\n1,0,0\n"), 3, "columns");
  ExpectParseError(Write("back.csv", "t_ns,gx,gy,gz\n10,0,0,0\n5,0,0,0\n"), 3, "increase");
  // 1e300 s has no int64 nanoseconds: an error, not an overflow.
  ExpectParseError(Write("huge.csv", "t,gx,gy,gz\n0,0,0,0\n1e300,0,0,0\n"), 3, "out of range");
  ExpectParseError(Write("huge_positional.csv", "0,0,0,0\n1e300,0,0,0\n"), 2, "out of range");
}

TEST(FormatDetection, ByContentNotExtension) {
  // A .gcsv named .txt, a CSV named .gcsv.
  EXPECT_EQ(DetectImuFormat(Write("gyro.txt", "GYROFLOW IMU LOG\nt,gx,gy,gz\n0,0,0,0\n")),
            ImuFormat::kGcsv);
  EXPECT_EQ(DetectImuFormat(Write("plain.gcsv", "t,gx,gy,gz\n0,0,0,0\n1,0,0,0\n")),
            ImuFormat::kCsv);
  // MP4/MOV boxes: GPMF whatever the extension.
  EXPECT_EQ(DetectImuFormat(Write("clip.LRV", std::string("\0\0\0\x18"
                                                          "ftypmp42",
                                                          12))),
            ImuFormat::kGpmf);
  EXPECT_EQ(DetectImuFormat(Write("clip.csv", std::string("\0\0\0\x08"
                                                          "wide",
                                                          8))),
            ImuFormat::kGpmf);
}

TEST(FormatDetection, QuickTimeOpeningWithWideIsReadAsMp4) {
  // A .MOV may open with a 'wide' box: the MP4 reader takes it (and finds no moov here).
  ExpectParseError(Write("clip.MOV", std::string("\0\0\0\x08"
                                                 "wide\0\0\0\x08"
                                                 "free",
                                                 16)),
                   0, "no moov");
}

TEST(FormatDetection, BagsAndUnknownBinaryAreClearErrors) {
  ExpectParseError(Write("run.bag", "#ROSBAG V2.0\n"), 0, "rostopic echo -b");
  ExpectParseError(Write("run.mcap", "\x89MCAP0\r\n"), 0, "ROS 2");
  ExpectParseError(Write("photo.dat", std::string("\xff\xd8\xff\xe0\0\x10JFIF", 10)), 0,
                   "known: CSV");
}

TEST(FormatDetection, GoProFileRenamedLrvReadsAsGpmf) {
  UNSHAKE_REQUIRE_DATA(mp4, "gopro_gpmf/karma.mp4");
  const auto lrv =
      std::filesystem::temp_directory_path() / "unshake_csv_columns_test" / "GL010001.LRV";
  std::filesystem::create_directories(lrv.parent_path());
  std::filesystem::copy_file(mp4, lrv, std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(DetectImuFormat(lrv), ImuFormat::kGpmf);
  const ImuLog renamed = ReadImuLog(lrv), original = ReadImuLog(mp4);
  EXPECT_EQ(renamed.gyro_rad_s().t_ns, original.gyro_rad_s().t_ns);
  EXPECT_GT(renamed.gyro_rad_s().size(), 1000u);
}

}  // namespace
}  // namespace unshake
