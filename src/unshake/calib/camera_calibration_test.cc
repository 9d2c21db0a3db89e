// Intrinsics and axes from photo series: exact synthetic matches, a rendered photo series of a
// rotating camera driven by a real phone gyro log, and the refusals.
#include "unshake/calib/camera_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <random>

#include "unshake/calib/online_calibration.h"
#include "unshake/image/image_io.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/rotated_views.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

using testing::CentredCamera;

// A proper axis permutation that is not the identity (and no mere sign flip).
Eigen::Matrix3d TrueAxes() {
  Eigen::Matrix3d a;
  a << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return a;
}

// 200 Hz of smooth hand-like rotation over 4 s; `axes` masks which IMU axes move.
ImuLog SyntheticLog(const Eigen::Vector3d& axes = Eigen::Vector3d::Ones()) {
  SensorSeries gyro;
  for (int k = 0; k <= 800; ++k) {
    const double t = k / 200.0;
    gyro.t_ns.push_back(SecondsToNs(t) + 1'000'000'000);
    gyro.values.push_back(axes.cwiseProduct(
        Eigen::Vector3d(0.30 * std::sin(2 * M_PI * 0.7 * t), 0.25 * std::cos(2 * M_PI * 0.5 * t),
                        0.10 * std::sin(2 * M_PI * 1.3 * t + 0.4))));
  }
  return ImuLog(gyro, {}, {}, "synthetic gyro");
}

std::vector<int64_t> Times(int n, double first_s, double step_s) {
  std::vector<int64_t> t;
  for (int k = 0; k < n; ++k) t.push_back(SecondsToNs(first_s + k * step_s));
  return t;
}

// Exact matches between consecutive photos of `truth` (rotation only), `count` per pair.
std::vector<PhotoPair> ExactPairs(const ImuLog& log, const Camera& truth,
                                  const std::vector<int64_t>& times, int count, double noise_px) {
  const CameraMotion motion = CameraMotion::FromGyro(log, times.front(), times.back(),
                                                     GyroIntegrationOptions::FromCamera(truth));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, truth.width - 1), uy(0, truth.height - 1);
  std::normal_distribution<double> noise(0, noise_px);
  const Eigen::Matrix3d k = truth.K(), k_inv = k.inverse();
  std::vector<PhotoPair> pairs;
  for (std::size_t p = 1; p < times.size(); ++p) {
    PhotoPair pair{static_cast<int>(p - 1), static_cast<int>(p), {}, {}};
    const Eigen::Matrix3d h = k * motion.RefFromCam(times[p], times[p - 1]) * k_inv;
    while (static_cast<int>(pair.x_i.size()) < count) {
      const Eigen::Vector2d xi(ux(rng), uy(rng));
      const Eigen::Vector2d xj = (h * xi.homogeneous()).hnormalized();
      if (xj.x() < 0 || xj.y() < 0 || xj.x() > truth.width - 1 || xj.y() > truth.height - 1)
        continue;
      pair.x_i.push_back(xi + Eigen::Vector2d(noise(rng), noise(rng)));
      pair.x_j.push_back(xj + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

TEST(CameraCalibration, ExactMatchesGiveFocalAndAxes) {
  const ImuLog log = SyntheticLog();
  Camera truth = CentredCamera(640, 480, 520);
  truth.cam_from_imu = TrueAxes();
  const std::vector<int64_t> times = Times(8, 1.2, 0.3);
  const auto pairs = ExactPairs(log, truth, times, 60, 0.3);
  Camera initial = CentredCamera(640, 480, 1000);  // fx is only a placeholder
  const CameraCalibrationResult r = CalibrateCamera(pairs, times, log, initial);
  EXPECT_NEAR(r.camera.fx, 520, 520 * 0.005) << r.summary.BriefReport();
  EXPECT_EQ(r.camera.fy, r.camera.fx);
  EXPECT_TRUE(r.camera.cam_from_imu.isApprox(truth.cam_from_imu)) << r.camera.cam_from_imu;
  ASSERT_EQ(r.summary.candidates.size(), 24u);
  EXPECT_LT(r.summary.candidates[0].median_error_px, 0.6);
  EXPECT_GT(r.summary.margin, 5);
}

TEST(CameraCalibration, FitsFyAndPrincipalPointWhenAsked) {
  const ImuLog log = SyntheticLog();
  Camera truth = CentredCamera(640, 480, 500);
  truth.fy = 520;
  truth.cx = 335;
  truth.cy = 228;
  truth.cam_from_imu = TrueAxes();
  const std::vector<int64_t> times = Times(10, 1.0, 0.25);
  const auto pairs = ExactPairs(log, truth, times, 80, 0.2);
  CameraCalibrationOptions options;
  options.fit_fy = options.fit_principal_point = true;
  const CameraCalibrationResult r =
      CalibrateCamera(pairs, times, log, CentredCamera(640, 480, 800), options);
  EXPECT_NEAR(r.camera.fx, 500, 5) << r.summary.BriefReport();
  EXPECT_NEAR(r.camera.fy, 520, 5);
  EXPECT_NEAR(r.camera.cx, 335, 4);
  EXPECT_NEAR(r.camera.cy, 228, 4);
  EXPECT_TRUE(r.camera.cam_from_imu.isApprox(truth.cam_from_imu));
}

TEST(CameraCalibration, FindsTheTimeOffsetWhenAsked) {
  const ImuLog log = SyntheticLog();
  Camera truth = CentredCamera(640, 480, 520);
  truth.cam_from_imu = TrueAxes();
  truth.time_offset_ns = 37'000'000;
  const std::vector<int64_t> times = Times(8, 1.4, 0.3);
  const auto pairs = ExactPairs(log, truth, times, 60, 0.3);
  Camera initial = CentredCamera(640, 480, 1000);
  // Without the search the wrong offset costs accuracy; with it the offset is found.
  const CameraCalibrationResult fixed = CalibrateCamera(pairs, times, log, initial);
  CameraCalibrationOptions options;
  options.fit_time_offset = true;
  const CameraCalibrationResult r = CalibrateCamera(pairs, times, log, initial, options);
  EXPECT_NEAR(r.camera.time_offset_ns * 1e-9, 0.037, 0.001) << r.summary.BriefReport();
  EXPECT_NEAR(r.camera.fx, 520, 520 * 0.005);
  EXPECT_TRUE(r.camera.cam_from_imu.isApprox(truth.cam_from_imu));
  EXPECT_LT(r.summary.candidates[0].median_error_px, 0.6);
  EXPECT_GT(fixed.summary.candidates[0].median_error_px,
            2 * r.summary.candidates[0].median_error_px)
      << fixed.summary.BriefReport();
  EXPECT_EQ(r.summary.time_offset_curve.size(), 51u);  // ±100 ms in 4 ms steps
}

TEST(CameraCalibration, RefusesRotationAboutOneAxis) {
  const ImuLog log = SyntheticLog(Eigen::Vector3d(1, 0, 0));
  Camera truth = CentredCamera(640, 480, 520);
  const std::vector<int64_t> times = Times(6, 1.2, 0.3);
  const auto pairs = ExactPairs(log, truth, times, 40, 0.3);
  try {
    CalibrateCamera(pairs, times, log, truth);
    ADD_FAILURE() << "calibrated from rotation about one axis";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rotates too little"), std::string::npos) << e.what();
  }
}

TEST(CameraCalibration, RefusesTooFewMatches) {
  const ImuLog log = SyntheticLog();
  const Camera truth = CentredCamera(640, 480, 520);
  const std::vector<int64_t> times = Times(6, 1.2, 0.3);
  const auto pairs = ExactPairs(log, truth, times, 10, 0.3);  // below min_matches
  EXPECT_THROW(CalibrateCamera(pairs, times, log, truth), std::invalid_argument);
}

TEST(CameraCalibration, RefusesPhotoOutsideTheLog) {
  const ImuLog log = SyntheticLog();
  const Camera truth = CentredCamera(640, 480, 520);
  std::vector<int64_t> times = Times(6, 1.2, 0.3);
  const auto pairs = ExactPairs(log, truth, times, 40, 0.3);
  times.back() = SecondsToNs(9.0);  // the log ends at 5 s
  try {
    CalibrateCamera(pairs, times, log, truth);
    ADD_FAILURE() << "no error for a photo after the log";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not cover photo 5"), std::string::npos) << e.what();
  }
}

// The test: a photo series rendered from a real picture, turning as a real phone gyro
// log says, through a camera with known fx and a non-identity axis permutation.
TEST(CameraCalibration, SimulatedPhotoSeriesRecoversFocalAndAxes) {
  UNSHAKE_REQUIRE_DATA(world_path, "demo_images/astronaut.png");
  UNSHAKE_REQUIRE_DATA(log_path, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(log_path, ImuFormat::kNsTsv);
  const cv::Mat world = ReadImage(world_path);
  Camera truth = CentredCamera(240, 180, 250);
  truth.cam_from_imu = TrueAxes();
  // Three stretches of the log, 8 photos 0.35 s apart each.
  for (const double start_s : {20.0, 75.0, 130.0}) {
    SCOPED_TRACE(start_s);
    const std::vector<int64_t> times = Times(8, log.begin_ns() * 1e-9 + start_s, 0.35);
    const testing::RotatedViews views = testing::RenderRotatedViews(world, 300, log, truth, times);
    ASSERT_LT(views.max_angle_deg, 14) << "the views leave the world picture";
    const CameraCalibrationResult r = CalibrateCameraFromPhotos(
        [&](int k) { return views.photos[k]; }, times, log, CentredCamera(240, 180, 400));
    EXPECT_NEAR(r.camera.fx, 250, 250 * 0.02) << r.summary.BriefReport();
    EXPECT_TRUE(r.camera.cam_from_imu.isApprox(truth.cam_from_imu)) << r.camera.cam_from_imu << "\n"
                                                                    << r.summary.BriefReport();
    EXPECT_GT(r.summary.margin, 2) << r.summary.BriefReport();
  }
}

}  // namespace
}  // namespace unshake
