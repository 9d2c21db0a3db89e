// The guard: never a result worse than the input where the kernels cannot be trusted.
//
// Three rules, two decided before restoring (docs/guard.md has the measurements behind each):
//  1. skip: where the predicted blur is below `skip_below_px`, nothing is restored and the
//     output is the input, pixel for pixel;
//  2. the log (photo): the log must explain the photo's blur better at the given time than at
//     other moments, and nearly as well as at offsets tens of milliseconds away
//     (log_consistency.h); where it does not, the input is kept;
//  3. ghosts (photo), after restoring: regions where deblurring left copies of edges a kernel
//     length apart keep the input, blended without seams (ghost_check.h): "partial".
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "unshake/guard/ghost_check.h"
#include "unshake/guard/log_consistency.h"
#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct GuardOptions {
  bool enabled = true;
  double skip_below_px = 1.5;  // PredictedBlurPx
  // And the kernels' centroids within this of their centre (video: a skipped frame keeps its
  // rolling-shutter geometry, a restored one moves to the latent's, and a clip would wobble).
  double skip_max_shift_px = std::numeric_limits<double>::infinity();
  bool check_log = true;  // rule 2
  LogConsistencyOptions log;
  GhostCheckOptions ghosts;  // rule 3

  void Validate() const;
};

// The length of the line blur with the same spread as `kernel` along its main axis:
// sqrt(12·(λmax − 1/6)), λmax the covariance's largest eigenvalue less the bilinear splat's.
double KernelBlurPx(const cv::Mat& kernel);
// That line as a displacement in px, along the covariance's main axis (its sign is arbitrary).
cv::Point2d KernelLinePx(const cv::Mat& kernel);
// The largest KernelBlurPx over the field.
double PredictedBlurPx(const KernelField& field);

// Whether rule 1 applies (then nothing needs restoring).
bool GuardSkips(const KernelField& field, const GuardOptions& options);

// The seed's blur category of a predicted blur: {"index": 1…5, "label": "<= 11 px" … "> 61 px"}
// (≤ 11, ≤ 21, ≤ 41, ≤ 61, > 61 px). Reported; docs/guard.md has what each gains.
nlohmann::json BlurCategory(double blur_px);

// The report's "guard" entry for each outcome.
nlohmann::json SkippedReport(const KernelField& field, const GuardOptions& options);
nlohmann::json KeptInputReport(const KernelField& field, const LogConsistency& log);
nlohmann::json DeblurredReport(const KernelField& field, const LogConsistency& log,
                               const GuardOptions& options);
// Rule 3's verdict on a "deblurred" entry: "partial" where some regions keep the input,
// "kept-input" where all do, with the check's measures under "ghost_check".
void AddGhostCheck(const GhostCheck& check, const GhostCheckOptions& options,
                   nlohmann::json& guard);

}  // namespace unshake
