// The gyro bias a long log suggests by itself. A hand-held or mounted camera ends a recording of
// minutes facing about where it started, so its true mean angular velocity over the log is near
// zero (|net rotation| / duration), and the gyro's mean is its bias. On the 186 s phone_gyro log
// the mean is [0.0003, 0.0019, -0.0026] rad/s; its 30 s windows' means have an rms of
// 0.003-0.006 rad/s, 10 s windows 0.006-0.010 (docs/calibration.md, "The log's own bias").
// A camera that pans steadily breaks the assumption, so the calibration only uses this as a
// second place to search from and lets the photo decide.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "unshake/sensor/imu_log.h"

namespace unshake {

struct LogBias {
  Eigen::Vector3d bias_rad_s = Eigen::Vector3d::Zero();  // the gyro's time-weighted mean
  double span_s = 0;                                     // the log's duration
  bool usable = false;                                   // the log spans at least the minimum asked
};

// The time-weighted (trapezoid) mean of the gyro over the whole log; usable when the log spans
// at least `min_span_ns`. Gaps count at their length, as the integrated rotation does.
LogBias EstimateLogBias(const ImuLog& log, int64_t min_span_ns = 20'000'000'000);

}  // namespace unshake
