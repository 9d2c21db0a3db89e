// Low light: what a noisy photo's restoration leaves of its noise, removed by non-local means
// (OpenCV's fastNlMeansDenoisingColored) at a strength matched to that residual noise, measured
// on the result itself rather than guessed from the input's. Only for photos whose input noise
// is high; the prior of the restoration has already followed the input's noise (deconvolve.h).
#pragma once

#include <opencv2/core.hpp>

namespace unshake {

struct LowLightOptions {
  bool enabled = true;
  // Input noise (linear σ, as DeconvSummary::noise_sigma) from which the step runs.
  double min_input_noise_sigma = 0.01;
  // The filter's strength h over the result's estimated noise, in 8-bit sRGB code values.
  double strength_scale = 1.0;

  void Validate() const;
};

struct LowLightResult {
  cv::Mat latent;  // linear, as given, or denoised
  bool applied = false;
  double residual_noise = 0;  // the result's noise before denoising, sRGB code values
  double strength = 0;        // the filter's h
};

// Denoises `latent` (linear, 1 or 3 channels) where `input_noise_sigma` calls for it.
LowLightResult DenoiseResidual(const cv::Mat& latent, double input_noise_sigma,
                               const LowLightOptions& options);

}  // namespace unshake
