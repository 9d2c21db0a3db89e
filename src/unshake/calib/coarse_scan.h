// The online calibration's first step: the offset alone on a grid at the coarse scale, the bias
// at its given value, scored by the main measure and (hybrid) the sparsity, each curve normalized
// by its own spread and summed; the curves' basins are where the refinement starts.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/search_space.h"

namespace unshake {

struct CoarseScanOptions {
  int starts = 3;          // the best basins of the summed curve refined
  int measure_starts = 2;  // and each measure's own best basins (where not near those)

  void Validate() const;
};

// A curve's scale: median -> 0, minimum -> -1.
struct CurveNormalizer {
  double median = 0, spread = 1;
  static CurveNormalizer Of(const std::vector<double>& curve);
};

struct CoarseScan {
  std::vector<int64_t> offsets_ns;
  std::vector<double> first, second;  // the measures' curves; `second` empty without one
  CurveNormalizer first_scale, second_scale;
  bool has_second = false;
  std::vector<double> combined;  // the normalized sum
  int64_t separation_ns = 0;     // basins at least this far apart

  // The combined score of one candidate's costs (c2 unused without a second measure).
  double Combine(double c1, double c2) const;
  // Scored on the objectives' coarse measures as the grid was.
  double Score(const CalibrationObjectives& objectives, const MotionParameters& p) const;
  // Whether the log covers the exposure somewhere on the grid.
  bool Covered() const;
  // A curve's local minima, best first, at least separation_ns apart (grid indices).
  std::vector<std::size_t> Basins(const std::vector<double>& curve) const;
};

CoarseScan ScanCoarse(const CalibrationObjectives& objectives, const SearchSpace& space,
                      int64_t exposure_duration_ns);

// Where the refinement starts (grid indices), and the coarse confidence: 1 when the runner-up
// basin is as bad as the typical offset, 0 when it ties.
struct CoarseStarts {
  std::vector<std::size_t> starts;
  double margin_runner_up = 0;  // runner-up basin minus the best (combined units)
  double confidence = 0;
};
CoarseStarts ChooseCoarseStarts(const CoarseScan& scan, const CoarseScanOptions& options);

// The same grid scanned at another bias (the log's own, calib/log_bias.h): its best `count`
// basins.
std::vector<std::size_t> BasinsAtBias(const CoarseScan& scan,
                                      const CalibrationObjectives& objectives,
                                      const SearchSpace& space, const Eigen::Vector3d& bias_rad_s,
                                      int count);

}  // namespace unshake
