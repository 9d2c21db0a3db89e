// Light streaks: a small bright light blurred by the camera's motion draws the blur kernel
// itself, clipped where it saturates (Hu et al., CVPR 2016; Zhou et al.'s light-streak
// deblurring). Night photos have few edges for the blur measures of blur_objective.h but often
// such streaks; comparing their shapes with the kernels a candidate motion predicts there is a
// direct, phase-aware cue. docs/calibration_streaks.md describes the method and its accuracy.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

struct LightStreak {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // centroid of its clipped light
  cv::Rect box;         // bounding box of its region (full-resolution pixels)
  cv::Rect patch_rect;  // the region `patch` covers: box plus a margin, inside the frame
  // CV_32FC1 over patch_rect: the brightest channel minus the surroundings' level, clipped to
  // [0, 1]; the shape the kernel is compared with.
  cv::Mat patch;
  int saturated_px = 0;
  double isolation = 0;  // 1: black surroundings; 0: as bright as the detector allows
  double agreement = 0;  // how well its shape matches the most similar other streak (0..1)
};

struct LightStreakOptions {
  double saturation = 0.95;  // brightest-channel level counted as saturated (linear light)
  // Pixels at least this bright and connected to saturated ones belong to the streak.
  double extent_level = 0.3;
  int min_saturated_px = 3;
  int max_saturated_px = 5000;
  // The saturated share of the streak's region (>= extent_level) at least this.
  double min_saturated_fraction = 0.05;
  int max_extent_px = 0;  // largest box side; 0 = a quarter of the image's short side
  // Largest inscribed radius of the saturated pixels, px or 0.15 x the extent if more: thin
  // curves, not lit areas.
  double max_half_width_px = 4;
  int margin_px = 8;          // around the box: the patch, and where darkness is checked
  double max_surround = 0.2;  // the surroundings' 90th percentile must stay below this
  int max_streaks = 24;       // the most isolated are kept

  void Validate() const;
};

// Finds the streaks of a linear CV_32FC1/3 photo: bright regions holding saturated pixels that
// are small, thin, away from the frame border and alone in dark surroundings.
std::vector<LightStreak> DetectLightStreaks(const cv::Mat& blurred,
                                            const LightStreakOptions& options = {});

// How much the streaks can be trusted before any motion is known: 0 without streaks, growing
// with their number, their isolation and how well their shapes agree with each other.
double LightStreakConfidence(const std::vector<LightStreak>& streaks);

struct StreakMatchOptions {
  // The kernel is smoothed by this before clipping: the light's own size and the optics.
  double light_sigma_px = 0.7;
  // Both shapes are smoothed by this before they are compared, so that the score changes
  // smoothly with the motion parameters.
  double shape_sigma_px = 1.0;
  double robust_scale = 0.25;  // Geman–McClure scale on 1 - similarity
  double agree_above = 0.8;    // similarity counted as agreement

  void Validate() const;
};

// The similarity (0..1) of a streak with a kernel (CV_32FC1, any offset): the kernel times the
// brightness that saturates as many pixels as the streak has, clipped, then the cosine
// similarity of the two smoothed shapes at their best relative shift (sub-pixel peak).
double StreakKernelSimilarity(const LightStreak& streak, const cv::Mat& kernel,
                              const StreakMatchOptions& options = {});

// The predicted kernel at a pixel (full-resolution coordinates), e.g. rasterized from a
// candidate motion.
using KernelAt = std::function<cv::Mat(const Eigen::Vector2d& pixel)>;

struct LightStreakScore {
  double cost = 1;  // robust mean of 1 - similarity over the streaks, 0..1; lower is better
  double mean_similarity = 0;
  double agreement = 0;            // share of streaks whose similarity is at least agree_above
  std::vector<double> similarity;  // per streak
};

// Scores the kernels a candidate predicts against every streak. Without streaks: cost 1.
LightStreakScore ScoreLightStreaks(const std::vector<LightStreak>& streaks,
                                   const KernelAt& kernel_at,
                                   const StreakMatchOptions& options = {});

}  // namespace unshake
