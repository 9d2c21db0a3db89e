// The real capture in deepgyro/raw_shield_tablet: an Android tablet's blurred burst (7 frames,
// 33.3 ms apart, 20 ms exposures) with the IMU log recorded during it. No sharp original exists,
// so the image motion between frames checks the gyro interpretation and a no-reference cue
// judges the deblurring (docs/calibration.md, "The real DeepGyro capture"; docs/photo.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "unshake/image/image_io.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/deepgyro_capture.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

struct Capture {
  std::filesystem::path dir;
  ImuLog log;
  std::vector<DeepGyroFrame> frames;
  Camera camera;  // full resolution
};

// calibration.txt read as DeepGyro means it (sensor/deepgyro_capture.h): its IMU->camera
// reflection [[0,1,0],[1,0,0],[0,0,1]] becomes the proper rotation [[0,-1,0],[-1,0,0],[0,0,-1]]
// (x_cam = -y_imu, y_cam = -x_imu, z_cam = -z_imu), td = 22 ms becomes camera = imu + 17.55 ms.
Capture LoadCapture(const std::filesystem::path& dir) {
  Capture c{
      dir, ReadImuLog(dir / "imu/imu.txt"), ReadDeepGyroFrames(dir / "images/images.txt"), {}};
  c.camera = ReadDeepGyroCalibration(dir / "calibration.txt", 1920, 1080, c.frames[0].start_ns,
                                     c.log.begin_ns());
  return c;
}

// The other proper rotation that swaps x and y and looks along -z_imu, a half turn about z away:
// it predicts the image moving the wrong way (GyroMatchesImageMotion).
Eigen::Matrix3d HalfTurn(const Eigen::Matrix3d& cam_from_imu) {
  return Eigen::Vector3d(-1, -1, 1).asDiagonal() * cam_from_imu;
}

cv::Mat ReadFrame(const Capture& c, int i) {  // linear light
  char name[32];
  std::snprintf(name, sizeof name, "images/%04d.jpg", i + 1);
  return ReadImage(c.dir / name);
}

cv::Mat Grey(const cv::Mat& image, double scale) {
  cv::Mat g, s;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  cv::resize(g, s, cv::Size(), scale, scale, cv::INTER_AREA);
  return s;
}

// Where the gyro says the image centre moves from frame i to frame i+1 (rotation only): the
// centre row's reference times, x2 = K R(t2)^T R(t1) K^-1 x1.
Eigen::Vector2d PredictedCentreShift(const Capture& c, const Eigen::Matrix3d& cam_from_imu, int i) {
  GyroIntegrationOptions g = GyroIntegrationOptions::FromCamera(c.camera);
  g.cam_from_imu = cam_from_imu;
  const double y = c.camera.cy;
  auto ref = [&](int k) {
    return c.frames[k].start_ns +
           static_cast<int64_t>(y / (c.camera.height - 1) * c.camera.readout_ns) +
           c.frames[k].exposure_ns / 2;
  };
  const CameraMotion m = CameraMotion::FromGyro(c.log, ref(i), ref(i + 1), g);
  const Eigen::Matrix3d K = c.camera.K();
  const Eigen::Vector3d p(c.camera.cx, c.camera.cy, 1);
  const Eigen::Vector3d q = K * m.RefFromCam(ref(i + 1), ref(i)) * K.inverse() * p;
  return q.hnormalized() - p.head<2>();
}

// The measured shift of frame i+1 against frame i: phase correlation at quarter resolution,
// where the sensor's fixed pattern no longer outweighs the blurred scene.
Eigen::Vector2d MeasuredShift(const Capture& c, int i) {
  constexpr double kScale = 0.25;
  const cv::Mat a = Grey(ReadFrame(c, i), kScale), b = Grey(ReadFrame(c, i + 1), kScale);
  cv::Mat window;
  cv::createHanningWindow(window, a.size(), CV_32F);
  const cv::Point2d s = cv::phaseCorrelate(a, b, window);
  return Eigen::Vector2d(s.x, s.y) / kScale;
}

// The pairs the log covers under the stated offset (frames 2..6 of 7).
std::vector<int> CoveredPairs(const Capture& c) {
  std::vector<int> pairs;
  for (int i = 0; i + 1 < static_cast<int>(c.frames.size()); ++i) {
    const int64_t begin = c.frames[i].start_ns - c.camera.time_offset_ns;
    const int64_t end = c.frames[i + 1].start_ns + c.frames[i + 1].exposure_ns +
                        c.camera.readout_ns - c.camera.time_offset_ns;
    if (begin >= c.log.begin_ns() && end <= c.log.end_ns()) pairs.push_back(i);
  }
  return pairs;
}

// The image moves ~200 px left between frames (the tablet pans right at ~3.3 rad/s). The gyro in
// camera axes must predict that direction; the vertical drift (~15 px down) comes from a small
// pitch rate and is reproduced too. Horizontally the image moves ~1.2x what rotation alone
// explains: the lens swings on a circle about the user (translation, parallax ~ d/Z).
TEST(DeepGyroCapture, GyroMatchesImageMotion) {
  UNSHAKE_REQUIRE_DATA(dir, "deepgyro/raw_shield_tablet");
  const Capture c = LoadCapture(dir);
  ASSERT_EQ(c.frames.size(), 7u);
  const std::vector<int> pairs = CoveredPairs(c);
  ASSERT_GE(pairs.size(), 3u);
  for (int i : pairs) {
    const Eigen::Vector2d measured = MeasuredShift(c, i);
    const Eigen::Vector2d predicted = PredictedCentreShift(c, c.camera.cam_from_imu, i);
    const Eigen::Vector2d half_turn = PredictedCentreShift(c, HalfTurn(c.camera.cam_from_imu), i);
    EXPECT_LT(measured.x(), -150) << "the image should move left";
    EXPECT_GT(measured.x() / predicted.x(), 1.0);
    EXPECT_LT(measured.x() / predicted.x(), 1.35);
    EXPECT_NEAR(measured.y(), predicted.y(), 8.0);
    EXPECT_GT(half_turn.x(), 0) << "the rejected axes must disagree";
  }
}

// Residual blur and ghosting both show in the autocorrelation ρ(τ) of the horizontal derivative
// (the blur is horizontal) at lags of 1..~1.3 blur lengths: a blurred edge is a ramp, so ρ falls
// off like a triangle as long as the blur (Hu et al.'s cue); ghost copies and ringing make ρ
// oscillate with the kernel length. A sharp, clean picture has derivatives that decorrelate
// within a few pixels. The cue is the mean |ρ| over those lags (lower is sharper). Unlike the
// gradient sparsity, it rises for ringing (docs/photo.md compares them on this capture).
// `blur_fraction` is the blur length over the image width. Computed on linear light, on the
// central 90% (the borders hold the restoration's edge effects), 480 px wide: at full
// resolution the JPEG's pixel noise and fixed pattern dominate the blurred frame's derivatives.
double DerivativeCorrelationCue(const cv::Mat& linear, double blur_fraction) {
  constexpr int kWidth = 480;
  cv::Mat grey;
  cv::cvtColor(linear, grey, cv::COLOR_BGR2GRAY);
  const cv::Rect centre(grey.cols / 20, grey.rows / 20, grey.cols * 9 / 10, grey.rows * 9 / 10);
  const double scale = static_cast<double>(kWidth) / grey.cols;
  cv::resize(grey(centre), grey, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat d;
  cv::Sobel(grey, d, CV_32F, 1, 0, 1);
  const int first = 3, last = static_cast<int>(std::ceil(1.3 * blur_fraction * kWidth));
  std::vector<double> r(last + 1, 0.0);
  for (int y = 0; y < d.rows; ++y) {
    const float* p = d.ptr<float>(y);
    for (int t = 0; t <= last; ++t) {
      double s = 0;
      for (int x = 0; x + t < d.cols; ++x) s += p[x] * p[x + t];
      r[t] += s;
    }
  }
  double cue = 0;
  for (int t = first; t <= last; ++t) cue += std::fabs(r[t] / r[0]);
  return cue / (last - first + 1);
}

// Deblurs frames 3 and 4 at half resolution (DeepGyro's own working scale) with the gyro axes
// above and the lens swinging about a point 0.5 m behind it, the scene depth taken from the
// parallax GyroMatchesImageMotion measures (Z = d / (ratio - 1)): rotation alone gives kernels
// ~18% short, and at full resolution the result shows ghost copies of vertical edges a kernel
// length apart (docs/photo.md). The cue must fall by a fifth at least: the blurred frames score
// within 2% of each other (0.284, 0.279), so a fifth is far beyond what the scene changes.
TEST(DeepGyroCapture, DeblurringRaisesSharpness) {
  UNSHAKE_REQUIRE_DATA(dir, "deepgyro/raw_shield_tablet");
  const Capture c = LoadCapture(dir);
  constexpr double kSwingRadiusM = 0.5;
  double ratio = 0;
  const std::vector<int> pairs = CoveredPairs(c);
  for (int i : pairs) {
    ratio += MeasuredShift(c, i).x() / PredictedCentreShift(c, c.camera.cam_from_imu, i).x() /
             pairs.size();
  }
  ASSERT_GT(ratio, 1.02);
  const double depth_m = kSwingRadiusM / (ratio - 1);
  for (int i : {2, 3}) {
    const DeepGyroFrame& f = c.frames[i];
    cv::Mat full = ReadFrame(c, i), blurred;
    cv::resize(full, blurred, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    auto deblur = [&]() {
      PhotoOptions o;
      const Camera& cam = c.camera;
      o.camera = CameraForImage(cam, blurred.cols, blurred.rows);
      o.exposure.start_ns = f.start_ns;
      o.exposure.duration_ns = f.exposure_ns;
      o.exposure.readout_ns = cam.readout_ns;
      o.translation.source = TranslationOptions::Source::kRotationCentre;
      o.translation.rotation_centre_cam_m = Eigen::Vector3d(0, 0, -kSwingRadiusM);
      o.translation.depth = SceneDepth::Constant(depth_m);
      // The noise estimator reads the JPEG's smoothed noise as ~0; at that level the 60 px
      // kernels' near-zeros amplify it into the whole picture.
      o.deconv.noise_sigma = 0.01;
      return DeblurPhoto(blurred, c.log, o).latent;
    };
    // From the inter-frame motion: 20 of 33.3 ms times ~200 px, over the 1920 px width.
    const double blur_fraction = 120.0 / 1920;
    const double before = DerivativeCorrelationCue(blurred, blur_fraction);
    const cv::Mat latent = deblur();
    const double after = DerivativeCorrelationCue(latent, blur_fraction);
    // The cue sees ghosts: the result averaged with itself one rotation-only kernel length
    // (~50 px here) away, what a kernel 18% short leaves, must score worse.
    cv::Mat ghosted;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 50, 0, 1, 0);
    cv::warpAffine(latent, ghosted, shift, latent.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    ghosted = 0.5 * (ghosted + latent);
    const double ghost = DerivativeCorrelationCue(ghosted, blur_fraction);
    EXPECT_LT(after, 0.8 * before) << "frame " << i + 1;
    EXPECT_GT(ghost, after) << "frame " << i + 1;
  }
}

// docs/photo.md's command on frame 3 at full resolution (one depth, 2.32 m, for the whole room):
// the near bookcase on the left blurs longer than its kernels, and deblurring leaves its edges
// repeated a kernel length apart across the wall beside it. The guard keeps the input there
// (rule 3, docs/guard.md) and the rest deblurred: "partial", every kept region in the left
// half, and the output there the input.
TEST(DeepGyroCapture, GuardKeepsTheInputWhereTheNearBookcaseGhosts) {
  UNSHAKE_REQUIRE_DATA(dir, "deepgyro/raw_shield_tablet");
  const Capture c = LoadCapture(dir);
  const DeepGyroFrame& f = c.frames[2];
  const cv::Mat blurred = ReadFrame(c, 2);
  PhotoOptions o;
  o.camera = c.camera;
  o.exposure = Exposure{f.start_ns, f.exposure_ns, c.camera.readout_ns};
  o.translation.source = TranslationOptions::Source::kRotationCentre;
  o.translation.rotation_centre_cam_m = Eigen::Vector3d(0, 0, -0.5);
  o.translation.depth = SceneDepth::Constant(2.32);
  o.deconv.noise_sigma = 0.01;
  const PhotoResult r = DeblurPhoto(blurred, c.log, o);
  const nlohmann::json& guard = r.report["guard"];
  ASSERT_EQ(guard["decision"], "partial") << guard.dump();
  const nlohmann::json& kept = guard["ghost_check"]["kept"];
  ASSERT_GE(kept.size(), 1u);
  for (const nlohmann::json& region : kept) {
    const cv::Rect rect(region["rect"][0], region["rect"][1], region["rect"][2], region["rect"][3]);
    EXPECT_LT(rect.x + rect.width / 2, blurred.cols / 2) << region.dump();
    // The middle of a kept region (the weights fade over an eighth of a region at its edges).
    const cv::Rect middle(rect.x + rect.width * 3 / 8, rect.y + rect.height * 3 / 8, rect.width / 4,
                          rect.height / 4);
    EXPECT_LT(cv::norm(r.latent(middle), blurred(middle), cv::NORM_INF), 0.02) << region.dump();
  }
  EXPECT_TRUE(r.restored);
  const cv::Rect right_half(blurred.cols * 3 / 4, 0, blurred.cols / 4, blurred.rows);
  EXPECT_GT(cv::norm(r.latent(right_half), blurred(right_half), cv::NORM_INF), 0.1);
}

}  // namespace
}  // namespace unshake
