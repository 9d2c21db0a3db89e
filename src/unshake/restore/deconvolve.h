// Non-blind deconvolution, uniform or spatially variant, behind one interface.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "unshake/kernel/kernel_field.h"
#include "unshake/util/progress.h"

namespace unshake {

enum class DeconvMethod {
  kAuto,    // chosen per input (see ChooseMethod)
  kWiener,  // Tikhonov with a gradient prior, closed form in the Fourier domain
  kGauss,   // Levin et al. 2007 Gaussian prior: first and second derivatives, closed form
  kRl,      // Richardson–Lucy, Biggs–Andrews accelerated
  kHl,      // hyper-Laplacian prior (Krishnan & Fergus 2009), half-quadratic splitting
};

DeconvMethod ParseDeconvMethod(const std::string& name);
std::string MethodName(DeconvMethod method);

struct DeconvOptions {
  DeconvMethod method = DeconvMethod::kAuto;
  double noise_sigma = -1;     // < 0: estimated from the image
  double regularization = -1;  // < 0: chosen from the noise and the method
  int iterations = 0;          // 0: the method's default (rl, hl)
  double hl_alpha = 2.0 / 3.0;  // exponent of the hyper-Laplacian prior
  ProgressCallback progress;

  void Validate() const;
};

struct DeconvSummary {
  DeconvMethod method = DeconvMethod::kAuto;  // the method that ran
  double noise_sigma = 0;
  double regularization = 0;
  int iterations = 0;
  int windows = 0;  // FFT windows solved
  std::string note;
};

struct DeconvResult {
  cv::Mat latent;  // same size and type as the input
  DeconvSummary summary;
};

// Restores a linear CV_32FC1/CV_32FC3 image blurred by `field` (B = L ⊛ k per tile, blended
// smoothly between tiles). The field must have the image's size.
DeconvResult DeconvolveField(const cv::Mat& blurred, const KernelField& field,
                             const DeconvOptions& options = {});

// The same for one kernel over the whole image.
DeconvResult Deconvolve(const cv::Mat& blurred, const cv::Mat& kernel,
                        const DeconvOptions& options = {});

// The method kAuto picks for this input and noise level.
DeconvMethod ChooseMethod(const KernelField& field, double noise_sigma);

}  // namespace unshake
