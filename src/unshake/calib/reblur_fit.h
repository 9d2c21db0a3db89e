// The last step of the online calibration: the time offset fitted to the
// photo's pixels, not to a statistic of them (Joshi et al., "Image deblurring using inertial
// measurement sensors", 2010, fit the drift of their sensors the same way). On edge-rich patches it
// alternates a latent step (each patch deconvolved with its current kernel, hyper-Laplacian
// prior: edges come out sharp, ringing is suppressed) and a parameter step (Nelder–Mead over
// the offset on ‖∇(k(θ) ⊛ x − B)‖², the latents fixed). The blur
// measures of calib/blur_objective.h locate the basin; this corrects the offset by small
// amounts: a latent deconvolved with the current kernel absorbs part of that kernel's error, so
// each alternation moves only part of the way. docs/calibration.md ("Reblur fit") measures it.
#pragma once

#include <cstdint>

#include "unshake/calib/blur_objective.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct ReblurFitOptions {
  int patches = 12;
  // Working scale: the photo is shrunk until its largest kernel is at most this long (px).
  double max_kernel_px = 48;
  int alternations = 3;
  // The latent step's hyper-Laplacian prior, over the restoration's own: a latent that fits the
  // data to the noise absorbs a kernel error, one held to sharp edges leaves it in the residual.
  // Measured on the seven simulated cases (docs/calibration.md): 10 / 30 / 100 gave
  // -5.29 / -4.75 / -5.61 dB summed over the four typical ones (from -6.85 without the fit).
  double latent_prior_scale = 30;
  int evaluations = 40;                      // Nelder–Mead calls per parameter step
  int64_t max_offset_change_ns = 3'000'000;  // around the start
  // The offset alone is fitted: fitting the bias as well moved it further from the truth
  // (0.05 rad/s errors) and summed -8.18 dB over the four typical cases, against -4.75 for the
  // offset alone (docs/calibration.md, "Reblur fit").

  void Validate() const;
};

struct ReblurFitResult {
  MotionParameters parameters;
  double cost_start = 0;  // the data term at the start and at the end, both with the final latents
  double cost_end = 0;
  int evaluations = 0;
  int patches = 0;
  double scale = 1;  // working / full resolution
};

// `blurred`: the linear photo of `camera`'s size; `start`: the parameters to refine (their
// bias, readout and axes are kept).
ReblurFitResult FitByReblur(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                            const Exposure& exposure, const MotionParameters& start,
                            const ReblurFitOptions& options = {});

}  // namespace unshake
