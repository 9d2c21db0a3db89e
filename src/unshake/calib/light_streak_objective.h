// The light-streak cue (light_streaks.h) for candidate motion parameters, with the interface of
// BlurObjective (blur_objective.h), so that the online calibration can vote with both: the gyro
// is integrated with the candidate offset, bias, readout and axes, and the kernel at each streak
// is rasterized and compared with the streak.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/calib/blur_objective.h"
#include "unshake/calib/light_streaks.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"

namespace unshake {

// The kernel `motion` gives at a pixel (full resolution), as the blur objective rasterizes it
// (centred: the streak comparison does not see a shift). `motion` must outlive the function.
KernelAt MotionKernelAt(const CameraMotion& motion, const Camera& camera, const Exposure& exposure);

class LightStreakObjective {
 public:
  // Finds the streaks of `blurred` (linear CV_32FC1/3 of `camera`'s size) once.
  LightStreakObjective(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                       const Exposure& exposure, const LightStreakOptions& detect = {},
                       const StreakMatchOptions& match = {});

  // ScoreLightStreaks' cost (0..1, lower is better); 1 without streaks (then confidence() is
  // 0); +infinity where the log does not cover the exposure under these parameters.
  double Cost(const MotionParameters& parameters) const;
  LightStreakScore Score(const MotionParameters& parameters) const;

  const std::vector<LightStreak>& streaks() const { return streaks_; }
  double confidence() const { return confidence_; }  // LightStreakConfidence
  int64_t MinOffsetNs() const;
  int64_t MaxOffsetNs() const;

 private:
  const ImuLog* log_;
  Camera camera_;
  Exposure exposure_;
  StreakMatchOptions match_;
  std::vector<LightStreak> streaks_;
  double confidence_ = 0;
};

// The time offset the streaks alone favour: a scan of given ± range_ns in step_ns, then a
// golden-section search within ± one step of the best (each curve has one basin some ±20 ms
// wide on the simulated cases, docs/calibration_streaks.md). Other parameters stay as given.
MotionParameters FitOffsetOnStreaks(const LightStreakObjective& objective,
                                    const MotionParameters& given, int64_t range_ns,
                                    int64_t step_ns, int* evaluations = nullptr);

}  // namespace unshake
