// The online calibration's refinement: from one coarse basin, Nelder–Mead over the asked
// parameters jointly (offset, bias, readout) on the fine measure plus the bias prior, the offset
// kept within its basin and every parameter within the search space's bounds.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "unshake/calib/calibration_objectives.h"
#include "unshake/calib/search_space.h"

namespace unshake {

struct BasinRefinementOptions {
  int evaluations_per_start = 33;  // the first simplex's calls; a second, smaller one gets half
  double second_simplex_scale = 0.3;

  void Validate() const;
};

struct RefinementStart {
  int64_t offset_ns = 0;  // the coarse basin's offset (the given one where it is not fitted)
  Eigen::Vector3d bias_centre_rad_s = Eigen::Vector3d::Zero();  // where the bias starts
  bool free_bias = false;  // false: the bias stays at the centre (the log's, when trusted)
};

struct RefinedBasin {
  MotionParameters parameters;
  double cost = 0;  // the fine measure plus the bias prior
};

// `separation_ns`: how far the offset may leave the start (the coarse basins' separation).
RefinedBasin RefineBasin(const CountedObjective& fine, const SearchSpace& space,
                         const RefinementStart& start, int64_t separation_ns,
                         const BasinRefinementOptions& options);

}  // namespace unshake
