#include "unshake/calib/online_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "unshake/calib/light_streak_objective.h"
#include "unshake/calib/log_bias.h"
#include "unshake/util/errors.h"

namespace unshake {

void OnlineCalibrationOptions::Validate() const {
  search.Validate();
  objectives.Validate();
  coarse.Validate();
  log_bias.Validate();
  refinement.Validate();
  vote.Validate();
  valley.Validate();
  polish.Validate();
  reblur.Validate();
  gates.Validate();
  uncertainty.Validate();
}

std::string OnlineCalibrationSummary::BriefReport() const {
  std::ostringstream s;
  s << "online calibration: " << decision << ", " << evaluations << " evaluations on " << patches
    << " patches, cost " << cost_given << " -> " << cost_best << ", margin over runner-up "
    << margin_runner_up;
  if (log_bias_searched) {
    s << ", log bias [" << log_bias.x() << " " << log_bias.y() << " " << log_bias.z() << "] "
      << (log_bias_chosen ? "chosen" : "searched");
  }
  s << ", valley walk " << valley_shift_ms << " ms, reblur fit " << reblur_cost_change;
  if (uncertainty.measured) {
    s << ", offset uncertainty " << uncertainty.time_offset_ms << " ms"
      << (uncertainty.time_offset_bounded ? "" : " (unbounded)") << ", offset "
      << parameters.time_offset.why << ", bias " << parameters.gyro_bias.why;
  }
  s << ", " << seconds << " s";
  return s.str();
}

std::vector<Eigen::Matrix3d> SignedAxisPermutations() {
  std::vector<Eigen::Matrix3d> out;
  int perm[3] = {0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) m(r, perm[r]) = (signs >> r) & 1 ? -1 : 1;
      if (m.determinant() > 0) out.push_back(m);
    }
  } while (std::next_permutation(perm, perm + 3));
  return out;
}

namespace {

// One calibration run: the photo and log, the options, the search space and what was found so
// far; each step below reads and extends it.
struct Run {
  Run(const cv::Mat& blurred, const ImuLog& log, const Camera& camera, const Exposure& exposure,
      const Eigen::Vector3d& gyro_bias_rad_s, const OnlineCalibrationOptions& options)
      : blurred(blurred),
        log(log),
        camera(camera),
        exposure(exposure),
        options(options),
        space(MakeSearchSpace(camera, exposure, gyro_bias_rad_s, options.targets, options.search)) {
    result.camera = camera;
    result.exposure = exposure;
    result.gyro_bias_rad_s = gyro_bias_rad_s;
    result.estimated_time_offset_ns = camera.time_offset_ns;
    result.estimated_gyro_bias_rad_s = gyro_bias_rad_s;
    result.estimated_readout_ns = exposure.readout_ns;
  }

  const cv::Mat& blurred;
  const ImuLog& log;
  const Camera& camera;
  const Exposure& exposure;
  const OnlineCalibrationOptions& options;
  SearchSpace space;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  OnlineCalibrationResult result;
  int other_evaluations = 0;  // those outside the objectives (light streaks, reblur fit)
  const CalibrationObjectives* objectives = nullptr;

  OnlineCalibrationSummary& summary() { return result.summary; }

  OnlineCalibrationResult Finish(CalibrationDecision decision) {
    OnlineCalibrationSummary& s = result.summary;
    s.outcome = decision;
    s.decision = DecisionMessage(decision);
    s.evaluations = other_evaluations + (objectives ? objectives->evaluations() : 0);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.applied = IsApplied(decision);
    return result;
  }
};

// Where confident light streaks exist they are the direct cue (Hu et al. use them first): on
// simulated night photos the blur measures' vote picked wrong basins that the streaks' offset
// curve (one basin, its minimum within 1 ms) does not have. The bias stays as given: the streaks
// barely see it. nullopt: no confident streaks (or no offset to calibrate).
std::optional<OnlineCalibrationResult> CalibrateOnStreaks(Run& run) {
  const OnlineCalibrationOptions& options = run.options;
  if (options.gates.min_streak_confidence > 1 || options.vote.extra_measure) return std::nullopt;
  const LightStreakObjective streaks(run.blurred, run.log, run.camera, run.exposure);
  run.summary().light_streaks = static_cast<int>(streaks.streaks().size());
  run.summary().streak_confidence = streaks.confidence();
  if (streaks.confidence() < options.gates.min_streak_confidence || !run.space.fit_offset)
    return std::nullopt;
  const MotionParameters best =
      FitOffsetOnStreaks(streaks, run.space.given, run.space.offset_range_ns, run.space.step_ns,
                         &run.other_evaluations);
  run.result.estimated_time_offset_ns = best.time_offset_ns;
  ++run.other_evaluations;
  if (!std::isfinite(streaks.Cost(best))) return run.Finish(CalibrationDecision::kNoStreakFit);
  run.result.confidence = streaks.confidence();
  run.result.camera.time_offset_ns = best.time_offset_ns;
  return run.Finish(CalibrationDecision::kAppliedLightStreaks);
}

// The refinement from each coarse start (those at the log's bias last), then the given values
// as they are: the candidates of the vote, with the parameters each stands for.
void RefineCandidates(Run& run, const CoarseScan& scan, const std::vector<std::size_t>& starts,
                      std::size_t given_starts, const LogBias& log_bias,
                      std::vector<CalibrationCandidate>* candidates,
                      std::vector<MotionParameters>* parameters) {
  const SearchSpace& space = run.space;
  const CalibrationObjectives& objectives = *run.objectives;
  VoteMeasures measures{&objectives.fine(), &objectives.check(), &objectives.autocorrelation(),
                        [&](const MotionParameters& p) { return scan.Score(objectives, p); },
                        run.options.vote.extra_measure};
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const bool from_log_bias = k >= given_starts;
    RefinementStart start;
    start.offset_ns = space.fit_offset ? scan.offsets_ns[starts[k]] : space.given.time_offset_ns;
    start.bias_centre_rad_s = from_log_bias ? log_bias.bias_rad_s : space.given.gyro_bias_rad_s;
    start.free_bias = space.fit_bias && !(from_log_bias && run.options.log_bias.fixed);
    const RefinedBasin refined =
        RefineBasin(objectives.fine(), space, start, scan.separation_ns, run.options.refinement);
    candidates->push_back(
        ScoreCandidate(measures, refined.parameters, refined.cost, from_log_bias));
    parameters->push_back(refined.parameters);
  }
  candidates->push_back(ScoreCandidate(measures, space.given, std::nullopt, false));
  parameters->push_back(space.given);
}

// After the vote, from the chosen point: the valley walk, or at a trusted log bias the offset
// scan; then the bias polish.
MotionParameters ImproveChosen(Run& run, CalibrationObjectives& objectives,
                               const MotionParameters& chosen, bool given_chosen,
                               const Eigen::Vector3d& bias_centre, bool bias_settled) {
  const OnlineCalibrationOptions& options = run.options;
  const SearchSpace& space = run.space;
  MotionParameters best = chosen;
  if (options.valley.enabled && !given_chosen && !bias_settled && space.fit_offset &&
      space.fit_bias) {
    const CalibrationValleyResult walk = WalkCalibrationValley(
        objectives.fine(), objectives.SparsityOn(options.valley.judge_patches),
        objectives.autocorrelation(), space, bias_centre, run.log, run.exposure, best,
        options.valley);
    run.summary().valley_profile = walk.profile;
    run.summary().valley_shift_ms = walk.shift_ms;
    best = walk.parameters;
  }
  if (bias_settled && space.fit_offset && options.log_bias.scan_reach_ns > 0) {
    best = ScanOffsetAtSettledBias(objectives.SparsityOn(options.valley.judge_patches), space, best,
                                   options.log_bias);
  }
  if (options.polish.evaluations > 0 && !given_chosen && !bias_settled && space.fit_bias) {
    best = PolishBias(objectives.SparsityOn(options.polish.patches), objectives.autocorrelation(),
                      space, bias_centre, best, options.polish);
  }
  return best;
}

// The estimate's uncertainty, then the apply rule's decision per parameter: the kernel change
// of applying the whole estimate (the offset's; a kept offset keeps the bias) and of its bias
// alone.
void JudgeEstimate(Run& run, const MotionParameters& best) {
  const SearchSpace& space = run.space;
  OnlineCalibrationSummary& summary = run.summary();
  summary.uncertainty = MeasureUncertainty(
      run.objectives->fine(), space, run.log, run.camera, run.exposure, best,
      ValleyBiasPerMs(run.log, run.exposure, best.time_offset_ns), run.options.uncertainty);
  run.result.confidence = summary.uncertainty.confidence;
  CalibrationUncertainty& u = summary.uncertainty;
  u.estimate_change_px = KernelChangePx(run.log, run.camera, run.exposure, best, space.given);
  MotionParameters given_bias = best;
  given_bias.gyro_bias_rad_s = space.given.gyro_bias_rad_s;
  u.bias_change_px = KernelChangePx(run.log, run.camera, run.exposure, best, given_bias);
  summary.parameters = DecideParameters(space, best, u, run.options.uncertainty);
}

// A gate that keeps the given values keeps every parameter, for its own reason.
OnlineCalibrationResult KeepGiven(Run& run, CalibrationDecision gate) {
  ParameterDecisions& d = run.summary().parameters;
  for (ParameterDecision* p : {&d.time_offset, &d.gyro_bias})
    if (p->applied) *p = {false, DecisionMessage(gate)};
  if (gate == CalibrationDecision::kLowDetail) run.result.confidence = 0;
  return run.Finish(gate);
}

// The reblur fit (only for an offset that is applied: it costs about as much as all the steps
// before it), then the estimate replaces the given values.
OnlineCalibrationResult Apply(Run& run, MotionParameters best, bool offset_applied) {
  if (run.options.reblur_fit && offset_applied) {
    const ReblurFitResult fit =
        FitByReblur(run.blurred, run.log, run.camera, run.exposure, best, run.options.reblur);
    run.other_evaluations += fit.evaluations;
    run.summary().reblur_cost_change = fit.cost_end / fit.cost_start - 1;
    if (fit.cost_end < fit.cost_start) {
      best = fit.parameters;
      run.result.estimated_time_offset_ns = best.time_offset_ns;
      run.result.estimated_gyro_bias_rad_s = best.gyro_bias_rad_s;
    }
  }
  run.result.camera.time_offset_ns = best.time_offset_ns;
  run.result.gyro_bias_rad_s = best.gyro_bias_rad_s;
  run.result.exposure.readout_ns = best.readout_ns;
  run.result.camera.readout_ns = best.readout_ns;
  return run.Finish(CalibrationDecision::kApplied);
}

// The photo's measures and the gates that need no search.
void DescribePhoto(Run& run, const CalibrationObjectives& objectives, double blur_px) {
  OnlineCalibrationSummary& summary = run.summary();
  summary.patches = objectives.fine().objective().patches();
  summary.coarse_scale = objectives.coarse().objective().scale();
  summary.fine_scale = objectives.fine().objective().scale();
  summary.coarse_patch_px = objectives.coarse().objective().patch_px();
  summary.fine_patch_px = objectives.fine().objective().patch_px();
  summary.texture = objectives.fine().objective().texture();
  summary.blur_px = blur_px;
}

}  // namespace

OnlineCalibrationResult CalibrateOnline(const cv::Mat& blurred, const ImuLog& log,
                                        const Camera& camera, const Exposure& exposure,
                                        const Eigen::Vector3d& gyro_bias_rad_s,
                                        const OnlineCalibrationOptions& options) {
  options.Validate();
  camera.Validate();
  exposure.Validate();
  Run run(blurred, log, camera, exposure, gyro_bias_rad_s, options);
  OnlineCalibrationResult& result = run.result;
  OnlineCalibrationSummary& summary = result.summary;
  if (!options.targets.any()) return run.Finish(CalibrationDecision::kNothingToCalibrate);

  const SearchSpace& space = run.space;
  const double blur_px = LargestBlurPx(log, camera, exposure, space);
  CalibrationObjectives objectives(blurred, log, camera, exposure, blur_px, options.objectives);
  run.objectives = &objectives;
  DescribePhoto(run, objectives, blur_px);
  if (std::optional<OnlineCalibrationResult> streaks = CalibrateOnStreaks(run)) return *streaks;
  if (const auto gate = GatePhoto(summary.texture, blur_px, options.gates))
    return run.Finish(*gate);

  const LogBias log_bias = EstimateLogBias(log, options.log_bias.min_span_ns);
  summary.log_bias_searched = SearchFromLogBias(log_bias, space, options.log_bias);
  summary.log_bias = log_bias.bias_rad_s;
  const CoarseScan scan = ScanCoarse(objectives, space, exposure.duration_ns);
  for (std::size_t i = 0; i < scan.offsets_ns.size(); ++i)
    summary.coarse_curve.emplace_back(scan.offsets_ns[i] * 1e-9, scan.combined[i]);
  if (!scan.Covered()) return run.Finish(CalibrationDecision::kLogDoesNotCover);
  CoarseStarts coarse = ChooseCoarseStarts(scan, options.coarse);
  summary.margin_runner_up = coarse.margin_runner_up;
  summary.vote_share = coarse.confidence;
  const std::size_t given_starts = coarse.starts.size();
  if (summary.log_bias_searched) {
    for (std::size_t s :
         BasinsAtBias(scan, objectives, space, log_bias.bias_rad_s, options.coarse.starts))
      coarse.starts.push_back(s);
  }

  objectives.BuildVoters();
  std::vector<MotionParameters> refined;
  RefineCandidates(run, scan, coarse.starts, given_starts, log_bias, &summary.candidates, &refined);
  const int measures = options.vote.extra_measure ? 4 : 3;
  const BasinVote vote = VoteOnBasins(summary.candidates, measures, options.vote);
  const CalibrationCandidate& chosen = summary.candidates[vote.chosen];
  summary.log_bias_chosen = chosen.from_log_bias;
  summary.cost_best = chosen.fine_cost;
  summary.cost_given = summary.candidates.back().fine_cost;
  summary.margin_given = summary.cost_given - summary.cost_best;
  if (!std::isfinite(summary.cost_best)) return run.Finish(CalibrationDecision::kNoCandidate);
  summary.vote_share = vote.confidence;
  summary.detail = objectives.fine().Detail(refined[vote.chosen]);
  PatchAgreement(summary.candidates, vote.chosen, &summary.patch_agreement,
                 &summary.patch_beats_given);
  summary.margin_runner_up = vote.margin_runner_up;

  // The walk and the polish keep the chosen search's prior; a trusted log bias stays as it is.
  const Eigen::Vector3d bias_centre =
      summary.log_bias_chosen ? log_bias.bias_rad_s : space.given.gyro_bias_rad_s;
  const bool bias_settled = summary.log_bias_chosen && options.log_bias.fixed;
  const MotionParameters best = ImproveChosen(run, objectives, refined[vote.chosen],
                                              vote.given_chosen, bias_centre, bias_settled);
  result.estimated_time_offset_ns = best.time_offset_ns;
  result.estimated_gyro_bias_rad_s = best.gyro_bias_rad_s;
  result.estimated_readout_ns = best.readout_ns;
  JudgeEstimate(run, best);
  if (const auto gate =
          GateEstimate(vote.given_chosen, summary.detail, summary.vote_share, options.gates))
    return KeepGiven(run, *gate);
  if (!options.uncertainty.apply_rule) return Apply(run, best, space.fit_offset);
  if (!summary.parameters.any_applied()) return run.Finish(CalibrationDecision::kUndetermined);
  return Apply(run, ApplyDecisions(space, best, summary.parameters),
               summary.parameters.time_offset.applied);
}

}  // namespace unshake
