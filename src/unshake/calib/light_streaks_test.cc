// Light streaks on simulated night photos with a known answer: a dark scene (a real photo at 2%
// of its brightness) with a few point lights, blurred by a real phone gyro window (phone_gyro)
// through the simulator with a time offset the cue is not told, clipped at saturation.
#include "unshake/calib/light_streaks.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <ctime>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "unshake/calib/light_streak_objective.h"
#include "unshake/calib/online_calibration.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"
#include "unshake/testing/cameras.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

// The lights' brightness over saturation.
std::pair<double, double> LevelRange() { return {5, 20}; }

struct NightCase {
  cv::Mat blurred;
  Camera truth;
  Exposure exposure;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> lights;  // latent positions
  // Where each light's kernel puts it: the centroid of the kernel's support (a saturated streak
  // is lit evenly along its path) and every point of the path.
  std::vector<Eigen::Vector2d> streak_centres;
  std::vector<std::vector<Eigen::Vector2d>> paths;
  double blur_px = 0;  // the largest kernel extent at the lights
};

// `scene` darkened to 2% with `lights` point lights (tiny Gaussians, σ 0.6 px) whose flux is
// 5-20x what saturates the blurred photo along their streak (flux = level × the streak's path
// length), blurred by the log's motion from IMU time `imu_start_ns` with the camera clock at
// IMU + `offset_ns`, noise σ 0.003, clipped to [0, 1] and 8-bit quantized.
NightCase MakeNightCase(const cv::Mat& scene, const ImuLog& log, int64_t imu_start_ns,
                        int64_t offset_ns, const Eigen::Vector3d& bias, double exposure_s,
                        double fx, int lights, uint64_t seed) {
  NightCase c;
  c.truth = testing::CentredCamera(scene.cols, scene.rows, fx, 0.02);
  c.truth.time_offset_ns = offset_ns;
  c.bias = bias;
  c.exposure.start_ns = imu_start_ns + offset_ns;
  c.exposure.duration_ns = SecondsToNs(exposure_s);
  c.exposure.readout_ns = c.truth.readout_ns;
  GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(c.truth);
  gyro.gyro_bias_rad_s = bias;
  const CameraMotion motion =
      CameraMotion::FromGyro(log, c.exposure.start_ns, c.exposure.end_ns(), gyro);
  cv::Mat latent = scene * 0.02;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.15 * scene.cols, 0.85 * scene.cols),
      uy(0.15 * scene.rows, 0.85 * scene.rows), level(LevelRange().first, LevelRange().second);
  while (static_cast<int>(c.lights.size()) < lights) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    bool near = false;
    for (const auto& q : c.lights) near |= (p - q).norm() < 0.18 * scene.cols;
    if (near) continue;
    const Trajectory t = DenseTrajectory(motion, c.truth, c.exposure, p, 0.25);
    double length = 0;
    for (std::size_t j = 1; j < t.displacement_px.size(); ++j) {
      length += (t.displacement_px[j] - t.displacement_px[j - 1]).norm();
    }
    const cv::Mat k = RasterizePsf(t);
    c.blur_px = std::max(c.blur_px, t.MaxExtentPx());
    c.lights.push_back(p);
    cv::Mat support;
    cv::threshold(k, support, 0, 1, cv::THRESH_BINARY);
    c.streak_centres.push_back(p + KernelCentroid(support / cv::sum(support)[0]));
    std::vector<Eigen::Vector2d> path;
    for (const auto& d : t.displacement_px) path.push_back(p + d);
    c.paths.push_back(path);
    const double flux = level(rng) * std::max(1.0, length);
    for (int y = static_cast<int>(p.y()) - 3; y <= static_cast<int>(p.y()) + 3; ++y) {
      for (int x = static_cast<int>(p.x()) - 3; x <= static_cast<int>(p.x()) + 3; ++x) {
        const double r2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
        const float v = static_cast<float>(flux * std::exp(-r2 / (2 * 0.36)) / (2 * M_PI * 0.36));
        if (latent.channels() == 3)
          latent.at<cv::Vec3f>(y, x) += cv::Vec3f(v, v, v);
        else
          latent.at<float>(y, x) += v;
      }
    }
  }
  SimulateOptions o;
  o.noise_sigma = 0.003;
  o.seed = seed;
  cv::Mat blurred = SimulateBlur(latent, motion, c.truth, c.exposure, o);
  cv::min(blurred, 1.0, blurred);
  cv::max(blurred, 0.0, blurred);
  c.blurred = QuantizeLikeFile(blurred);
  return c;
}

MotionParameters Parameters(const NightCase& c, int64_t offset_ns, const Eigen::Vector3d& bias) {
  MotionParameters p;
  p.time_offset_ns = offset_ns;
  p.gyro_bias_rad_s = bias;
  p.readout_ns = c.truth.readout_ns;
  return p;
}

struct Window {
  const char* photo;
  double at_s;
  int64_t offset_ns;
  Eigen::Vector3d bias;
  double exposure_s;
  double fx_per_width;
};

// Typical phone settings (60 ms, fx = 0.9 width: 10-16 px of blur) and long night exposures
// (100-150 ms, fx = 2 widths: 40-100 px).
const Window kWindows[] = {
    {"kodak24/kodim03.png", 47.0, 40'000'000, {0.0, 0.0, 0.0}, 0.06, 0.9},
    {"kodak24/kodim07.png", 121.0, -55'000'000, {0.01, -0.02, 0.015}, 0.06, 0.9},
    {"demo_images/coffee.png", 83.0, 25'000'000, {0.0, 0.0, 0.0}, 0.06, 0.9},
    {"kodak24/kodim05.png", 12.0, 65'000'000, {-0.01, 0.02, -0.01}, 0.1, 2.0},
    {"kodak24/kodim01.png", 150.0, -30'000'000, {0.0, 0.0, 0.0}, 0.15, 2.0},
};

NightCase MakeNightCase(const Window& w, const ImuLog& log, int lights) {
  const cv::Mat scene = ReadImage(testing::DataPath(w.photo));
  NightCase c = MakeNightCase(scene, log, log.begin_ns() + SecondsToNs(w.at_s), w.offset_ns, w.bias,
                              w.exposure_s, w.fx_per_width * scene.cols, lights, 3);
  return c;
}

// A streak at every light, where the kernel puts it, and nothing else.
TEST(LightStreaks, FoundWhereTheKernelPutsEachLight) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  for (const Window& w : kWindows) {
    UNSHAKE_REQUIRE_DATA(path, w.photo);
    const NightCase c = MakeNightCase(w, log, 7);
    const std::vector<LightStreak> streaks = DetectLightStreaks(c.blurred);
    EXPECT_EQ(streaks.size(), c.lights.size()) << w.photo;
    for (std::size_t i = 0; i < c.lights.size(); ++i) {
      const LightStreak* nearest = nullptr;
      for (const auto& s : streaks) {
        if (!nearest || (s.centre - c.streak_centres[i]).norm() <
                            (nearest->centre - c.streak_centres[i]).norm()) {
          nearest = &s;
        }
      }
      ASSERT_NE(nearest, nullptr);
      EXPECT_LT((nearest->centre - c.streak_centres[i]).norm(), 2 + 0.05 * c.blur_px)
          << w.photo << " light " << i;
      // The whole path lies in the streak's box (the light's own size and the bilinear splat
      // add up to 2 px).
      int outside = 0;
      for (const auto& q : c.paths[i]) {
        outside += q.x() < nearest->box.x - 2 || q.y() < nearest->box.y - 2 ||
                   q.x() > nearest->box.br().x + 1 || q.y() > nearest->box.br().y + 1;
      }
      EXPECT_EQ(outside, 0) << w.photo << " light " << i;
    }
    EXPECT_GT(LightStreakConfidence(streaks), 0.5) << w.photo;
  }
}

// The cost over the offset ± 100 ms (1 ms steps, the true bias) is least within 3 ms of the
// true offset; a wrong bias at the true offset costs more.
TEST(LightStreaks, ScoreIsBestAtTheTrueOffsetAndBias) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  for (const Window& w : kWindows) {
    UNSHAKE_REQUIRE_DATA(path, w.photo);
    const NightCase c = MakeNightCase(w, log, 7);
    const LightStreakObjective objective(c.blurred, log, c.truth, c.exposure);
    ASSERT_FALSE(objective.streaks().empty()) << w.photo;
    int64_t best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int64_t d = -100; d <= 100; ++d) {
      const int64_t offset = w.offset_ns + d * 1'000'000;
      const double cost = objective.Cost(Parameters(c, offset, c.bias));
      if (cost < best_cost) best_cost = cost, best = offset;
    }
    const double at_truth = objective.Cost(Parameters(c, w.offset_ns, c.bias));
    const LightStreakScore truth = objective.Score(Parameters(c, w.offset_ns, c.bias));
    EXPECT_NEAR(best * 1e-6, w.offset_ns * 1e-6, 3.0) << w.photo;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3d wrong = c.bias;
      wrong[axis] += 0.05;
      const double cost = objective.Cost(Parameters(c, w.offset_ns, wrong));
      EXPECT_GT(cost, at_truth) << w.photo << " axis " << axis;
    }
  }
}

// The online calibration on night photos: the given offset 35 ms off, the streaks (the fourth
// voter, or alone where the photo is textureless) must bring it back within 3 ms.
TEST(LightStreaks, OnlineCalibrationFindsTheOffsetOfANightPhoto) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  for (const Window& w : {kWindows[0], kWindows[3]}) {
    UNSHAKE_REQUIRE_DATA(path, w.photo);
    const NightCase c = MakeNightCase(w, log, 7);
    Camera given = c.truth;
    given.time_offset_ns = c.truth.time_offset_ns - 35'000'000;
    OnlineCalibrationOptions o;
    o.targets.gyro_bias = false;
    const OnlineCalibrationResult r = CalibrateOnline(c.blurred, log, given, c.exposure, c.bias, o);
    EXPECT_EQ(r.summary.outcome, CalibrationDecision::kAppliedLightStreaks)
        << w.photo << ": " << r.summary.decision;
    EXPECT_TRUE(r.applied) << w.photo;
    EXPECT_NEAR(r.camera.time_offset_ns * 1e-6, c.truth.time_offset_ns * 1e-6, 3.0) << w.photo;
    EXPECT_GE(r.summary.streak_confidence, o.gates.min_streak_confidence) << w.photo;
  }
}

// The same dark scenes without lights: no streaks, no confidence, and a constant cost.
TEST(LightStreaks, NoLightsNoStreaks) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  const ImuLog log = ReadImuLog(gyro);
  const Window& w = kWindows[0];
  UNSHAKE_REQUIRE_DATA(path, w.photo);
  const NightCase c = MakeNightCase(w, log, 0);
  const LightStreakObjective objective(c.blurred, log, c.truth, c.exposure);
  EXPECT_TRUE(objective.streaks().empty());
  EXPECT_EQ(objective.confidence(), 0.0);
  EXPECT_EQ(objective.Cost(Parameters(c, w.offset_ns, c.bias)), 1.0);
}

// Daylight photos (highlights, lit walls, sky) give little confidence: below 0.3, where the
// night cases above give 0.8. (The vote should want more than that.)
TEST(LightStreaks, DaylightPhotosGiveLittleConfidence) {
  int photos = 0;
  for (const char* dir : {"kodak24", "demo_images"}) {
    UNSHAKE_REQUIRE_DATA(folder, dir);
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      const cv::Mat image = ReadImage(entry.path());
      const std::vector<LightStreak> streaks = DetectLightStreaks(image);
      EXPECT_LT(LightStreakConfidence(streaks), 0.3) << entry.path();
      ++photos;
    }
  }
  EXPECT_GE(photos, 12);
}

// Lit areas are not streaks: a bright window (a large saturated rectangle), a thick disc and a
// light at the frame border are all rejected, while a thin streak beside them is kept.
TEST(LightStreaks, RejectsLitAreasAndCutStreaks) {
  cv::Mat image(240, 320, CV_32FC1, cv::Scalar(0.02f));
  cv::rectangle(image, cv::Rect(20, 20, 40, 30), cv::Scalar(1.0f), cv::FILLED);    // window
  cv::circle(image, cv::Point(250, 60), 8, cv::Scalar(1.0f), cv::FILLED);          // disc
  cv::line(image, cv::Point(0, 200), cv::Point(20, 190), cv::Scalar(1.0f), 1);     // at the border
  cv::line(image, cv::Point(150, 150), cv::Point(180, 160), cv::Scalar(1.0f), 2);  // a streak
  const std::vector<LightStreak> streaks = DetectLightStreaks(image);
  ASSERT_EQ(streaks.size(), 1u);
  EXPECT_NEAR(streaks[0].centre.x(), 165, 2);
  EXPECT_NEAR(streaks[0].centre.y(), 155, 2);
  // Bright surroundings: the same streak on a lit wall is not isolated.
  cv::Mat lit(240, 320, CV_32FC1, cv::Scalar(0.5f));
  cv::line(lit, cv::Point(150, 150), cv::Point(180, 160), cv::Scalar(1.0f), 2);
  EXPECT_TRUE(DetectLightStreaks(lit).empty());
}

// A streak drawn by a kernel matches that kernel better than the kernel turned by 90 degrees or
// half as long.
TEST(LightStreaks, SimilarityPrefersTheKernelThatDrewTheStreak) {
  cv::Mat kernel(31, 31, CV_32FC1, cv::Scalar(0));
  for (int i = 0; i <= 20; ++i) {  // an L-shaped path
    kernel.at<float>(8, 5 + i) += 1;
    if (i <= 12) kernel.at<float>(8 + i, 25) += 1;
  }
  kernel /= cv::sum(kernel)[0];
  cv::Mat image(120, 120, CV_32FC1, cv::Scalar(0.01f));
  cv::Mat light(120, 120, CV_32FC1, cv::Scalar(0));
  light.at<float>(60, 60) = 200;
  cv::Mat streak, flipped;
  cv::flip(kernel, flipped, -1);  // filter2D correlates; B = L ⊛ k convolves
  cv::filter2D(light, streak, CV_32F, flipped, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  cv::GaussianBlur(streak, streak, cv::Size(0, 0), 0.7);
  image += streak;
  cv::min(image, 1.0, image);
  const std::vector<LightStreak> streaks = DetectLightStreaks(image);
  ASSERT_EQ(streaks.size(), 1u);
  const double same = StreakKernelSimilarity(streaks[0], kernel);
  cv::Mat turned, shorter = kernel.clone();
  cv::rotate(kernel, turned, cv::ROTATE_90_CLOCKWISE);
  shorter(cv::Rect(16, 0, 15, 31)) = 0;
  shorter /= cv::sum(shorter)[0];
  EXPECT_GT(same, 0.95);
  EXPECT_LT(StreakKernelSimilarity(streaks[0], turned), same - 0.1);
  EXPECT_LT(StreakKernelSimilarity(streaks[0], shorter), same - 0.1);
}

}  // namespace
}  // namespace unshake
