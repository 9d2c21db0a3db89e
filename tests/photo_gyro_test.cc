// End to end on real data: real photos blurred by real gyro windows (phone_gyro, Lai et al.'s
// recordings) through DESIGN.md's physics, then deblurred from the same log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "gyro_cases.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/testing/biased_log.h"
#include "unshake/testing/cameras.h"

namespace unshake {
namespace {

using testing::CentredCamera;
using testing::GyroCase;

struct Gain {
  double before, after;
};

Gain Deblur(const GyroCase& g, const ImuLog& log) {
  PhotoOptions o;
  o.camera = g.camera;
  o.exposure = g.exposure;
  const PhotoResult r = DeblurPhoto(g.blurred, log, o);
  const Gain gain{Psnr(g.sharp, g.blurred), Psnr(g.sharp, r.latent)};
  return gain;
}

// Judged like issue 2: every case at least +3 dB, and the mean at least the +6.5 dB that
// scikit-image's Richardson-Lucy reaches with the exact per-tile kernels. The floors here are
// our measured level less a margin (+3.96 … +14.05 dB, mean 9.53, with the exact model across
// tiles and the RL polish; kodim01 @12 s, a long straight pan over dense texture, is the least).
TEST(PhotoGyro, PhoneGyroWindowsGain) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  const std::vector<std::pair<std::string, double>> photos = {{"kodak24/kodim01.png", 12.0},
                                                              {"kodak24/kodim03.png", 47.0},
                                                              {"kodak24/kodim05.png", 83.0},
                                                              {"kodak24/kodim07.png", 121.0},
                                                              {"demo_images/coffee.png", 150.0}};
  double total = 0;
  int n = 0;
  for (const auto& [file, at_s] : photos) {
    UNSHAKE_REQUIRE_DATA(path, file);
    const cv::Mat sharp = ReadImage(path);
    const GyroCase g = testing::MakeGyroCase(
        file + " @" + std::to_string(static_cast<int>(at_s)) + "s", sharp, log,
        log.begin_ns() + SecondsToNs(at_s), 0.06, 0.9 * sharp.cols, 0.02, 0.002, n);
    const Gain gain = Deblur(g, log);
    EXPECT_GE(gain.after - gain.before, 3.5) << g.name;
    total += gain.after - gain.before;
    ++n;
  }
  EXPECT_GE(total / n, 8.0);
}

// Rotation-centre calibration on a photo blurred by rotation alone must not invent a swing:
// a spurious one (found −1.1% cost, 1.1 px) cost this photo 2.2 dB before the apply rule.
TEST(PhotoGyro, RotationCentreCalibrationLeavesARotationOnlyBlurAlone) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim01.png");
  const ImuLog log = ReadImuLog(gyro);
  const cv::Mat sharp = ReadImage(path);
  const GyroCase g =
      testing::MakeGyroCase("kodim01 @12s", sharp, log, log.begin_ns() + SecondsToNs(12.0), 0.06,
                            0.9 * sharp.cols, 0.02, 0.002, 0);
  PhotoOptions o;
  o.camera = g.camera;
  o.exposure = g.exposure;
  const double plain = Psnr(g.sharp, DeblurPhoto(g.blurred, log, o).latent);
  o.calibrate = true;
  o.calibration.targets = CalibrationTargets::Parse("rotation-centre");
  const PhotoResult r = DeblurPhoto(g.blurred, log, o);
  const nlohmann::json& centre = r.report["calibration"]["rotation_centre"];
  EXPECT_FALSE(centre["applied"].get<bool>());
  EXPECT_GE(Psnr(g.sharp, r.latent), plain - 0.05);
}

// ... and where the camera did swing about a pivot behind the lens (0.4 m, scene at 1.5 m), the
// calibration applies it and the photo comes out sharper than with rotation alone.
TEST(PhotoGyro, RotationCentreCalibrationAppliesARealSwing) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim05.png");
  const ImuLog log = ReadImuLog(gyro);
  const cv::Mat sharp = ReadImage(path);
  PhotoOptions o;
  o.camera = CentredCamera(sharp.cols, sharp.rows, 1.2 * sharp.cols, 0.02);
  o.exposure.start_ns = log.begin_ns() + SecondsToNs(83.0);
  o.exposure.duration_ns = SecondsToNs(0.08);
  o.exposure.readout_ns = o.camera.readout_ns;
  PhotoOptions swing = o;
  swing.translation.source = TranslationOptions::Source::kRotationCentre;
  swing.translation.rotation_centre_cam_m = Eigen::Vector3d(0.0, 0.05, -0.4);
  swing.translation.depth = SceneDepth::Constant(1.5);
  SimulateOptions sim;
  sim.noise_sigma = 0.003;
  sim.seed = 5;
  const cv::Mat blurred =
      QuantizeLikeFile(SimulateBlur(sharp, PhotoMotion(log, swing), o.camera, o.exposure, sim));
  const double rotation_only = Psnr(sharp, DeblurPhoto(blurred, log, o).latent);
  o.calibrate = true;
  o.calibration.targets = CalibrationTargets::Parse("rotation-centre");
  const PhotoResult r = DeblurPhoto(blurred, log, o);
  const nlohmann::json& centre = r.report["calibration"]["rotation_centre"];
  EXPECT_TRUE(centre["applied"].get<bool>());
  // Measured: 19.34 dB rotation only, 25.60 with the swing found (+6.26); 0.5 dB to spare.
  EXPECT_GT(Psnr(sharp, r.latent), rotation_only + 5.8);
}

// kodim05 blurred by the phone log's motion at 83 s with typical phone settings (60 ms, fx = 0.9
// width, 20 ms readout), the case both calibration tests below start from.
GyroCase TypicalPhoneCase(const cv::Mat& sharp, const ImuLog& log) {
  return testing::MakeGyroCase("kodim05 @83s", sharp, log, log.begin_ns() + SecondsToNs(83.0), 0.06,
                               0.9 * sharp.cols, 0.02, 0.003, 3);
}

// Bare `--calibrate` (time offset and gyro bias) through the pipeline, given a log 45 ms off:
// the offset is found, the report says what each step did, and the photo gains over deblurring
// with the log as given.
TEST(PhotoGyro, DefaultCalibrationFindsTheOffsetAndReportsIt) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim05.png");
  const ImuLog log = ReadImuLog(gyro);
  const GyroCase g = TypicalPhoneCase(ReadImage(path), log);
  PhotoOptions o;
  o.camera = g.camera;
  o.camera.time_offset_ns = g.camera.time_offset_ns + SecondsToNs(0.045);  // the log as given
  o.exposure = g.exposure;
  const double uncalibrated = Psnr(g.sharp, DeblurPhoto(g.blurred, log, o).latent);
  o.calibrate = true;
  const PhotoResult r = DeblurPhoto(g.blurred, log, o);
  const nlohmann::json& c = r.report["calibration"];
  EXPECT_TRUE(c["applied"].get<bool>());
  EXPECT_EQ(c["calibrated"].get<std::string>(), "time-offset,gyro-bias");
  EXPECT_NEAR(c["time_offset_s"].get<double>(), g.camera.time_offset_ns * 1e-9, 0.005);
  ASSERT_EQ(c["gyro_bias_rad_s"].size(), 3u);
  EXPECT_LE(std::fabs(c["valley_shift_s"].get<double>()), 0.0105);  // the walk's reach is 10 ms
  EXPECT_LE(c["reblur_cost_change"].get<double>(), 0.0);            // kept only where it drops
  EXPECT_GT(c["confidence"].get<double>(), 0.0);
  EXPECT_GE(Psnr(g.sharp, r.latent), uncalibrated + 3.0);
}

// A biased gyro: the log as given is the recorded one plus a bias, and 45 ms off. The log's own
// long-run mean (calib/log_bias.h) is a second place for the calibration to search from; the
// photo decides that it is right, and the result comes within 1 dB of the true log's.
TEST(PhotoGyro, CalibrationFindsTheBiasOfABiasedGyro) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim05.png");
  const ImuLog recorded = ReadImuLog(gyro);
  const GyroCase g = TypicalPhoneCase(ReadImage(path), recorded);
  const Eigen::Vector3d bias(0.025, -0.02, 0.015);
  const ImuLog log = testing::WithGyroBias(recorded, bias);
  PhotoOptions o;
  o.camera = g.camera;
  o.exposure = g.exposure;
  o.gyro_bias_rad_s = bias;
  const double true_log = Psnr(g.sharp, DeblurPhoto(g.blurred, log, o).latent);
  o.gyro_bias_rad_s = Eigen::Vector3d::Zero();
  o.camera.time_offset_ns = g.camera.time_offset_ns + SecondsToNs(0.045);
  o.calibrate = true;
  const PhotoResult r = DeblurPhoto(g.blurred, log, o);
  const nlohmann::json& c = r.report["calibration"];
  EXPECT_TRUE(c["applied"].get<bool>());
  EXPECT_TRUE(c["log_bias"]["searched"].get<bool>());
  EXPECT_TRUE(c["log_bias"]["chosen"].get<bool>());
  EXPECT_NEAR(c["time_offset_s"].get<double>(), g.camera.time_offset_ns * 1e-9, 0.003);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(c["gyro_bias_rad_s"][a].get<double>(), bias[a], 0.005) << a;
  EXPECT_GE(Psnr(g.sharp, r.latent), true_log - 1.0);
}

// Lai et al.'s recordings: their info.txt gives the exposure (end = t_a - 0.08 s).
TEST(PhotoGyro, LaiRecordingsGainAtLeast4dB) {
  for (const char* rec : {"lai2016/gyro/gyro_01", "lai2016/gyro/gyro_02"}) {
    UNSHAKE_REQUIRE_DATA(dir, rec);
    UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim04.png");
    const ImuLog log = ReadImuLog(dir / "gyro.txt", ImuFormat::kLai);
    std::ifstream info(dir / "info.txt");
    double t_first, exposure_s, t_a;
    info >> t_first >> exposure_s >> t_a;
    const int64_t start = SecondsToNs(t_a - 0.08 - exposure_s);
    const cv::Mat sharp = ReadImage(photo);
    const GyroCase g = testing::MakeGyroCase(std::string(rec), sharp, log, start, exposure_s,
                                             0.8 * sharp.cols, 0.0, 0.002, 3);
    const Gain gain = Deblur(g, log);
    EXPECT_GE(gain.after - gain.before, 4.0) << g.name;
  }
}

}  // namespace
}  // namespace unshake
