// How an online calibration ended (as Ceres's TerminationType): applied, or why the given values
// were kept. The report's "decision" is the message of one of these.
#pragma once

namespace unshake {

enum class CalibrationDecision {
  kApplied,
  kAppliedLightStreaks,  // the offset from the light streaks' shapes (calib/light_streaks.h)
  kNothingToCalibrate,
  kNoStreakFit,
  kTextureless,
  kNoMotion,
  kLogDoesNotCover,  // the log does not cover the exposure around the given offset
  kNoCandidate,      // no candidate could be evaluated
  kGivenExplainsBest,
  kLowDetail,
  kLowConfidence,
  kUndetermined,  // the apply rule kept every parameter (calib/calibration_uncertainty.h)
};

// The report's wording ("applied", "kept the given values: low confidence", ...).
const char* DecisionMessage(CalibrationDecision decision);
// Whether the estimate replaced the given values.
bool IsApplied(CalibrationDecision decision);

}  // namespace unshake
