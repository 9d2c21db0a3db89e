#include "unshake/restore/low_light.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "unshake/image/color.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

void LowLightOptions::Validate() const {
  Require(std::isfinite(min_input_noise_sigma) && min_input_noise_sigma >= 0 &&
              min_input_noise_sigma < 0.5,
          "low light: min_input_noise_sigma must be in [0, 0.5)");
  Require(std::isfinite(strength_scale) && strength_scale > 0 && strength_scale <= 10,
          "low light: strength_scale must be in (0, 10]");
}

LowLightResult DenoiseResidual(const cv::Mat& latent, double input_noise_sigma,
                               const LowLightOptions& options) {
  options.Validate();
  Require(latent.depth() == CV_32F && (latent.channels() == 1 || latent.channels() == 3),
          "low light: a float image of 1 or 3 channels is needed");
  LowLightResult result;
  result.latent = latent;
  if (!options.enabled || !(input_noise_sigma >= options.min_input_noise_sigma)) return result;
  // The filter works on 8-bit code values: the sRGB encoding the photo is written in.
  cv::Mat clipped = cv::max(cv::min(latent, 1.0), 0.0), code_values;
  LinearToSrgb(clipped).convertTo(code_values, CV_8U, 255.0);
  cv::Mat as_float;
  code_values.convertTo(as_float, CV_32F, 1.0 / 255);
  result.residual_noise = EstimateNoiseSigma(as_float) * 255;
  result.strength = options.strength_scale * result.residual_noise;
  if (result.strength < 0.5) return result;  // below half a code value the filter changes nothing
  cv::Mat denoised;
  const float h = static_cast<float>(result.strength);
  if (latent.channels() == 3) {
    cv::fastNlMeansDenoisingColored(code_values, denoised, h, h);
  } else {
    cv::fastNlMeansDenoising(code_values, denoised, h);
  }
  cv::Mat denoised_float;
  denoised.convertTo(denoised_float, CV_32F, 1.0 / 255);
  result.latent = SrgbToLinear(denoised_float);
  result.applied = true;
  return result;
}

}  // namespace unshake
