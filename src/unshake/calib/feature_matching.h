// SIFT features of photos and their RANSAC-filtered matches, the input of the intrinsics and
// axes calibration (camera_calibration.h).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

struct FeatureMatchOptions {
  int max_features = 3000;
  // Photos are detected at most this large (long side); coordinates are in the full photo.
  int max_long_side_px = 1600;
  double ratio = 0.75;  // Lowe's ratio test
  // RANSAC homography threshold, as a fraction of the long side (at least 2 px): a rotating
  // camera maps photos by a homography, so matches far from one are wrong or parallax.
  double ransac_threshold = 0.004;

  void Validate() const;
};

struct PhotoFeatures {
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> points_px;  // in the full photo's pixels
  cv::Mat descriptors;                     // one row per point
};

struct FeatureMatches {
  std::vector<Eigen::Vector2d> a_px, b_px;  // the RANSAC inliers, pairwise
  int ratio_passed = 0;                     // matches before RANSAC
};

// Detects features on a linear photo (CV_32FC1 or CV_32FC3).
PhotoFeatures DetectFeatures(const cv::Mat& photo, const FeatureMatchOptions& options = {});

// Matches two photos' features; fewer than 8 ratio-test matches give no matches.
FeatureMatches MatchFeatures(const PhotoFeatures& a, const PhotoFeatures& b,
                             const FeatureMatchOptions& options = {});

}  // namespace unshake
