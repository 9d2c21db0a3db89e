// Kernel refinement on simulated cases with a known answer: a real photo blurred by a real phone
// gyro window, deblurred from a noisier copy of that log (the sensor estimate is off by a few
// pixels); the refined kernels must restore it better.
#include "unshake/calib/kernel_refinement.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

// The log with white noise of `sigma` rad/s added to every gyro sample.
ImuLog Noisier(const ImuLog& log, double sigma, uint64_t seed) {
  SensorSeries g = log.gyro_rad_s();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& v : g.values) v += Eigen::Vector3d(n(rng), n(rng), n(rng));
  return ImuLog(std::move(g));
}

double DeblurredPsnr(const cv::Mat& sharp, const cv::Mat& blurred, const KernelField& field) {
  DeconvOptions deconv;
  deconv.method = DeconvMethod::kWiener;
  return Psnr(sharp, DeconvolveField(blurred, field, deconv).latent, 8);
}

struct Outcome {
  double sensor, refined, truth;
  KernelRefinementSummary summary;
};

Outcome RunCase(const char* photo, double at_s, double gyro_noise, uint64_t seed) {
  const ImuLog log = ReadImuLog(testing::DataPath("phone_gyro/gyro_train.txt"));
  const cv::Mat sharp = ReadImage(testing::DataPath(photo));
  const Camera camera = testing::CentredCamera(sharp.cols, sharp.rows, 0.9 * sharp.cols, 0.02);
  Exposure exposure;
  exposure.start_ns = log.begin_ns() + SecondsToNs(at_s);
  exposure.duration_ns = 60'000'000;
  exposure.readout_ns = camera.readout_ns;
  const GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(camera);
  const CameraMotion truth =
      CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(), gyro);
  SimulateOptions so;
  so.noise_sigma = 0.003;
  so.seed = seed;
  const cv::Mat blurred = QuantizeLikeFile(SimulateBlur(sharp, truth, camera, exposure, so));
  const ImuLog noisy = Noisier(log, gyro_noise, seed);
  const CameraMotion sensed =
      CameraMotion::FromGyro(noisy, exposure.start_ns, exposure.end_ns(), gyro);
  const KernelField field = BuildKernelField(sensed, camera, exposure);
  const KernelRefinementOptions ro;  // the defaults
  const KernelRefinementResult r = RefineKernelField(blurred, sensed, camera, exposure, field, ro);
  Outcome o{DeblurredPsnr(sharp, blurred, field), DeblurredPsnr(sharp, blurred, r.field),
            DeblurredPsnr(sharp, blurred, BuildKernelField(truth, camera, exposure)), r.summary};
  return o;
}

// The test: with a noisy gyro, refinement raises PSNR.
TEST(KernelRefinement, RaisesPsnrWhenTheGyroIsNoisy) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim05.png");
  const Outcome o = RunCase("kodak24/kodim05.png", 83.0, 0.3, 5);
  EXPECT_GT(o.summary.refined, 0);
  EXPECT_GE(o.refined, o.sensor + 0.5)
      << "PSNR sensor " << o.sensor << ", refined " << o.refined << ", true kernels " << o.truth
      << " dB; " << o.summary.refined << " of " << o.summary.tiles << " tiles refined";
}

TEST(KernelRefinement, RejectsBadOptions) {
  KernelRefinementOptions o;
  o.levels = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
