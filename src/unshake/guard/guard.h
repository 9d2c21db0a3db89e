// The guard: never a result worse than the input where the kernels cannot be trusted.
//
// Two rules (docs/guard.md has the measurements behind each threshold):
//  1. skip: where the predicted blur is below `skip_below_px` nothing is restored and the
//     output is the input, pixel for pixel;
//  2. evidence: per region, the input must show the blur its kernel predicts (blur_evidence.h).
//     Regions with evidence keep the deblurred result, regions without keep the input, and the
//     weights between them are interpolated between region centres, so there are no seams.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct GuardOptions {
  bool enabled = true;
  double skip_below_px = 1.5;  // the longest kernel's extent, less one pixel
  bool check_evidence = true;  // rule 2
  // Evidence (nats per frequency) at and above which a region is trusted fully, and at and below
  // which the input is kept there; linear between.
  double trust_evidence = 0.10;
  double distrust_evidence = 0.02;
  int max_regions = 4;  // per axis

  void Validate() const;
};

// The blur the field predicts: the largest kernel extent (support above 1% of its peak) less
// one pixel; a still camera gives 0–1.
double PredictedBlurPx(const KernelField& field);

// Whether rule 1 applies (then nothing needs restoring).
bool GuardSkips(const KernelField& field, const GuardOptions& options);

struct GuardResult {
  cv::Mat output;            // linear, the input's size and type
  std::string decision;      // "deblurred", "partial", "kept-input", "skipped"
  std::string reason;
  double deblurred_fraction = 0;  // of the frame's area, by weight
  nlohmann::json report;     // decision, reason, measures, regions
};

// The skipped result: the input itself.
GuardResult SkippedResult(const cv::Mat& blurred, const KernelField& field, const GuardOptions& options);

// Rule 2 on a restoration of `blurred` with `field`; `noise_sigma` in linear light.
GuardResult GuardRestoration(const cv::Mat& blurred, const cv::Mat& restored, const KernelField& field,
                             double noise_sigma, const GuardOptions& options);

}  // namespace unshake
