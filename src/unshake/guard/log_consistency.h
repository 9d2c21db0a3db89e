// Is this the log of this photo? The blur objective of calibration (calib/blur_objective.h)
// scored at the given time offset and at offsets around it. The right log, at the right
// offset, explains the photo's blur better than the same log shifted by tens of milliseconds
// (the hand's motion changes within that); a log of another moment explains it no better at
// the given offset than anywhere else. Used by the guard (guard.h) before restoring.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

struct LogConsistencyOptions {
  // Near offsets, ms: the right log's given time sits at the bottom of its basin, so none of
  // them may explain the photo better by more than near_tolerance (below).
  std::vector<double> near_shifts_ms = {-80, -40, -20, -10, 10, 20, 40, 80};
  // Other moments of the same log: every far_step_ms from far_shift_ms to far_span_ms either
  // side (those the log covers), 46 of them.
  double far_shift_ms = 250, far_span_ms = 3000, far_step_ms = 125;
  // The given offset is consistent unless another moment explains the photo better: its cost
  // must be at most the best other moment's plus this fraction of the median's distance above
  // it. bench/log_check_bench on 55 right logs and 249 of other moments (docs/guard.md): 0
  // rejected 5 right and accepted 5 wrong, 0.05 3 and 7, 0.1 2 and 13 (8 moments at 0.1, the
  // rule before: 2 of 24 and 17 of 139). A right log refused costs a photo its whole gain, and
  // photos outnumber the logs of other moments.
  double tolerance = 0.1;
  // And the given cost must be at most the best near offset's plus this fraction of the other
  // moments' median distance above their best. bench/log_check_bench --restore 1 (docs/guard.md):
  // of 36 right logs it refuses none the rule above accepts; of the 7 other moments' logs the rule
  // above accepts it refuses 2 (-11.97 and -0.95 dB deblurred), and of the right log 10-40 ms late
  // 7, each of which deblurring made worse (-0.78 to -2.83 dB).
  double near_tolerance = 0.25;
  // The objective scored: 16 patches, where calibration uses 8. bench/log_check_bench
  // (docs/guard.md): right logs refused 2 of 36 with 8, 1 of 36 with 16; other moments' logs
  // accepted 9 and 10 of 132; and a 4 MP mosaic's right log that 8 refused is accepted.
  BlurObjectiveOptions objective = [] {
    BlurObjectiveOptions o;
    o.patches = 16;
    return o;
  }();

  // The offsets scored, ms: the near ones, then the far ones.
  std::vector<double> ShiftsMs() const;
};

struct LogConsistency {
  bool consistent = true;
  bool measured = false;  // false where the photo had no patches to score or the log too short
  double cost_at_given = 0, best_cost = 0, best_far_cost = 0, median_cost = 0, worst_cost = 0;
  double best_near_cost = 0;   // +infinity where the log covers no near offset
  double median_far_cost = 0;  // the median of the other moments' costs alone
  double best_shift_ms = 0;    // the time offset change (ms) that scored best_cost
  // Which rule refused the given time, when consistent is false: another moment explains the
  // blur better (far), or an offset tens of milliseconds away does (near: a wrong time offset,
  // or another moment's log whose costs only happened to be low).
  bool far_refused = false, near_refused = false;
};

LogConsistency CheckLogConsistency(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                                   const Exposure& exposure, const Eigen::Vector3d& gyro_bias_rad_s,
                                   const LogConsistencyOptions& options = {});

}  // namespace unshake
