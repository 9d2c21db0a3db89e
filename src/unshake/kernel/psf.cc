#include "unshake/kernel/psf.h"

#include <cmath>

#include "unshake/util/errors.h"

namespace unshake {

cv::Mat RasterizePsf(const Trajectory& trajectory) {
  Require(!trajectory.displacement_px.empty() &&
              trajectory.weight.size() == trajectory.displacement_px.size(),
          "trajectory must have displacements and one weight each");
  // A kernel size from a NaN would be garbage: refuse. (Callers in OpenMP loops check first,
  // with BlurWithinLimits; the kernel field checks its probes before its loop.)
  for (const auto& d : trajectory.displacement_px) {
    Require(std::isfinite(d.x()) && std::isfinite(d.y()),
            "the motion moves the image by a non-finite number of px");
  }
  const int radius = static_cast<int>(std::ceil(trajectory.MaxExtentPx())) + 1;
  const int size = 2 * radius + 1;
  cv::Mat k = cv::Mat::zeros(size, size, CV_64F);
  double total = 0;
  for (std::size_t i = 0; i < trajectory.displacement_px.size(); ++i) {
    const double w = trajectory.weight[i];
    if (w <= 0) continue;
    const double x = radius + trajectory.displacement_px[i].x();
    const double y = radius + trajectory.displacement_px[i].y();
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double ax = x - x0, ay = y - y0;
    k.at<double>(y0, x0) += w * (1 - ax) * (1 - ay);
    k.at<double>(y0, x0 + 1) += w * ax * (1 - ay);
    k.at<double>(y0 + 1, x0) += w * (1 - ax) * ay;
    k.at<double>(y0 + 1, x0 + 1) += w * ax * ay;
    total += w;
  }
  Require(total > 0, "trajectory has no positive weight (a flutter code with no open chop?)");
  cv::Mat out;
  k.convertTo(out, CV_32F, 1.0 / total);
  return out;
}

Eigen::Vector2d KernelCentroid(const cv::Mat& kernel) {
  Require(kernel.type() == CV_32FC1, "kernel must be CV_32FC1");
  double sx = 0, sy = 0, s = 0;
  for (int y = 0; y < kernel.rows; ++y) {
    for (int x = 0; x < kernel.cols; ++x) {
      const double v = kernel.at<float>(y, x);
      sx += v * (x - (kernel.cols - 1) / 2.0);
      sy += v * (y - (kernel.rows - 1) / 2.0);
      s += v;
    }
  }
  Require(s != 0, "kernel sums to zero");
  return {sx / s, sy / s};
}

double KernelCorrelation(const cv::Mat& a, const cv::Mat& b) {
  const int ry = std::max(a.rows, b.rows) / 2, rx = std::max(a.cols, b.cols) / 2;
  auto at = [](const cv::Mat& k, int dy, int dx) -> double {
    const int y = k.rows / 2 + dy, x = k.cols / 2 + dx;
    return (y >= 0 && y < k.rows && x >= 0 && x < k.cols) ? k.at<float>(y, x) : 0.0;
  };
  double ab = 0, aa = 0, bb = 0;
  for (int dy = -ry; dy <= ry; ++dy) {
    for (int dx = -rx; dx <= rx; ++dx) {
      const double va = at(a, dy, dx), vb = at(b, dy, dx);
      ab += va * vb;
      aa += va * va;
      bb += vb * vb;
    }
  }
  return ab / std::sqrt(aa * bb + 1e-300);
}

}  // namespace unshake
