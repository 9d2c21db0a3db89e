// The rotation centre on simulated cases with a known answer: real photos blurred by real phone
// gyro windows (phone_gyro) with the camera turning about a pivot behind it and a scene at a
// known depth; estimated from the photo and the rotation-only gyro motion.
#include "unshake/calib/rotation_centre.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

struct PivotCase {
  const char* photo;
  double at_s;
  Eigen::Vector3d pivot_m;
  double depth_m;
};

// Pivots 0.3-0.5 m behind (and a little below / beside) the lens, scenes at 1-2 m.
const PivotCase kCases[] = {
    {"kodak24/kodim05.png", 83.0, {0.0, 0.05, -0.4}, 1.5},
    {"kodak24/kodim01.png", 12.0, {0.03, 0.0, -0.3}, 1.0},
    {"kodak24/kodim08.png", 121.0, {0.0, 0.08, -0.5}, 2.0},
};

double WienerPsnr(const cv::Mat& sharp, const cv::Mat& blurred, const CameraMotion& motion,
                  const Camera& camera, const Exposure& exposure) {
  DeconvOptions deconv;
  deconv.method = DeconvMethod::kWiener;
  return Psnr(sharp,
              DeconvolveField(blurred, BuildKernelField(motion, camera, exposure), deconv).latent,
              8);
}

// r/Z's z component within 0.04 of the truth (the pivot's distance within 4-8 cm at 1-2 m), the
// lateral ones within 0.06 together, and deblurring with the estimate within 0.5 dB of the true
// pivot and better than rotation only.
TEST(RotationCentre, RecoversThePivotOverDepthOnSimulatedPhotos) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  for (const PivotCase& pc : kCases) {
    UNSHAKE_REQUIRE_DATA(path, pc.photo);
    const cv::Mat sharp = ReadImage(path);
    const Camera camera = testing::CentredCamera(sharp.cols, sharp.rows, 1.2 * sharp.cols, 0.02);
    Exposure exposure;
    exposure.start_ns = log.begin_ns() + SecondsToNs(pc.at_s);
    exposure.duration_ns = SecondsToNs(0.08);
    exposure.readout_ns = camera.readout_ns;
    const CameraMotion rotation = CameraMotion::FromGyro(
        log, exposure.start_ns, exposure.end_ns(), GyroIntegrationOptions::FromCamera(camera));
    CameraMotion truth = rotation;
    truth.SetTranslation(CameraTranslation::AboutPivot(pc.pivot_m),
                         SceneDepth::Constant(pc.depth_m));
    SimulateOptions o;
    o.noise_sigma = 0.003;
    o.seed = 5;
    const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, truth, camera, exposure, o));
    RotationCentreOptions options;
    const RotationCentreEstimate e =
        EstimateRotationCentre(blurred, rotation, camera, exposure, options);
    const Eigen::Vector3d want = pc.pivot_m / pc.depth_m;
    const double psnr_rotation = WienerPsnr(sharp, blurred, rotation, camera, exposure);
    const double psnr_truth = WienerPsnr(sharp, blurred, truth, camera, exposure);
    const double psnr_estimate = WienerPsnr(
        sharp, blurred, WithPivotOverDepth(rotation, e.pivot_over_depth), camera, exposure);
    EXPECT_NEAR(e.pivot_over_depth.z(), want.z(), 0.04) << pc.photo;
    if (options.lateral) {
      EXPECT_LT((e.pivot_over_depth.head<2>() - want.head<2>()).norm(), 0.06) << pc.photo;
    }
    EXPECT_GT(e.kernel_change_px, 1.0) << pc.photo;
    EXPECT_GT(psnr_estimate, psnr_rotation) << pc.photo;
    EXPECT_GT(psnr_estimate, psnr_truth - 0.5) << pc.photo;
  }
}

// Without a swing (the camera turns about its lens) the estimate stays near zero.
TEST(RotationCentre, NoPivotGivesNearZero) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim05.png");
  const ImuLog log = ReadImuLog(gyro);
  const cv::Mat sharp = ReadImage(path);
  const Camera camera = testing::CentredCamera(sharp.cols, sharp.rows, 1.2 * sharp.cols);
  Exposure exposure;
  exposure.start_ns = log.begin_ns() + SecondsToNs(83.0);
  exposure.duration_ns = SecondsToNs(0.08);
  const CameraMotion rotation = CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(),
                                                       GyroIntegrationOptions::FromCamera(camera));
  SimulateOptions o;
  o.noise_sigma = 0.003;
  o.seed = 6;
  const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, rotation, camera, exposure, o));
  RotationCentreOptions options;
  options.lateral = false;
  const RotationCentreEstimate e =
      EstimateRotationCentre(blurred, rotation, camera, exposure, options);
  EXPECT_NEAR(e.pivot_over_depth.z(), 0.0, 0.04);
}

TEST(RotationCentre, RejectsBadOptions) {
  RotationCentreOptions o;
  o.max_z = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.min_z = 0.1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
