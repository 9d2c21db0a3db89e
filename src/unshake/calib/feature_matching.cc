#include "unshake/calib/feature_matching.h"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/image/color.h"
#include "unshake/util/errors.h"

namespace unshake {

void FeatureMatchOptions::Validate() const {
  Require(max_features > 0, "features: max_features must be positive");
  Require(max_long_side_px >= 64, "features: max_long_side_px must be at least 64");
  Require(ratio > 0 && ratio < 1, "features: ratio must be in (0, 1)");
  Require(ransac_threshold > 0 && ransac_threshold < 0.5,
          "features: ransac_threshold must be in (0, 0.5)");
}

PhotoFeatures DetectFeatures(const cv::Mat& photo, const FeatureMatchOptions& options) {
  options.Validate();
  Require(
      !photo.empty() && photo.depth() == CV_32F && (photo.channels() == 1 || photo.channels() == 3),
      "features: the photo must be CV_32FC1 or CV_32FC3");
  cv::Mat gray;
  if (photo.channels() == 3) {
    cv::cvtColor(photo, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = photo;
  }
  // SIFT's contrast threshold is tuned for display-encoded images, not linear light.
  cv::Mat encoded;
  LinearToSrgb(gray).convertTo(encoded, CV_8U, 255.0);
  const double scale = std::min(
      1.0, options.max_long_side_px / static_cast<double>(std::max(photo.cols, photo.rows)));
  cv::Mat small = encoded;
  if (scale < 1) cv::resize(encoded, small, cv::Size(), scale, scale, cv::INTER_AREA);

  std::vector<cv::KeyPoint> keypoints;
  PhotoFeatures f;
  f.width = photo.cols;
  f.height = photo.rows;
  cv::SIFT::create(options.max_features)
      ->detectAndCompute(small, cv::noArray(), keypoints, f.descriptors);
  const double sx = photo.cols / static_cast<double>(small.cols);
  const double sy = photo.rows / static_cast<double>(small.rows);
  for (const auto& k : keypoints) {  // pixel centres at integers in both images
    f.points_px.emplace_back((k.pt.x + 0.5) * sx - 0.5, (k.pt.y + 0.5) * sy - 0.5);
  }
  return f;
}

FeatureMatches MatchFeatures(const PhotoFeatures& a, const PhotoFeatures& b,
                             const FeatureMatchOptions& options) {
  options.Validate();
  FeatureMatches out;
  if (a.descriptors.rows < 2 || b.descriptors.rows < 2) return out;
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(a.descriptors, b.descriptors, knn, 2);
  std::vector<cv::Point2f> pa, pb;
  for (const auto& m : knn) {
    if (m.size() == 2 && m[0].distance < options.ratio * m[1].distance) {
      const Eigen::Vector2d& x = a.points_px[m[0].queryIdx];
      const Eigen::Vector2d& y = b.points_px[m[0].trainIdx];
      pa.emplace_back(static_cast<float>(x.x()), static_cast<float>(x.y()));
      pb.emplace_back(static_cast<float>(y.x()), static_cast<float>(y.y()));
    }
  }
  out.ratio_passed = static_cast<int>(pa.size());
  if (pa.size() < 8) return out;
  const double threshold =
      std::max(2.0, options.ransac_threshold * std::max({a.width, a.height, b.width, b.height}));
  std::vector<unsigned char> inlier;
  const cv::Mat h = cv::findHomography(pa, pb, cv::RANSAC, threshold, inlier, 4000, 0.999);
  if (h.empty()) return out;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    if (!inlier[i]) continue;
    out.a_px.emplace_back(pa[i].x, pa[i].y);
    out.b_px.emplace_back(pb[i].x, pb[i].y);
  }
  return out;
}

}  // namespace unshake
