// When the online calibration keeps the given values: before the search (a photo it cannot
// calibrate from) and after it (an estimate it does not trust).
#pragma once

#include <optional>

#include "unshake/calib/calibration_decision.h"

namespace unshake {

struct CalibrationGateOptions {
  // Light streaks (calib/light_streaks.h): with at least this streak confidence (daylight
  // photos: <= 0.18, simulated night photos ~0.8) and no extra_measure, the offset comes from
  // the streaks' shapes alone (the bias stays as given). > 1: off.
  double min_streak_confidence = 0.4;
  // Patches whose mean texture-to-noise ratio (BlurObjective::texture) is below this make the
  // photo "textureless".
  double min_texture = 1.5;
  // Below this largest blur over the searched offsets (px) the gyro shows almost no motion.
  double min_blur_px = 1.5;
  // Below this BlurObjective::Detail (at the chosen candidate) the photo is "low-detail": nothing
  // at the pixel scale shows the kernels' fine structure, so the measures' choice is not trusted
  // (confidence 0, the given values kept). Measured: 0.17-0.82 on the simulated cases made from
  // real photos, 0.016 on the benchmark's 8x upscale, 0.005 on a photo shrunk 8x and blown up
  // again (docs/calibration.md).
  double min_detail = 0.05;
  // Below this confidence the given values are kept.
  double min_confidence = 0.1;

  void Validate() const;
};

// Before the search: kTextureless or kNoMotion, or nothing where the photo can be calibrated from.
std::optional<CalibrationDecision> GatePhoto(double texture, double blur_px,
                                             const CalibrationGateOptions& options);

// After the search: kGivenExplainsBest, kLowDetail or kLowConfidence, or nothing where the
// estimate is to be applied.
std::optional<CalibrationDecision> GateEstimate(bool given_chosen, double detail, double confidence,
                                                const CalibrationGateOptions& options);

}  // namespace unshake
