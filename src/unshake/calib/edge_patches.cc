#include "unshake/calib/edge_patches.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace unshake {

void ForwardDifferences(const cv::Mat& grey, cv::Mat& gx, cv::Mat& gy) {
  const cv::Mat kx = (cv::Mat_<float>(1, 2) << -1, 1), ky = (cv::Mat_<float>(2, 1) << -1, 1);
  cv::filter2D(grey, gx, CV_32F, kx, cv::Point(0, 0), 0, cv::BORDER_REPLICATE);
  cv::filter2D(grey, gy, CV_32F, ky, cv::Point(0, 0), 0, cv::BORDER_REPLICATE);
}

int PatchSide(int wanted, const cv::Size& image) {
  const int n = std::min({wanted, image.width, image.height});
  return n % 2 ? n - 1 : n;
}

std::vector<EdgePatch> ChooseEdgePatches(const cv::Mat& grey, const cv::Mat& gx, const cv::Mat& gy,
                                         int side, int count, double max_saturated_fraction) {
  const int n = side;
  const cv::Mat saturated = grey > 0.98f;
  std::vector<EdgePatch> candidates;
  const int stride = std::max(8, n / 4);
  for (int y = 0; y + n <= grey.rows; y += stride) {
    for (int x = 0; x + n <= grey.cols; x += stride) {
      const cv::Rect r(x, y, n, n);
      if (cv::countNonZero(saturated(r)) > max_saturated_fraction * n * n) continue;
      const double a = cv::sum(gx(r).mul(gx(r)))[0] / (n * n);
      const double b = cv::sum(gx(r).mul(gy(r)))[0] / (n * n);
      const double c = cv::sum(gy(r).mul(gy(r)))[0] / (n * n);
      const Eigen::Vector2d centre(x + (n - 1) / 2.0, y + (n - 1) / 2.0);
      candidates.push_back(
          {r, centre, 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + b * b)});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const EdgePatch& a, const EdgePatch& b) { return a.texture > b.texture; });
  std::vector<EdgePatch> chosen;
  for (const EdgePatch& c : candidates) {
    if (static_cast<int>(chosen.size()) >= count) break;
    bool overlaps = false;
    for (const EdgePatch& p : chosen) overlaps |= (p.rect & c.rect).area() > 0.5 * n * n;
    if (!overlaps) chosen.push_back(c);
  }
  return chosen;
}

}  // namespace unshake
