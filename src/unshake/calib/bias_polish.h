// The online calibration's bias polish: within the chosen basin, the offset fixed, Nelder–Mead
// over the bias alone on the sparsity of deconvolved patches (phase-aware, it sees the bias
// better than the spectral measure), from the spectral optimum; kept only where the
// autocorrelation cue agrees that it is better (the sparsity alone overshoots on some photos:
// ungated it fixed kodim07 and cost chelsea 4.5 dB; docs/calibration.md, "Bias polish").
#pragma once

#include <Eigen/Core>

#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/search_space.h"

namespace unshake {

struct BiasPolishOptions {
  int evaluations = 30;  // 0 = off
  // Its own bias prior (the search space's units; 0 = none).
  double bias_prior = 0.0;
  // Its own sparsity patches (0 = the fine ones). 24 against the 8 fine ones, pipeline
  // restoration: calibrated - true log -2.60 -> -2.47 dB over 48 validation cases, -1.65 ->
  // -1.53 over the 7 tuning ones (docs/calibration.md).
  int patches = 24;
  bool gate = true;
  double step_rad_s = 0.003;  // the first simplex step per bias component

  void Validate() const;
};

// `polish`: the sparsity it minimizes; `bias_centre_rad_s`: its prior's centre. Returns the
// polished parameters, or `from` where the polish did not improve or its gate refused it.
MotionParameters PolishBias(const CountedObjective& polish, const CountedObjective& autocorrelation,
                            const SearchSpace& space, const Eigen::Vector3d& bias_centre_rad_s,
                            const MotionParameters& from, const BiasPolishOptions& options);

}  // namespace unshake
