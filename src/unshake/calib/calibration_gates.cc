#include "unshake/calib/calibration_gates.h"

#include <cmath>

#include "unshake/util/errors.h"

namespace unshake {

void CalibrationGateOptions::Validate() const {
  Require(min_streak_confidence >= 0 && !std::isnan(min_streak_confidence),
          "min_streak_confidence must not be negative");
  Require(min_texture >= 0 && std::isfinite(min_texture), "min_texture must not be negative");
  Require(min_blur_px >= 0 && std::isfinite(min_blur_px), "min_blur_px must not be negative");
  Require(min_detail >= 0 && std::isfinite(min_detail), "min_detail must not be negative");
  Require(min_confidence >= 0 && min_confidence <= 1, "min_confidence must be in [0, 1]");
}

std::optional<CalibrationDecision> GatePhoto(double texture, double blur_px,
                                             const CalibrationGateOptions& options) {
  if (texture < options.min_texture) return CalibrationDecision::kTextureless;
  if (blur_px < options.min_blur_px) return CalibrationDecision::kNoMotion;
  return std::nullopt;
}

std::optional<CalibrationDecision> GateEstimate(bool given_chosen, double detail, double confidence,
                                                const CalibrationGateOptions& options) {
  if (given_chosen) return CalibrationDecision::kGivenExplainsBest;
  if (detail < options.min_detail) return CalibrationDecision::kLowDetail;
  if (confidence < options.min_confidence) return CalibrationDecision::kLowConfidence;
  return std::nullopt;
}

}  // namespace unshake
