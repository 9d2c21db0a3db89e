// The online calibration's validation set (docs/calibration.md, "Validation set"), moved here
// from the unit tests: kodak photos blurred by real phone-gyro windows (sim/simulate.h) with
// offsets of 25-80 ms of either sign and biases up to 0.03 rad/s per axis, drawn from a fixed
// seed, typical phone settings (fx 0.9 width, 60 ms exposure, 20 ms readout). Each case is
// calibrated with the default options and deblurred (Wiener) with the calibrated, the true and
// the uncalibrated parameters; one VAL row per case and a summary.
//
//   build/bench/calib_validation_bench [--cases N] [--from K] [--bias-in-log] [--pan X,Y,Z]
//                                      [--no-apply-rule]
// --bias-in-log: the log handed over is the recorded one plus the bias (a biased gyro);
// --pan: with it, the camera also turns steadily at this rate (rad/s) over the whole log.
// --no-apply-rule: the estimate is applied as it is (calib/calibration_uncertainty.h), and each
// row also gives what the rule would have applied (its PSNR and offset error: "rule").
// Each row: the estimate's offset error and uncertainty (ms), the confidence, the vote's share.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>

#include "unshake/calib/online_calibration.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/biased_log.h"
#include "unshake/testing/cameras.h"

namespace unshake {
namespace {

struct Flags {
  int cases = 12, from = 0;
  bool bias_in_log = false;
  bool apply_rule = true;
  Eigen::Vector3d pan = Eigen::Vector3d::Zero();
};

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--bias-in-log") {
      f.bias_in_log = true;
      continue;
    }
    if (a == "--no-apply-rule") {
      f.apply_rule = false;
      continue;
    }
    if (a == "--cases") {
      f.cases = std::atoi(v);
    } else if (a == "--from") {
      f.from = std::atoi(v);
    } else if (a == "--pan") {
      std::sscanf(v, "%lf,%lf,%lf", &f.pan.x(), &f.pan.y(), &f.pan.z());
    } else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
    ++i;
  }
  return f;
}

struct Case {
  cv::Mat sharp, blurred;
  Camera truth;  // the true offset
  Exposure exposure;
  Eigen::Vector3d bias;
};

Case MakeCase(const cv::Mat& sharp, const ImuLog& log, int64_t imu_start_ns, int64_t offset_ns,
              const Eigen::Vector3d& bias, uint64_t seed) {
  Case c;
  c.sharp = sharp;
  c.truth = testing::CentredCamera(sharp.cols, sharp.rows, 0.9 * sharp.cols, 0.02);
  c.truth.time_offset_ns = offset_ns;
  c.bias = bias;
  c.exposure = {imu_start_ns + offset_ns, SecondsToNs(0.06), c.truth.readout_ns};
  GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(c.truth);
  gyro.gyro_bias_rad_s = bias;
  const CameraMotion motion =
      CameraMotion::FromGyro(log, c.exposure.start_ns, c.exposure.end_ns(), gyro);
  SimulateOptions o;
  o.noise_sigma = 0.003;
  o.seed = seed;
  c.blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, c.truth, c.exposure, o));
  return c;
}

double DeblurredPsnr(const Case& c, const ImuLog& log, int64_t offset_ns,
                     const Eigen::Vector3d& bias) {
  GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(c.truth);
  gyro.time_offset_ns = offset_ns;
  gyro.gyro_bias_rad_s = bias;
  const CameraMotion motion =
      CameraMotion::FromGyro(log, c.exposure.start_ns, c.exposure.end_ns(), gyro);
  DeconvOptions deconv;
  deconv.method = DeconvMethod::kWiener;
  const cv::Mat latent =
      DeconvolveField(c.blurred, BuildKernelField(motion, c.truth, c.exposure), deconv).latent;
  return Psnr(c.sharp, latent, 8);
}

// With --no-apply-rule: what the rule would have applied (the estimate's kept parameters set to
// the given values), its PSNR against the true log's, its offset error and its decisions.
void PrintRuleColumns(const Case& c, const ImuLog& log, const OnlineCalibrationResult& r,
                      double offset_ms, double psnr_true) {
  const ParameterDecisions& d = r.summary.parameters;
  int64_t offset_ns = r.camera.time_offset_ns;
  Eigen::Vector3d bias = r.gyro_bias_rad_s;
  if (r.applied && !d.time_offset.applied) offset_ns = 0;
  if (r.applied && !d.gyro_bias.applied) bias.setZero();
  const double psnr = DeblurredPsnr(c, log, offset_ns, bias);
  const CalibrationUncertainty& u = r.summary.uncertainty;
  std::printf(
      " rule %+.2f | rule error %+.2f ms | offset %s | bias %s | excess %.2f %.2f | toward %.2f "
      "ms | change %.2f %.2f px |",
      psnr - psnr_true, offset_ns * 1e-6 - offset_ms, d.time_offset.why.c_str(),
      d.gyro_bias.why.c_str(), u.given_excess, u.given_bias_excess, u.time_offset_toward_given_ms,
      u.estimate_change_px, u.bias_change_px);
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  cv::RNG rng(2026);
  const double log_s = (log.end_ns() - log.begin_ns()) * 1e-9;
  double gap_sum = 0, gain_sum = 0;
  int within_1db = 0, within_5ms = 0, cases = 0;
  for (int i = 0; i < f.cases; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "kodak24/kodim%02d.png", 1 + (i * 5) % 12);
    const cv::Mat sharp = ReadImage(data + "/" + name);
    const double at = rng.uniform(1.0, log_s - 2.0);
    const double offset_ms = (rng.uniform(0, 2) ? 1 : -1) * rng.uniform(25.0, 80.0);
    const Eigen::Vector3d bias(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03),
                               rng.uniform(-0.03, 0.03));
    if (i < f.from) continue;  // the draws above keep later cases the same
    const ImuLog case_log = f.bias_in_log ? testing::WithGyroBias(log, bias + f.pan) : log;
    const Case c = MakeCase(sharp, case_log, log.begin_ns() + SecondsToNs(at),
                            SecondsToNs(offset_ms * 1e-3), bias, 100 + i);
    Camera given = c.truth;
    given.time_offset_ns = 0;
    OnlineCalibrationOptions options;
    options.uncertainty.apply_rule = f.apply_rule;
    const OnlineCalibrationResult r =
        CalibrateOnline(c.blurred, case_log, given, c.exposure, Eigen::Vector3d::Zero(), options);
    const double psnr_true = DeblurredPsnr(c, case_log, c.truth.time_offset_ns, c.bias);
    const double psnr_cal = DeblurredPsnr(c, case_log, r.camera.time_offset_ns, r.gyro_bias_rad_s);
    const double psnr_none = DeblurredPsnr(c, case_log, 0, Eigen::Vector3d::Zero());
    const double error_ms = r.camera.time_offset_ns * 1e-6 - offset_ms;
    const double estimate_error_ms = r.estimated_time_offset_ns * 1e-6 - offset_ms;
    const CalibrationUncertainty& u = r.summary.uncertainty;
    std::printf(
        "VAL | %s at %.1f s | %+.1f ms | %+.2f ms | blurred %.2f | true %.2f | cal %+.2f | none "
        "%+.2f | %.2f | %s | estimate %+.2f ms | unc %.2f ms%s %.2f px | bias unc %.4f %.4f %.4f | "
        "vote %.2f |",
        name, at, offset_ms, error_ms, Psnr(c.sharp, c.blurred, 8), psnr_true, psnr_cal - psnr_true,
        psnr_none - psnr_true, r.confidence, r.summary.decision.c_str(), estimate_error_ms,
        u.time_offset_ms, u.time_offset_bounded ? "" : "+", u.time_offset_kernel_change_px,
        u.gyro_bias_rad_s.x(), u.gyro_bias_rad_s.y(), u.gyro_bias_rad_s.z(), r.summary.vote_share);
    if (!f.apply_rule) PrintRuleColumns(c, case_log, r, offset_ms, psnr_true);
    std::printf("\n");
    std::fflush(stdout);
    ++cases;
    gap_sum += psnr_cal - psnr_true;
    gain_sum += psnr_cal - psnr_none;
    within_1db += psnr_cal >= psnr_true - 1;
    within_5ms += std::fabs(error_ms) <= 5;
  }
  std::printf(
      "VAL summary: %d cases, mean calibrated - true %.2f dB, mean gain %.2f dB, within 1 dB %d, "
      "within 5 ms %d\n",
      cases, gap_sum / std::max(cases, 1), gain_sum / std::max(cases, 1), within_1db, within_5ms);
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
