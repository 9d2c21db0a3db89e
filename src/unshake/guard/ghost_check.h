// The guard's check after restoring (rule 3, photo and video). Where the kernels are too short
// for what blurred a region (a near object whose parallax they miss, docs/photo.md), deblurring
// leaves copies of the region's edges a kernel length apart: ghosts. Per region, the derivative
// along the kernel's line is correlated with itself displaced by about one kernel length, in
// the output and in the input. Where the output has edges and its correlation exceeds the
// input's (or 0, where the input's is negative: edges of opposite sign a kernel apart) by more
// than `limit`, the region keeps the input; the weights are blended without seams.
// docs/guard.md has the measurements that set the limits.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/kernel/kernel_field.h"

namespace unshake {

struct GhostCheckOptions {
  bool enabled = true;
  double limit = 0.3;  // Excess above which a region keeps the input
  // Only regions whose output has edges: its derivative's RMS at least this times the input
  // noise's. Where it has less, the copies are of noise (left by the deconvolution at the
  // kernel's near-zeros, periodic a kernel length apart too), not of edges.
  double min_contrast = 2;
  void Validate() const;
};

struct GhostRegion {
  cv::Rect rect;                 // in the photo's pixels
  double input_correlation = 0;  // the input's derivative against itself a kernel length along
  double output_correlation = 0;
  double input_contrast = 0;   // the input's derivative along the line, RMS over the noise's
  double output_contrast = 0;  // the output's, over the same
  bool keeps_input = false;
};

// The output's correlation less the input's, or less 0 where the input's is negative.
double Excess(const GhostRegion& region);

struct GhostCheck {
  bool measured = false;  // false: blur too short for ghosts, or the photo smaller than a region
  std::vector<GhostRegion> regions;
  int regions_kept = 0;
  cv::Mat deblurred_weight;  // CV_32F, the photo's size: 1 deblurred … 0 the input (measured only)

  bool AllKept() const { return measured && regions_kept == static_cast<int>(regions.size()); }
};

// The largest normalized correlation of `grey`'s derivative along `line` with itself displaced
// by 0.85–1.15 × `line`. 0 for lines shorter than 4 px.
double GhostCorrelation(const cv::Mat& grey, const cv::Point2d& line);

// The check of `latent` (restored from `blurred` with `field`; both linear, the same size).
GhostCheck CheckGhosts(const cv::Mat& blurred, const cv::Mat& latent, const KernelField& field,
                       const GhostCheckOptions& options);

// `latent` becomes weight·latent + (1 − weight)·blurred, in place (CV_32F, any channels).
void BlendWithInput(const cv::Mat& blurred, const cv::Mat& weight, cv::Mat& latent);

// The report's "ghost_check" entry.
nlohmann::json DescribeGhostCheck(const GhostCheck& check, const GhostCheckOptions& options);

}  // namespace unshake
