// The simulator and the kernel field must describe the same physics: blurring a real photo by
// simulation and by convolving it with the kernel field agree far above any restoration error.
#include "unshake/sim/simulate.h"

#include <gtest/gtest.h>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/restore/blur_field.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

Camera CameraFor(const cv::Mat& image, double fx, double readout_s) {
  return testing::CentredCamera(image.cols, image.rows, fx, readout_s);
}

// The physics tests' exposure: 60 ms, 20 s into the phone gyro log, the camera's readout.
Exposure PhoneGyroExposure(const ImuLog& log, const Camera& cam) {
  Exposure e;
  e.start_ns = log.begin_ns() + SecondsToNs(20.0);
  e.duration_ns = SecondsToNs(0.06);
  e.readout_ns = cam.readout_ns;
  return e;
}

TEST(Simulate, AgreesWithTheKernelFieldOnARealPhotoAndRealGyro) {
  UNSHAKE_REQUIRE_DATA(photo, "demo_images/coffee.png");
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const cv::Mat sharp = ReadImage(photo);
  const ImuLog log = ReadImuLog(gyro);
  const Camera cam = CameraFor(sharp, 550, 0.02);
  const Exposure e = PhoneGyroExposure(log, cam);
  const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
  // A fine field, so that what is compared is the physics, not the tile approximation.
  KernelFieldOptions fine;
  fine.max_neighbour_difference_px = 0.25;
  const KernelField field = BuildKernelField(motion, cam, e, fine);
  const cv::Mat simulated = SimulateBlur(sharp, motion, cam, e);
  const cv::Mat convolved = ApplyKernelField(sharp, field);
  const int border = std::max(field.MaxRadiusX(), field.MaxRadiusY()) + 2;
  ASSERT_GE(border, 8) << "the gyro window should blur visibly";
  const double agreement = Psnr(simulated, convolved, border);
  EXPECT_GE(agreement, 60.0);  // measured 63.7 dB (37x25 tiles, border 19 px)
  // And blur is really there: the blurred photo is far from the sharp one.
  EXPECT_LT(Psnr(sharp, simulated, border), 30.0);
}

// The same with translation: the camera turns about a wrist behind and below it, in front of a
// near scene whose depth varies across the frame (docs/translation.md).
TEST(Simulate, AgreesWithTheKernelFieldWithTranslationAndADepthGrid) {
  UNSHAKE_REQUIRE_DATA(photo, "demo_images/coffee.png");
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const cv::Mat sharp = ReadImage(photo);
  const ImuLog log = ReadImuLog(gyro);
  const Camera cam = CameraFor(sharp, 550, 0.02);
  const Exposure e = PhoneGyroExposure(log, cam);
  const CameraMotion rotation = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
  CameraMotion motion = rotation;
  motion.SetTranslation(CameraTranslation::AboutPivot({0.0, 0.08, -0.3}),
                        SceneDepth::Grid(3, 2, {0.15, 0.25, 0.4, 0.2, 0.3, 0.6}));
  KernelFieldOptions fine;
  fine.max_neighbour_difference_px = 0.25;
  const KernelField field = BuildKernelField(motion, cam, e, fine);
  const cv::Mat simulated = SimulateBlur(sharp, motion, cam, e);
  const cv::Mat convolved = ApplyKernelField(sharp, field);
  const int border = std::max(field.MaxRadiusX(), field.MaxRadiusY()) + 2;
  const double agreement = Psnr(simulated, convolved, border);
  EXPECT_GE(agreement, 60.0);  // measured 64.2 dB (37x25 tiles, border 29 px)
  // The translation is really there: rotation alone would be a different blur.
  const double without = Psnr(SimulateBlur(sharp, rotation, cam, e), simulated, border);
  EXPECT_LT(without, 28.0);  // measured 25.6 dB
}

TEST(Simulate, NoiseIsSeededAndOfTheRequestedLevel) {
  const cv::Mat flat(64, 64, CV_32FC1, cv::Scalar(0.5));
  Camera cam = CameraFor(flat, 50, 0);
  const CameraMotion still({0, 1000000000}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  Exposure e;
  e.start_ns = 100000000;
  e.duration_ns = 10000000;
  SimulateOptions o;
  o.noise_sigma = 0.01;
  o.seed = 7;
  const cv::Mat a = SimulateBlur(flat, still, cam, e, o), b = SimulateBlur(flat, still, cam, e, o);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_NEAR(stddev[0], 0.01, 0.001);
  EXPECT_NEAR(mean[0], 0.5, 0.002);
}

}  // namespace
}  // namespace unshake
