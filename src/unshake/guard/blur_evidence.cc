#include "unshake/guard/blur_evidence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

// |F(x)|² of a real CV_32F image, same size.
cv::Mat PowerSpectrum(const cv::Mat& x) {
  cv::Mat spectrum, planes[2];
  cv::dft(x, spectrum, cv::DFT_COMPLEX_OUTPUT);
  cv::split(spectrum, planes);
  return planes[0].mul(planes[0]) + planes[1].mul(planes[1]);
}

// Σ_ω log m + P/m with m = s²·a + b per frequency (the half plane u ≤ N/2, DC left out),
// minimized over s² by golden section on log s² around the noise-free optimum mean(P/a).
double FittedCost(const cv::Mat& power, const cv::Mat& a, const cv::Mat& b) {
  const int half = power.cols / 2 + 1;
  double start = 0;
  int n = 0;
  for (int v = 0; v < power.rows; ++v) {
    for (int u = (v == 0); u < half; ++u, ++n) start += power.at<float>(v, u) / (a.at<float>(v, u) + 1e-12);
  }
  start = std::log(std::max(start / n, 1e-30));
  auto cost = [&](double log_s2) {
    const float s2 = static_cast<float>(std::exp(log_s2));
    double c = 0;
    for (int v = 0; v < power.rows; ++v) {
      const float* P = power.ptr<float>(v);
      const float* A = a.ptr<float>(v);
      const float* B = b.ptr<float>(v);
      for (int u = (v == 0); u < half; ++u) {
        const float m = s2 * A[u] + B[u] + 1e-30f;
        c += std::log(m) + P[u] / m;
      }
    }
    return c / n;
  };
  double lo = start - 4, hi = start + 1;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = cost(x1), f2 = cost(x2);
  for (int it = 0; it < 14; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = cost(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = cost(x2);
    }
  }
  return std::min(f1, f2);
}

// The kernel turned by `angle_deg` and scaled by `scale` about its centre pixel, on a canvas of
// `side` (the alternatives the kernel must beat).
cv::Mat WarpedKernel(const cv::Mat& kernel, double angle_deg, double scale, int side) {
  cv::Mat canvas = cv::Mat::zeros(side, side, CV_32F);
  const int x0 = (side - kernel.cols) / 2, y0 = (side - kernel.rows) / 2;
  kernel.copyTo(canvas(cv::Rect(x0, y0, kernel.cols, kernel.rows)));
  const cv::Point2f centre(x0 + kernel.cols / 2.0f, y0 + kernel.rows / 2.0f);
  cv::Mat warped;
  cv::warpAffine(canvas, warped, cv::getRotationMatrix2D(centre, angle_deg, scale), canvas.size(), cv::INTER_LINEAR);
  const double sum = cv::sum(warped)[0];
  return sum > 0 ? cv::Mat(warped / sum) : canvas;
}

BlurEvidence MeasurePatch(const cv::Mat& grey, const cv::Mat& kernel, cv::Point centre, double noise_sigma) {
  BlurEvidence e;
  const int limit = std::min(grey.cols, grey.rows);
  const int side = cv::getOptimalDFTSize(std::max(64, 2 * (3 * std::max(kernel.cols, kernel.rows) / 2)));
  if (side > limit || kernel.cols > side || kernel.rows > side) return e;
  const int x0 = std::clamp(centre.x - side / 2, 0, grey.cols - side);
  const int y0 = std::clamp(centre.y - side / 2, 0, grey.rows - side);
  e.patch = cv::Rect(x0, y0, side, side);
  const cv::Mat patch = grey(e.patch);
  cv::Mat window;
  cv::createHanningWindow(window, patch.size(), CV_32F);
  cv::Mat gx = cv::Mat::zeros(patch.size(), CV_32F), gy = cv::Mat::zeros(patch.size(), CV_32F);
  double sum2 = 0;
  for (int y = 0; y + 1 < side; ++y) {
    for (int x = 0; x + 1 < side; ++x) {
      const float p = patch.at<float>(y, x);
      gx.at<float>(y, x) = patch.at<float>(y, x + 1) - p;
      gy.at<float>(y, x) = patch.at<float>(y + 1, x) - p;
      sum2 += gx.at<float>(y, x) * gx.at<float>(y, x) + gy.at<float>(y, x) * gy.at<float>(y, x);
    }
  }
  e.texture = std::sqrt(sum2 / ((side - 1.0) * (side - 1.0)));
  // Too little texture above the noise to tell one blur from another.
  if (e.texture < std::max(3.0 * noise_sigma, 2e-3)) return e;
  const cv::Mat power = PowerSpectrum(gx.mul(window)) + PowerSpectrum(gy.mul(window));
  // The noise's gradient power: σ²·(|Dx|² + |Dy|²)·Σw².
  const double window_energy = cv::sum(window.mul(window))[0];
  cv::Mat noise(side, side, CV_32F);
  for (int v = 0; v < side; ++v) {
    for (int u = 0; u < side; ++u) {
      const double d = 4 * std::pow(std::sin(M_PI * u / side), 2) + 4 * std::pow(std::sin(M_PI * v / side), 2);
      noise.at<float>(v, u) = static_cast<float>(noise_sigma * noise_sigma * d * window_energy);
    }
  }
  auto cost_of = [&](const cv::Mat& k) { return FittedCost(power, PowerSpectrum(k), noise); };
  const double cost = cost_of(WarpedKernel(kernel, 0, 1, side));
  // No blur, half and one and a half times the blur, and the blur turned by 90 degrees.
  e.cost_margin = cost_of(WarpedKernel(cv::Mat::ones(1, 1, CV_32F), 0, 1, side)) - cost;
  e.evidence = e.cost_margin;
  for (const auto& [angle, scale] : {std::pair{0.0, 0.5}, {0.0, 1.5}, {90.0, 1.0}}) {
    e.evidence = std::min(e.evidence, cost_of(WarpedKernel(kernel, angle, scale, side)) - cost);
  }
  e.measured = true;
  return e;
}

}  // namespace

std::vector<BlurEvidence> MeasureBlurEvidence(const cv::Mat& blurred, const KernelField& field, double noise_sigma) {
  Require(blurred.depth() == CV_32F && (blurred.channels() == 1 || blurred.channels() == 3),
          "blur evidence needs a linear CV_32FC1/3 image");
  Require(blurred.cols == field.width() && blurred.rows == field.height(),
          "blur evidence: the kernel field is not of the image's size");
  cv::Mat grey;
  if (blurred.channels() == 3) {
    cv::cvtColor(blurred, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = blurred;
  }
  std::vector<BlurEvidence> out(field.size());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < field.size(); ++i) {
    const int tx = i % field.tiles_x(), ty = i / field.tiles_x();
    const Eigen::Vector2d c = field.TileCentre(tx, ty);
    out[i] = MeasurePatch(grey, field.kernel(tx, ty), cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())),
                          noise_sigma);
  }
  return out;
}

}  // namespace unshake
