#include "unshake/calib/calibration_decision.h"

namespace unshake {

const char* DecisionMessage(CalibrationDecision decision) {
  switch (decision) {
    case CalibrationDecision::kApplied:
      return "applied";
    case CalibrationDecision::kAppliedLightStreaks:
      return "applied: light streaks";
    case CalibrationDecision::kNothingToCalibrate:
      return "nothing to calibrate";
    case CalibrationDecision::kNoStreakFit:
      return "kept the given values: no streak fit";
    case CalibrationDecision::kTextureless:
      return "kept the given values: textureless photo";
    case CalibrationDecision::kNoMotion:
      return "kept the given values: the gyro shows almost no motion";
    case CalibrationDecision::kLogDoesNotCover:
      return "kept the given values: the log does not cover the exposure around the given offset";
    case CalibrationDecision::kNoCandidate:
      return "kept the given values: no candidate could be evaluated";
    case CalibrationDecision::kGivenExplainsBest:
      return "kept the given values: they explain the blur at least as well";
    case CalibrationDecision::kLowDetail:
      return "kept the given values: too little detail at the pixel scale";
    case CalibrationDecision::kLowConfidence:
      return "kept the given values: low confidence";
    case CalibrationDecision::kUndetermined:
      return "kept the given values: the photo does not determine them";
  }
  return "unknown";
}

bool IsApplied(CalibrationDecision decision) {
  return decision == CalibrationDecision::kApplied ||
         decision == CalibrationDecision::kAppliedLightStreaks;
}

}  // namespace unshake
