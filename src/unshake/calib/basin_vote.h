// The online calibration's basin vote: the refined basins and the given values are scored by
// three measures at the fine scale (the spectral likelihood, the sparsity and the
// autocorrelation of the deconvolved patches) and each measure votes for its best candidate;
// they fail on different photos (docs/calibration.md), so two of three agreeing is much safer
// than any one of them.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "unshake/calib/calibration_objectives.h"

namespace unshake {

// One candidate: where a refinement ended (or the given values) and how each measure saw it.
struct CalibrationCandidate {
  double offset_s = 0;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  bool from_log_bias = false;  // refined around the log's own bias
  double fine_cost = 0;        // the refinement's measure at the fine scale
  double coarse_score = 0;     // the coarse combined score
  std::vector<double> checks;  // sparsity, autocorrelation (fine scale)[, extra_measure]
  std::vector<std::vector<double>> patch_costs;  // spectral, sparsity, autocorrelation
};

struct BasinVoteOptions {
  // Refined candidates whose offsets end within this of each other are one basin in the vote.
  int64_t basin_merge_ns = 2'000'000;
  // An optional fourth opinion (e.g. a light-streak cue): lower is better, +infinity = no
  // opinion. It votes for its best candidate like the three built-in measures, and the
  // confidence becomes the share of four.
  std::function<double(const MotionParameters&)> extra_measure;

  void Validate() const;
};

// The measures a candidate is scored by.
struct VoteMeasures {
  const CountedObjective* fine = nullptr;
  const CountedObjective* check = nullptr;  // the sparsity
  const CountedObjective* autocorrelation = nullptr;
  std::function<double(const MotionParameters&)> coarse_score;
  std::function<double(const MotionParameters&)> extra;  // empty: none
};

// `fine_cost`: the refinement's value at `p`; nullopt: the mean of the fine patch costs.
CalibrationCandidate ScoreCandidate(const VoteMeasures& measures, const MotionParameters& p,
                                    std::optional<double> fine_cost, bool from_log_bias);

struct BasinVote {
  std::size_t chosen = 0;
  bool given_chosen = false;  // the last candidate is the given values
  double confidence = 0;      // the share of the measures that voted for the chosen basin
  // The chosen candidate's sparsity margin over the runner-up (0 without one).
  double margin_runner_up = 0;
};

// `candidates`: the refined ones, then the given values last. Candidates that ended in the same
// basin (offsets within basin_merge_ns; the given values stand alone) pool their votes. Basins
// tied on votes: the best spectral cost in each. Within the basin: the most votes, then the log's
// bias (an independent measurement the photo agrees with), then the spectral cost.
BasinVote VoteOnBasins(const std::vector<CalibrationCandidate>& candidates, int measures,
                       const BasinVoteOptions& options);

// Per measure (spectral, sparsity, autocorrelation): the share of patches whose own best
// candidate is `chosen`, and the share on which it beats the given values (the last).
void PatchAgreement(const std::vector<CalibrationCandidate>& candidates, std::size_t chosen,
                    std::vector<double>* agreement, std::vector<double>* beats_given);

}  // namespace unshake
