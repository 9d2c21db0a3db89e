#include "unshake/sensor/deepgyro_capture.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"
#include "unshake/testing/test_files.h"

namespace unshake {
namespace {

using testing::ExpectParseError;

std::filesystem::path Write(const std::string& name, const std::string& text) {
  return testing::WriteTestFile("unshake_deepgyro_test", name, text);
}

// A made-up calibration in the capture's key-value format (a reflection Ri, as such files hold).
const char kCalibration[] =
    "# comment\nscaling 0.5\nK_row0 1500 0 950\nK_row1 0 1510 520\nK_row2 0 0 1\n"
    "Ri_row0 1 0 0\nRi_row1 0 0 1\nRi_row2 0 1 0\ntr 0.025\ntd 0.031\n";

TEST(DeepGyroCalibration, ReflectionBecomesItsNegationAndTdIsRebased) {
  const Camera c = ReadDeepGyroCalibration(Write("cal.txt", kCalibration), 1920, 1080,
                                           1'000'000'000, 1'004'000'000);
  EXPECT_EQ(c.fx, 1500);
  EXPECT_EQ(c.fy, 1510);
  EXPECT_EQ(c.cx, 950);
  EXPECT_EQ(c.cy, 520);
  Eigen::Matrix3d expected;
  expected << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  EXPECT_TRUE(c.cam_from_imu.isApprox(expected)) << c.cam_from_imu;
  EXPECT_EQ(c.readout_ns, 25'000'000);
  EXPECT_EQ(c.time_offset_ns, -4'000'000 + 31'000'000);  // frame0 - gyro0 + td
}

TEST(DeepGyroCalibration, ProperRotationIsTransposed) {
  // DeepGyro computes ω_cam = ω_imu · Ri (row vector), i.e. Riᵀ ω_imu.
  const Camera c =
      ReadDeepGyroCalibration(Write("rot.txt",
                                    "K_row0 1 0 0\nK_row1 0 1 0\nK_row2 0 0 1\nRi_row0 0 1 0\n"
                                    "Ri_row1 -1 0 0\nRi_row2 0 0 1\ntr 0\ntd 0\n"),
                              4, 4, 0, 0);
  Eigen::Matrix3d expected;
  expected << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(c.cam_from_imu.isApprox(expected)) << c.cam_from_imu;
}

TEST(DeepGyroCalibration, Errors) {
  auto read = [](const std::filesystem::path& p) { ReadDeepGyroCalibration(p, 1920, 1080, 0, 0); };
  ExpectParseError(read, Write("missing.txt", "K_row0 1 0 0\n"), 0, "missing");
  ExpectParseError(read, Write("text.txt", std::string(kCalibration) + "tr x\n"), 11, "number");
  std::string skew = kCalibration;
  skew.replace(skew.find("Ri_row2 0 1 0"), 13, "Ri_row2 0 1 1");
  ExpectParseError(read, Write("skew.txt", skew), 0, "orthonormal");
  EXPECT_THROW(read("/nonexistent/calibration.txt"), IoError);
}

TEST(DeepGyroFrames, ReadsAndChecks) {
  const auto frames = ReadDeepGyroFrames(Write("images.txt",
                                               "500000000000 15000000\n"
                                               "500040000000 15000000\n"));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].start_ns, 500040000000);
  EXPECT_EQ(frames[1].exposure_ns, 15000000);
  ExpectParseError(ReadDeepGyroFrames, Write("cols.txt", "1 2\n3 4 5\n"), 2, "2 columns");
  ExpectParseError(ReadDeepGyroFrames, Write("back.txt", "10 2\n5 2\n"), 2, "increase");
  ExpectParseError(ReadDeepGyroFrames, Write("zero.txt", "10 0\n"), 1, "positive");
}

// The real capture's files read (their values are the capture's, not repeated here): 7 frames,
// a plausible camera, a proper rotation, and the offset the file's td adds to the clocks' gap.
TEST(DeepGyroFiles, ShieldTablet) {
  UNSHAKE_REQUIRE_DATA(dir, "deepgyro/raw_shield_tablet");
  const auto frames = ReadDeepGyroFrames(dir / "images/images.txt");
  ASSERT_EQ(frames.size(), 7u);
  const ImuLog log = ReadImuLog(dir / "imu/imu.txt");
  const Camera c = ReadDeepGyroCalibration(dir / "calibration.txt", 1920, 1080, frames[0].start_ns,
                                           log.begin_ns());
  EXPECT_GT(c.fx, 0);
  EXPECT_GT(c.cx, 0);
  EXPECT_LT(c.cx, 1920);
  EXPECT_GT(c.readout_ns, 0);
  EXPECT_LT(c.readout_ns, frames[0].exposure_ns * 10);
  const double td_s = (c.time_offset_ns - (frames[0].start_ns - log.begin_ns())) * 1e-9;
  EXPECT_GT(td_s, 0.0);
  EXPECT_LT(td_s, 0.15);
  EXPECT_NEAR(c.cam_from_imu.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((c.cam_from_imu * c.cam_from_imu.transpose()).isIdentity(1e-12));
}

}  // namespace
}  // namespace unshake
