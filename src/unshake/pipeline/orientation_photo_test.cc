// A photo deblurred from an orientation log: two orientations, around the exposure only.
#include <gtest/gtest.h>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/orientation_log.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

// A photo blurred by a constant turn (the simulator's sub-sampled integration) gains as much
// from the orientations at the exposure's start and end as from the gyro's rates themselves.
// Measured on kodim01's crop: +4.50 dB from the gyro and from the orientations alike.
TEST(OrientationPhoto, TwoOrientationsDeblurAsWellAsTheGyro) {
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim01.png");
  const cv::Mat sharp = ReadImage(path)(cv::Rect(100, 60, 320, 240)).clone();
  Camera camera;
  camera.width = sharp.cols, camera.height = sharp.rows, camera.fx = camera.fy = 1.2 * sharp.cols;
  camera.cx = (sharp.cols - 1) / 2.0, camera.cy = (sharp.rows - 1) / 2.0;
  camera.cam_from_imu = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d rate_cam(0.05, 0.25, 0.02);
  const Exposure e{SecondsToNs(0.3), SecondsToNs(0.05), 0};
  const CameraMotion motion({SecondsToNs(0.2), SecondsToNs(0.5)}, {rate_cam, rate_cam});
  SimulateOptions so;
  so.noise_sigma = 0.003;
  const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, camera, e, so));
  // The device's orientations 10 ms before and after the exposure, in IMU axes.
  const Eigen::Quaterniond imu_from_cam(camera.cam_from_imu.transpose());
  const Eigen::Vector3d rate_imu = camera.cam_from_imu.transpose() * rate_cam;
  OrientationLog orientations;
  for (double t : {0.29, 0.36}) {
    orientations.t_ns.push_back(SecondsToNs(t));
    orientations.world_from_device.push_back(ExpMap(rate_imu * t));
  }
  PhotoOptions o;
  o.camera = camera;
  o.exposure = e;
  o.guard.check_log = false;  // a two-sample log has no other moments to compare
  const PhotoResult r = DeblurPhoto(blurred, RatesFromOrientations(orientations), o);
  EXPECT_EQ(r.report["guard"]["decision"], "deblurred");
  EXPECT_GT(Psnr(sharp, r.latent, 16) - Psnr(sharp, blurred, 16), 4.0);
}

}  // namespace
}  // namespace unshake
