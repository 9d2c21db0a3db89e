// Where the online calibration also searches from the log's own bias (calib/log_bias.h), and the
// offset scan that finishes a search whose bias stays there (docs/calibration.md, "The log's own
// bias").
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/log_bias.h"
#include "unshake/calib/search_space.h"

namespace unshake {

struct LogBiasSearchOptions {
  // Where the log spans at least `min_span_ns` and its long-run mean moves the kernels by at
  // least `min_drift_px` from the given bias, the coarse scan is repeated at that bias and its
  // best basins are refined from it; the vote chooses among all candidates.
  bool enabled = true;
  int64_t min_span_ns = 20'000'000'000;
  double min_drift_px = 0.5;
  // Those searches keep the bias at the log's (the offset alone refined), and where one of them
  // wins the vote the valley walk and the bias polish are skipped. false: the bias is refined
  // from the log's, with the bias prior centred there (measured: -2.04 dB against -2.38 held,
  // before the basins pooled their votes; docs/calibration.md).
  bool fixed = true;
  // There, the offset is then scanned over ± scan_reach_ns in scan_step_ns steps on the valley
  // walk's judge (the one-dimensional simplex on the spectral cost stopped up to 1 ms off).
  int64_t scan_reach_ns = 2'000'000;
  int64_t scan_step_ns = 250'000;

  void Validate() const;
};

// Whether the search runs from the log's bias: usable, visibly different from the given bias,
// within the bias bound.
bool SearchFromLogBias(const LogBias& log_bias, const SearchSpace& space,
                       const LogBiasSearchOptions& options);

// The offset alone scanned around `from` on `judge`; the lowest point (or `from`).
MotionParameters ScanOffsetAtSettledBias(const CountedObjective& judge, const SearchSpace& space,
                                         const MotionParameters& from,
                                         const LogBiasSearchOptions& options);

}  // namespace unshake
