// Is this the log of this photo? The blur objective of calibration (calib/blur_objective.h)
// scored at the given time offset and at offsets around it. The right log, at the right
// offset, explains the photo's blur better than the same log shifted by tens of milliseconds
// (the hand's motion changes within that); a log of another moment explains it no better at
// the given offset than anywhere else. Used by the guard (guard.h) before restoring.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct LogConsistencyOptions {
  // Offsets scored around the given one, ms (those the log covers): near ones, where the
  // motion is similar, and far ones, other moments of the same log.
  std::vector<double> shifts_ms = {-2000, -1000, -500, -250, -80, -40, -20,  -10,
                                   10,    20,    40,   80,   250, 500, 1000, 2000};
  // Shifts at least this far are other moments; nearer ones, where the motion is similar and a
  // small calibration error can win, are only reported.
  double far_shift_ms = 250;
  // The given offset is consistent unless another moment explains the photo better: its cost
  // must be at most the best far one's plus this fraction of the median's distance above it.
  double tolerance = 0.1;
};

struct LogConsistency {
  bool consistent = true;
  bool measured = false;  // false where the photo had no patches to score or the log too short
  double cost_at_given = 0, best_cost = 0, best_far_cost = 0, median_cost = 0, worst_cost = 0;
  double best_shift_ms = 0;
};

LogConsistency CheckLogConsistency(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                                   const Exposure& exposure, const Eigen::Vector3d& gyro_bias_rad_s,
                                   const LogConsistencyOptions& options = {});

}  // namespace unshake
