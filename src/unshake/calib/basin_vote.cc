#include "unshake/calib/basin_vote.h"

#include <cmath>
#include <limits>
#include <tuple>

#include "unshake/util/errors.h"

namespace unshake {

void BasinVoteOptions::Validate() const {
  Require(basin_merge_ns >= 0, "basin_merge_ns must not be negative");
}

namespace {

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? std::numeric_limits<double>::infinity() : sum / v.size();
}

// Candidate i's score on measure m (0 spectral, then the checks); +infinity where not finite.
double ScoreOf(const std::vector<CalibrationCandidate>& candidates, std::size_t i, int m) {
  const CalibrationCandidate& c = candidates[i];
  const double v = m == 0 ? c.fine_cost : c.checks[m - 1];
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}

}  // namespace

CalibrationCandidate ScoreCandidate(const VoteMeasures& measures, const MotionParameters& p,
                                    std::optional<double> fine_cost, bool from_log_bias) {
  CalibrationCandidate c;
  c.offset_s = p.time_offset_ns * 1e-9;
  c.bias = p.gyro_bias_rad_s;
  c.from_log_bias = from_log_bias;
  c.patch_costs = {measures.fine->PatchCosts(p), measures.check->PatchCosts(p),
                   measures.autocorrelation->PatchCosts(p)};
  c.fine_cost = fine_cost ? *fine_cost : Mean(c.patch_costs[0]);
  c.coarse_score = measures.coarse_score(p);
  c.checks = {Mean(c.patch_costs[1]), Mean(c.patch_costs[2])};
  if (measures.extra) c.checks.push_back(measures.extra(p));
  return c;
}

BasinVote VoteOnBasins(const std::vector<CalibrationCandidate>& candidates, int measures,
                       const BasinVoteOptions& options) {
  const std::size_t count = candidates.size();
  std::vector<int> votes(count, 0);
  for (int m = 0; m < measures; ++m) {
    std::size_t first = 0;
    for (std::size_t i = 1; i < count; ++i)
      if (ScoreOf(candidates, i, m) < ScoreOf(candidates, first, m)) first = i;
    if (std::isfinite(ScoreOf(candidates, first, m))) ++votes[first];
  }
  const double merge_ms = options.basin_merge_ns / 1e6;
  std::vector<int> basin_votes(votes);
  std::vector<double> basin_spectral(count);
  for (std::size_t i = 0; i < count; ++i) basin_spectral[i] = ScoreOf(candidates, i, 0);
  for (std::size_t i = 0; i + 1 < count; ++i) {
    for (std::size_t j = 0; j + 1 < count; ++j) {
      const double apart_ms = std::fabs(candidates[i].offset_s - candidates[j].offset_s) * 1e3;
      if (j == i || apart_ms > merge_ms) continue;
      basin_votes[i] += votes[j];
      basin_spectral[i] = std::min(basin_spectral[i], ScoreOf(candidates, j, 0));
    }
  }
  const auto key = [&](std::size_t k) {
    return std::make_tuple(-basin_votes[k], basin_spectral[k], -votes[k],
                           !candidates[k].from_log_bias, ScoreOf(candidates, k, 0));
  };
  BasinVote vote;
  for (std::size_t i = 1; i < count; ++i)
    if (key(i) < key(vote.chosen)) vote.chosen = i;
  vote.given_chosen = vote.chosen + 1 == count;
  vote.confidence = std::min(1.0, basin_votes[vote.chosen] / static_cast<double>(measures));
  double runner = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < count; ++i)
    if (i != vote.chosen) runner = std::min(runner, ScoreOf(candidates, i, 1));
  vote.margin_runner_up = std::isfinite(runner) ? runner - ScoreOf(candidates, vote.chosen, 1) : 0;
  return vote;
}

void PatchAgreement(const std::vector<CalibrationCandidate>& candidates, std::size_t chosen,
                    std::vector<double>* agreement, std::vector<double>* beats_given) {
  const std::size_t count = candidates.size();
  for (int m = 0; m < 3; ++m) {
    const std::size_t patches = candidates[chosen].patch_costs[m].size();
    int best_here = 0, beats = 0;
    for (std::size_t i = 0; i < patches; ++i) {
      std::size_t first = 0;
      for (std::size_t k = 1; k < count; ++k)
        if (candidates[k].patch_costs[m][i] < candidates[first].patch_costs[m][i]) first = k;
      best_here += first == chosen;
      beats += candidates[chosen].patch_costs[m][i] < candidates.back().patch_costs[m][i];
    }
    agreement->push_back(patches ? static_cast<double>(best_here) / patches : 0.0);
    beats_given->push_back(patches ? static_cast<double>(beats) / patches : 0.0);
  }
}

}  // namespace unshake
