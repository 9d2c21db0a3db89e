#include "unshake/guard/guard.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/guard/blur_evidence.h"
#include "unshake/util/errors.h"

namespace unshake {

void GuardOptions::Validate() const {
  Require(skip_below_px >= 0 && skip_below_px < 1000, "guard: skip threshold must be in [0, 1000) px");
  Require(std::isfinite(trust_evidence) && std::isfinite(distrust_evidence) && distrust_evidence < trust_evidence,
          "guard: the distrust evidence must be below the trust evidence");
  Require(max_regions >= 1 && max_regions <= 64, "guard: regions per axis must be in [1, 64]");
}

double PredictedBlurPx(const KernelField& field) {
  int extent = 1;
  for (const cv::Mat& k : field.kernels()) {
    double peak;
    cv::minMaxLoc(k, nullptr, &peak);
    int x0 = k.cols, x1 = -1, y0 = k.rows, y1 = -1;
    for (int y = 0; y < k.rows; ++y) {
      for (int x = 0; x < k.cols; ++x) {
        if (k.at<float>(y, x) > 0.01 * peak) {
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
      }
    }
    extent = std::max({extent, x1 - x0 + 1, y1 - y0 + 1});
  }
  return extent - 1.0;
}

bool GuardSkips(const KernelField& field, const GuardOptions& options) {
  options.Validate();
  return options.enabled && PredictedBlurPx(field) < options.skip_below_px;
}

GuardResult SkippedResult(const cv::Mat& blurred, const KernelField& field, const GuardOptions& options) {
  GuardResult r;
  r.output = blurred.clone();
  r.decision = "skipped";
  const double blur = PredictedBlurPx(field);
  r.reason = "the predicted blur (" + std::to_string(blur).substr(0, 4) + " px) is below " +
             std::to_string(options.skip_below_px).substr(0, 4) + " px: the input is the output";
  r.report = {{"decision", r.decision}, {"reason", r.reason}, {"predicted_blur_px", blur}};
  return r;
}

namespace {

// Rule 2's weight of one region's evidence.
double TrustWeight(double evidence, const GuardOptions& o) {
  return std::clamp((evidence - o.distrust_evidence) / (o.trust_evidence - o.distrust_evidence), 0.0, 1.0);
}

// The regions the guard judges: at most `max_regions` per axis, each with the kernel of the tile
// under its centre (the evidence needs patches a few kernels wide, and time).
KernelField GuardRegions(const KernelField& field, int max_regions) {
  const int rx = std::min(field.tiles_x(), max_regions), ry = std::min(field.tiles_y(), max_regions);
  const KernelField layout(field.width(), field.height(), rx, ry,
                           std::vector<cv::Mat>(rx * ry, cv::Mat::ones(1, 1, CV_32F)));
  std::vector<cv::Mat> kernels;
  for (int y = 0; y < ry; ++y) {
    for (int x = 0; x < rx; ++x) {
      const Eigen::Vector2d c = layout.TileCentre(x, y);
      const int tx = std::min(field.tiles_x() - 1, static_cast<int>(c.x() * field.tiles_x() / field.width()));
      const int ty = std::min(field.tiles_y() - 1, static_cast<int>(c.y() * field.tiles_y() / field.height()));
      kernels.push_back(field.kernel(tx, ty));
    }
  }
  return KernelField(field.width(), field.height(), rx, ry, std::move(kernels));
}

}  // namespace

GuardResult GuardRestoration(const cv::Mat& blurred, const cv::Mat& restored, const KernelField& field,
                             double noise_sigma, const GuardOptions& options) {
  options.Validate();
  Require(blurred.size() == restored.size() && blurred.type() == restored.type(),
          "guard: the restoration differs from the input in size or type");
  GuardResult r;
  r.report["predicted_blur_px"] = PredictedBlurPx(field);
  if (!options.enabled || !options.check_evidence) {
    r.output = restored;
    r.decision = "deblurred";
    r.reason = options.enabled ? "the blur is large enough to restore (evidence check off)" : "the guard is off";
    r.deblurred_fraction = 1;
    r.report.update({{"decision", r.decision}, {"reason", r.reason}});
    return r;
  }
  const KernelField regions_field = GuardRegions(field, options.max_regions);
  const std::vector<BlurEvidence> evidence = MeasureBlurEvidence(blurred, regions_field, noise_sigma);
  cv::Mat weights(regions_field.tiles_y(), regions_field.tiles_x(), CV_32F);
  double measured_sum = 0;
  int measured = 0;
  nlohmann::json regions = nlohmann::json::array();
  for (int i = 0; i < regions_field.size(); ++i) {
    const BlurEvidence& e = evidence[i];
    const double w = e.measured ? TrustWeight(e.evidence, options) : -1;
    const int rx = i % regions_field.tiles_x(), ry = i / regions_field.tiles_x();
    weights.at<float>(ry, rx) = static_cast<float>(w);
    if (e.measured) measured_sum += w, ++measured;
    regions.push_back({{"region", {rx, ry}},
                       {"patch", {e.patch.x, e.patch.y, e.patch.width, e.patch.height}},
                       {"measured", e.measured},
                       {"evidence", e.evidence},
                       {"cost_margin", e.cost_margin},
                       {"texture", e.texture},
                       {"weight", w}});
  }
  // A region too flat to judge takes the mean of the judged ones: it has little to lose.
  const double fill = measured > 0 ? measured_sum / measured : 0.0;
  for (float& w : cv::Mat_<float>(weights)) if (w < 0) w = static_cast<float>(fill);
  r.deblurred_fraction = cv::mean(weights)[0];
  const bool all = cv::countNonZero(weights < 0.999f) == 0;
  const bool none = cv::countNonZero(weights > 0.001f) == 0;
  if (measured == 0) {
    r.output = blurred.clone();
    r.decision = "kept-input";
    r.reason = "no region has the texture to check the kernels against";
  } else if (all) {
    r.output = restored;
    r.decision = "deblurred";
    r.reason = "every region shows the blur its kernel predicts";
  } else if (none) {
    r.output = blurred.clone();
    r.decision = "kept-input";
    r.reason = "no region shows the blur its kernel predicts (wrong log, offset or axes?)";
  } else {
    cv::Mat smooth, w3;
    cv::resize(weights, smooth, blurred.size(), 0, 0, cv::INTER_LINEAR);
    if (blurred.channels() == 3) {
      cv::merge(std::vector<cv::Mat>{smooth, smooth, smooth}, w3);
    } else {
      w3 = smooth;
    }
    const cv::Mat keep = cv::Scalar::all(1.0) - w3;
    r.output = restored.mul(w3) + blurred.mul(keep);
    r.decision = "partial";
    r.reason = "the input is kept where it does not show the blur its kernel predicts";
  }
  double mean_evidence = 0;
  for (const BlurEvidence& e : evidence) mean_evidence += e.measured ? e.evidence / measured : 0.0;
  r.report.update({{"decision", r.decision},
                   {"reason", r.reason},
                   {"mean_evidence", mean_evidence},
                   {"deblurred_fraction", r.deblurred_fraction},
                   {"trust_evidence", options.trust_evidence},
                   {"distrust_evidence", options.distrust_evidence},
                   {"regions", regions}});
  return r;
}

}  // namespace unshake
