#include "unshake/guard/guard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "unshake/kernel/psf.h"
#include "unshake/util/errors.h"

namespace unshake {

void GuardOptions::Validate() const {
  Require(skip_below_px >= 0 && skip_below_px < 1000,
          "guard: skip threshold must be in [0, 1000) px");
  Require(skip_max_shift_px >= 0, "guard: skip shift must not be negative");
  Require(log.tolerance >= 0 && log.tolerance < 10, "guard: log tolerance must be in [0, 10)");
  Require(log.near_tolerance >= 0 && log.near_tolerance < 10,
          "guard: log near tolerance must be in [0, 10)");
  Require(log.far_shift_ms > 0 && log.far_span_ms < 1e5 && log.far_shift_ms <= log.far_span_ms,
          "guard: other moments must lie in (0, 1e5) ms, the nearest first");
  Require(log.far_step_ms >= 1 && (log.far_span_ms - log.far_shift_ms) / log.far_step_ms < 1000,
          "guard: other moments must be at least 1 ms apart, and at most 1000 of them");
  for (double s : log.near_shifts_ms)
    Require(std::isfinite(s) && std::fabs(s) < log.far_shift_ms,
            "guard: near shifts must be nearer than the other moments");
  ghosts.Validate();
}

namespace {
// The kernel's covariance (weights normalized): for a line of length L it is L²/12 along the
// line.
struct KernelCovariance {
  double xx = 0, yy = 0, xy = 0;
  bool empty = true;  // no positive weight
};

KernelCovariance CovarianceOf(const cv::Mat& kernel) {
  double sum = 0, mx = 0, my = 0;
  for (int y = 0; y < kernel.rows; ++y) {
    for (int x = 0; x < kernel.cols; ++x) {
      const double k = kernel.at<float>(y, x);
      sum += k, mx += k * x, my += k * y;
    }
  }
  KernelCovariance c;
  if (!(sum > 0)) return c;
  mx /= sum, my /= sum;
  for (int y = 0; y < kernel.rows; ++y) {
    for (int x = 0; x < kernel.cols; ++x) {
      const double k = kernel.at<float>(y, x) / sum;
      c.xx += k * (x - mx) * (x - mx), c.yy += k * (y - my) * (y - my),
          c.xy += k * (x - mx) * (y - my);
    }
  }
  c.empty = false;
  return c;
}

double LargestVariance(const KernelCovariance& c) {
  return (c.xx + c.yy) / 2 + std::sqrt((c.xx - c.yy) * (c.xx - c.yy) / 4 + c.xy * c.xy);
}

// The equivalent line's length for the largest variance. Rasterizing splats each point
// bilinearly, which adds a(1 − a) per axis, 1/6 on average.
double LineLength(double largest_variance) {
  constexpr double kSplatVariance = 1.0 / 6;
  return std::sqrt(12 * std::max(0.0, largest_variance - kSplatVariance));
}
}  // namespace

double KernelBlurPx(const cv::Mat& kernel) {
  const KernelCovariance c = CovarianceOf(kernel);
  return c.empty ? 0 : LineLength(LargestVariance(c));
}

cv::Point2d KernelLinePx(const cv::Mat& kernel) {
  const KernelCovariance c = CovarianceOf(kernel);
  if (c.empty) return {0, 0};
  const double largest = LargestVariance(c);
  // The main axis: (λ − yy, xy), or the coordinate axis of the larger variance when xy = 0.
  cv::Point2d axis = std::fabs(c.xy) > 1e-12 ? cv::Point2d(largest - c.yy, c.xy)
                     : c.xx >= c.yy          ? cv::Point2d(1, 0)
                                             : cv::Point2d(0, 1);
  axis /= std::hypot(axis.x, axis.y);
  return axis * LineLength(largest);
}

double PredictedBlurPx(const KernelField& field) {
  const std::vector<cv::Mat>& kernels = field.kernels();
  const int count = static_cast<int>(kernels.size());
  double blur = 0;  // (a maximum: the same for any schedule)
#pragma omp parallel for schedule(static) reduction(max : blur) if (count > 16)
  for (int i = 0; i < count; ++i) blur = std::max(blur, KernelBlurPx(kernels[i]));
  return blur;
}

bool GuardSkips(const KernelField& field, const GuardOptions& options) {
  options.Validate();
  if (!options.enabled || PredictedBlurPx(field) >= options.skip_below_px) return false;
  for (const cv::Mat& k : field.kernels()) {
    if (KernelCentroid(k).norm() > options.skip_max_shift_px) return false;
  }
  return true;
}

namespace {

// One number with its unit, for the reasons' text.
std::string Formatted(const char* format, double v) {
  char s[32];
  std::snprintf(s, sizeof s, format, v);
  return s;
}
std::string Px(double v) { return Formatted("%.2f px", v); }
std::string Ms(double v) { return Formatted("%+.0f ms", v); }

nlohmann::json Describe(const LogConsistency& log) {
  if (!log.measured) return {{"measured", false}};
  return {{"measured", true},
          {"consistent", log.consistent},
          {"cost_at_given", log.cost_at_given},
          {"best_cost", log.best_cost},
          {"best_shift_ms", log.best_shift_ms},
          {"best_other_moment_cost", log.best_far_cost},
          {"best_near_offset_cost", std::isfinite(log.best_near_cost)
                                        ? nlohmann::json(log.best_near_cost)
                                        : nlohmann::json(nullptr)},
          {"median_cost", log.median_cost},
          {"median_other_moment_cost", log.median_far_cost},
          {"worst_cost", log.worst_cost}};
}

}  // namespace

nlohmann::json BlurCategory(double blur_px) {
  // The seed's categories of consumer-photo blur (px of the longest kernel).
  static constexpr double kUpperPx[] = {11, 21, 41, 61};
  int index = 0;
  while (index < 4 && blur_px > kUpperPx[index]) ++index;
  const std::string label =
      index < 4 ? "<= " + std::to_string(static_cast<int>(kUpperPx[index])) + " px" : "> 61 px";
  return {{"index", index + 1}, {"label", label}};
}

nlohmann::json SkippedReport(const KernelField& field, const GuardOptions& options) {
  const double blur = PredictedBlurPx(field);
  return {{"decision", "skipped"},
          {"reason", "the predicted blur (" + Px(blur) + ") is below " + Px(options.skip_below_px) +
                         ": the input is the output"},
          {"predicted_blur_px", blur},
          {"blur_category", BlurCategory(blur)}};
}

nlohmann::json KeptInputReport(const KernelField& field, const LogConsistency& log) {
  const double blur = PredictedBlurPx(field);
  const std::string why =
      log.far_refused
          ? "other moments of the log explain the photo's blur better than the given one "
            "(another moment's log, or a wrong offset?)"
          : "the log explains the photo's blur better with the time offset changed by " +
                Ms(log.best_shift_ms) + " (a wrong time offset? --calibrate estimates it)";
  return {{"decision", "kept-input"},
          {"reason", why + ": the input is the output"},
          {"predicted_blur_px", blur},
          {"blur_category", BlurCategory(blur)},
          {"log_consistency", Describe(log)}};
}

nlohmann::json DeblurredReport(const KernelField& field, const LogConsistency& log,
                               const GuardOptions& options) {
  std::string reason = "the predicted blur is large enough to restore";
  if (!options.enabled) {
    reason = "the guard is off";
  } else if (log.measured) {
    reason += ", and the log explains it best at the given time";
  } else if (options.check_log) {
    reason += "; the log could not be checked against the photo (too little texture or log)";
  }
  const double blur = PredictedBlurPx(field);
  nlohmann::json j = {{"decision", "deblurred"},
                      {"reason", reason},
                      {"predicted_blur_px", blur},
                      {"blur_category", BlurCategory(blur)}};
  if (options.check_log) j["log_consistency"] = Describe(log);
  return j;
}

void AddGhostCheck(const GhostCheck& check, const GhostCheckOptions& options,
                   nlohmann::json& guard) {
  guard["ghost_check"] = DescribeGhostCheck(check, options);
  if (!check.measured || check.regions_kept == 0) return;
  const std::string why =
      "deblurring left copies of edges a kernel length apart (kernels too short there: a near "
      "object's parallax, or a wrong kernel)";
  if (check.AllKept()) {
    guard["decision"] = "kept-input";
    guard["reason"] = "in every region " + why + ": the input is the output";
    return;
  }
  guard["decision"] = "partial";
  guard["reason"] = "in " + std::to_string(check.regions_kept) + " of " +
                    std::to_string(check.regions.size()) + " regions " + why +
                    ": those keep the input, blended, and the rest is deblurred";
}

}  // namespace unshake
