#include "unshake/calib/online_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>

#include "unshake/calib/light_streak_objective.h"
#include "unshake/calib/log_bias.h"
#include "unshake/calib/nelder_mead.h"
#include "unshake/calib/reblur_fit.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/util/errors.h"

namespace unshake {

CalibrationTargets CalibrationTargets::Parse(const std::string& list) {
  CalibrationTargets t;
  if (list.empty()) return t;
  t.time_offset = t.gyro_bias = t.readout = t.rotation_centre = false;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "time-offset")
      t.time_offset = true;
    else if (item == "gyro-bias")
      t.gyro_bias = true;
    else if (item == "readout")
      t.readout = true;
    else if (item == "rotation-centre" || item == "rotation-center")
      t.rotation_centre = true;
    else if (!item.empty()) {
      throw std::invalid_argument("--calibrate: unknown parameter '" + item +
                                  "' (expected time-offset, gyro-bias, readout, rotation-centre)");
    }
  }
  return t;
}

std::string CalibrationTargets::ToString() const {
  std::string s;
  auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ",";
    s += name;
  };
  add(time_offset, "time-offset");
  add(gyro_bias, "gyro-bias");
  add(readout, "readout");
  add(rotation_centre, "rotation-centre");
  return s;
}

void OnlineCalibrationOptions::Validate() const {
  Require(offset_range_ns >= 0, "offset_range_ns must not be negative");
  Require(coarse_step_ns >= 0, "coarse_step_ns must not be negative");
  Require(coarse_long_side_px >= 64 && fine_long_side_px >= 64,
          "calibration working sizes must be at least 64 px");
  Require(patches >= 1, "patches must be at least 1");
  Require(refine_starts >= 1, "refine_starts must be at least 1");
  Require(max_refine_evaluations >= 1, "max_refine_evaluations must be at least 1");
  Require(max_bias_rad_s > 0, "max_bias_rad_s must be positive");
  Require(bias_prior >= 0, "bias_prior must not be negative");
  Require(max_readout_change >= 0, "max_readout_change must not be negative");
  Require(min_confidence >= 0 && min_confidence <= 1, "min_confidence must be in [0, 1]");
  Require(min_texture >= 0, "min_texture must not be negative");
  Require(min_detail >= 0, "min_detail must not be negative");
  Require(min_streak_confidence >= 0, "min_streak_confidence must not be negative");
  Require(log_bias_min_span_s >= 0 && log_bias_min_drift_px >= 0,
          "the log bias's minimum span and drift must not be negative");
  Require(basin_merge_ms >= 0, "basin_merge_ms must not be negative");
  Require(log_bias_scan_ms >= 0 && log_bias_scan_step_ms > 0,
          "the log bias's offset scan needs a non-negative reach and a positive step");
  Require(valley_judge_patches >= 1, "valley_judge_patches must be at least 1");
  valley.Validate();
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
  s << ", valley walk " << valley_shift_ms << " ms, reblur fit " << reblur_cost_change << ", "
    << seconds << " s";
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

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? std::numeric_limits<double>::infinity() : sum / v.size();
}

// The least-squares slope of the raw gyro over [begin, end] (IMU time), rad/s².
Eigen::Vector3d MeanAngularAcceleration(const ImuLog& log, int64_t begin_ns, int64_t end_ns) {
  const SensorSeries& g = log.gyro_rad_s();
  double st = 0, stt = 0;
  Eigen::Vector3d sw = Eigen::Vector3d::Zero(), stw = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.t_ns[i] < begin_ns || g.t_ns[i] > end_ns) continue;
    const double t = (g.t_ns[i] - begin_ns) * 1e-9;
    st += t;
    stt += t * t;
    sw += g.values[i];
    stw += t * g.values[i];
    ++count;
  }
  const double denominator = count * stt - st * st;
  if (count < 3 || denominator <= 0) return Eigen::Vector3d::Zero();
  return (count * stw - st * sw) / denominator;
}

// The largest blur (px at full resolution) over the frame for these parameters, or 0.
double BlurExtentPx(const ImuLog& log, const Camera& camera, const Exposure& exposure,
                    const MotionParameters& p) {
  GyroIntegrationOptions gyro;
  gyro.cam_from_imu = p.cam_from_imu;
  gyro.time_offset_ns = p.time_offset_ns;
  gyro.gyro_bias_rad_s = p.gyro_bias_rad_s;
  try {
    const CameraMotion motion =
        CameraMotion::FromGyro(log, exposure.start_ns, exposure.end_ns(), gyro);
    double extent = 0;
    for (double fy : {0.1, 0.5, 0.9}) {
      for (double fx : {0.1, 0.5, 0.9}) {
        const Eigen::Vector2d q(fx * (camera.width - 1), fy * (camera.height - 1));
        extent = std::max(extent, PixelTrajectory(motion, camera, exposure, q, 32).SpanPx());
      }
    }
    return extent;
  } catch (const std::invalid_argument&) {
    return 0;
  }
}

}  // namespace

OnlineCalibrationResult CalibrateOnline(const cv::Mat& blurred, const ImuLog& log,
                                        const Camera& camera, const Exposure& exposure,
                                        const Eigen::Vector3d& gyro_bias_rad_s,
                                        const OnlineCalibrationOptions& options) {
  options.Validate();
  camera.Validate();
  exposure.Validate();
  const auto started = std::chrono::steady_clock::now();
  OnlineCalibrationResult result;
  result.camera = camera;
  result.exposure = exposure;
  result.gyro_bias_rad_s = gyro_bias_rad_s;
  result.estimated_time_offset_ns = camera.time_offset_ns;
  result.estimated_gyro_bias_rad_s = gyro_bias_rad_s;
  result.estimated_readout_ns = exposure.readout_ns;
  OnlineCalibrationSummary& summary = result.summary;
  auto finish = [&](const std::string& decision) {
    summary.decision = decision;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };
  if (!options.targets.any()) return finish("nothing to calibrate");

  MotionParameters given;
  given.time_offset_ns = camera.time_offset_ns;
  given.gyro_bias_rad_s = gyro_bias_rad_s;
  given.readout_ns = exposure.readout_ns;
  given.cam_from_imu = camera.cam_from_imu;

  // Offsets to try, and the blur they imply (for patch sizes and working scales).
  const int64_t step = options.coarse_step_ns > 0
                           ? options.coarse_step_ns
                           : std::clamp<int64_t>(exposure.duration_ns / 8, 1'000'000, 4'000'000);
  const int64_t range = options.targets.time_offset ? options.offset_range_ns : 0;
  double blur_px = 0;
  for (int64_t d = -range; d <= range; d += std::max<int64_t>(step, 10'000'000)) {
    MotionParameters p = given;
    p.time_offset_ns += d;
    blur_px = std::max(blur_px, BlurExtentPx(log, camera, exposure, p));
  }
  blur_px = std::max(blur_px, BlurExtentPx(log, camera, exposure, given));
  const int long_side = std::max(camera.width, camera.height);
  // Enough resolution that the blur stays visible at the coarse scale.
  const int coarse_side = std::min(
      long_side,
      std::max(options.coarse_long_side_px,
               static_cast<int>(long_side * std::min(1.0, 10.0 / std::max(1.0, blur_px)))));
  const int fine_side = std::min(long_side, std::max(options.fine_long_side_px, coarse_side));

  BlurObjectiveOptions objective_options;
  objective_options.measure = options.measure;
  objective_options.patches = options.patches;
  objective_options.spectrum_bands = options.spectrum_bands;
  objective_options.min_patch_px = options.min_patch_px;
  objective_options.expected_blur_px = blur_px;
  objective_options.max_long_side_px = coarse_side;
  const BlurObjective coarse(blurred, log, camera, exposure, objective_options);
  // The second opinion for choosing the basin (see docs/calibration.md): phase-aware.
  std::unique_ptr<BlurObjective> second;
  if (options.hybrid_basins && options.measure != BlurMeasure::kDeconvSparsity) {
    BlurObjectiveOptions o = objective_options;
    o.measure = BlurMeasure::kDeconvSparsity;
    second = std::make_unique<BlurObjective>(blurred, log, camera, exposure, o);
  }
  objective_options.max_long_side_px = fine_side;
  std::unique_ptr<BlurObjective> fine_storage;
  if (fine_side != coarse_side) {
    fine_storage =
        std::make_unique<BlurObjective>(blurred, log, camera, exposure, objective_options);
  }
  const BlurObjective& fine = fine_storage ? *fine_storage : coarse;
  summary.patches = fine.patches();
  summary.coarse_scale = coarse.scale();
  summary.fine_scale = fine.scale();
  summary.coarse_patch_px = coarse.patch_px();
  summary.fine_patch_px = fine.patch_px();
  summary.texture = fine.texture();
  summary.blur_px = blur_px;
  // Light streaks: point lights drawn by the motion, where the photo has them.
  std::unique_ptr<LightStreakObjective> streaks;
  if (options.min_streak_confidence <= 1 && !options.extra_measure) {
    streaks = std::make_unique<LightStreakObjective>(blurred, log, camera, exposure);
    summary.light_streaks = static_cast<int>(streaks->streaks().size());
    summary.streak_confidence = streaks->confidence();
    if (streaks->confidence() < options.min_streak_confidence) streaks.reset();
  }
  // Where confident streaks exist they are the direct cue (Hu et al. use them first): on
  // simulated night photos the blur measures' vote picked wrong basins that the streaks'
  // offset curve (one basin, its minimum within 1 ms) does not have. The bias stays as given:
  // the streaks barely see it.
  if (streaks && options.targets.time_offset) {
    const MotionParameters best =
        FitOffsetOnStreaks(*streaks, given, range, step, &summary.evaluations);
    result.estimated_time_offset_ns = best.time_offset_ns;
    if (!std::isfinite(streaks->Cost(best))) return finish("kept the given values: no streak fit");
    result.confidence = streaks->confidence();
    result.applied = true;
    result.camera.time_offset_ns = best.time_offset_ns;
    return finish("applied: light streaks");
  }
  const std::function<double(const MotionParameters&)>& extra_measure = options.extra_measure;
  if (fine.texture() < options.min_texture)
    return finish("kept the given values: textureless photo");
  if (blur_px < 1.5) return finish("kept the given values: the gyro shows almost no motion");

  const double exposure_s = (exposure.duration_ns + exposure.readout_ns) * 1e-9;
  const double corner_px = 0.5 * std::hypot(camera.width, camera.height);
  // The kernel drift (px at the frame corner, over the exposure) of a bias change: what the image
  // can see of it.
  auto drift_px = [&](const Eigen::Vector3d& db) {
    return exposure_s *
           (std::hypot(camera.fx * db.y(), camera.fy * db.x()) + std::fabs(db.z()) * corner_px);
  };
  // The bias prior is centred on the given bias, or on the log's own (below) for the searches
  // that start there.
  Eigen::Vector3d bias_centre = given.gyro_bias_rad_s;
  auto bias_drift_px = [&](const MotionParameters& p) {
    return drift_px(p.gyro_bias_rad_s - bias_centre);
  };
  auto bias_prior_cost = [&](const MotionParameters& p) {
    const double drift = bias_drift_px(p);
    return options.bias_prior * drift * drift;
  };
  // The bias the log suggests by its long-run mean (calib/log_bias.h): searched as well where it
  // moves the kernels visibly and lies within the bias bound.
  const LogBias log_bias = EstimateLogBias(log, options.log_bias_min_span_s);
  const Eigen::Vector3d log_bias_change = log_bias.bias_rad_s - given.gyro_bias_rad_s;
  summary.log_bias_searched = options.log_bias_search && options.targets.gyro_bias &&
                              log_bias.usable &&
                              drift_px(log_bias_change) >= options.log_bias_min_drift_px &&
                              log_bias_change.cwiseAbs().maxCoeff() <= options.max_bias_rad_s;
  summary.log_bias = log_bias.bias_rad_s;

  // Coarse: the offset alone on a grid.
  std::vector<int64_t> offsets;
  std::vector<double> first_costs, second_costs;
  const int64_t lo = std::max(given.time_offset_ns - range, coarse.MinOffsetNs());
  const int64_t hi = std::min(given.time_offset_ns + range, coarse.MaxOffsetNs());
  for (int64_t d = lo; d <= hi; d += step) {
    MotionParameters p = given;
    p.time_offset_ns = d;
    offsets.push_back(d);
    first_costs.push_back(coarse.Cost(p));
    if (second) second_costs.push_back(second->Cost(p));
    ++summary.evaluations;
  }
  // Each curve normalized by its own spread: median -> 0, minimum -> -1; then summed.
  struct Normalizer {
    double median = 0, spread = 1;
  };
  auto normalizer = [](const std::vector<double>& c) {
    std::vector<double> finite;
    for (double v : c)
      if (std::isfinite(v)) finite.push_back(v);
    Normalizer n;
    if (finite.empty()) return n;
    std::sort(finite.begin(), finite.end());
    n.median = finite[finite.size() / 2];
    n.spread = std::max(1e-12, n.median - finite.front());
    return n;
  };
  const Normalizer n1 = normalizer(first_costs), n2 = normalizer(second_costs);
  auto combined = [&](double c1, double c2) {
    double v = (c1 - n1.median) / n1.spread;
    if (second) v += (c2 - n2.median) / n2.spread;
    return v;
  };
  std::vector<double> costs(offsets.size());
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    costs[i] = combined(first_costs[i], second ? second_costs[i] : 0.0);
    summary.coarse_curve.emplace_back(offsets[i] * 1e-9, costs[i]);
  }
  if (offsets.empty() || !std::isfinite(*std::min_element(costs.begin(), costs.end()))) {
    return finish(
        "kept the given values: the log does not cover the exposure around the given offset");
  }
  // Local minima of a curve, best first, at least `separation` apart.
  const int64_t separation = std::max<int64_t>(3 * step, exposure.duration_ns / 2);
  auto basins = [&](const std::vector<double>& c) {
    std::vector<std::size_t> minima;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!std::isfinite(c[i])) continue;
      const bool left = i == 0 || c[i] <= c[i - 1];
      const bool right = i + 1 == c.size() || c[i] <= c[i + 1];
      if (left && right) minima.push_back(i);
    }
    std::sort(minima.begin(), minima.end(), [&](auto a, auto b) { return c[a] < c[b]; });
    std::vector<std::size_t> out;
    for (std::size_t i : minima) {
      bool near = false;
      for (std::size_t j : out) near |= std::llabs(offsets[i] - offsets[j]) < separation;
      if (!near) out.push_back(i);
    }
    return out;
  };
  const std::vector<std::size_t> starts_combined = basins(costs);
  std::vector<std::size_t> starts = starts_combined;
  // Runner-up basin at the coarse scale: relative to the curve's spread.
  {
    std::vector<double> finite;
    for (double c : costs)
      if (std::isfinite(c)) finite.push_back(c);
    std::sort(finite.begin(), finite.end());
    const double median = finite[finite.size() / 2];
    const double best = costs[starts[0]];
    const double runner = starts.size() > 1 ? costs[starts[1]] : median;
    summary.margin_runner_up = runner - best;
    const double spread = std::max(1e-12, median - best);
    // 1 when the runner-up basin is as bad as the typical offset, 0 when it ties.
    result.confidence = std::clamp((runner - best) / spread, 0.0, 1.0);
  }
  if (static_cast<int>(starts.size()) > options.refine_starts) starts.resize(options.refine_starts);
  // Each measure's own best basins compete too: each fails on different photos.
  for (const std::vector<double>* c : {&first_costs, &second_costs}) {
    if (c->empty()) continue;
    const std::vector<std::size_t> own = basins(*c);
    for (std::size_t k = 0; k < own.size() && k < 2; ++k) {
      bool near = false;
      for (std::size_t j : starts) near |= std::llabs(offsets[own[k]] - offsets[j]) < separation;
      if (!near) starts.push_back(own[k]);
    }
  }
  // The same coarse scan at the log's bias; its best basins are refined around that bias.
  const std::size_t given_starts = starts.size();
  if (summary.log_bias_searched) {
    std::vector<double> log_costs(offsets.size());
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      MotionParameters p = given;
      p.time_offset_ns = offsets[i];
      p.gyro_bias_rad_s = log_bias.bias_rad_s;
      log_costs[i] = combined(coarse.Cost(p), second ? second->Cost(p) : 0.0);
      ++summary.evaluations;
    }
    const std::vector<std::size_t> own = basins(log_costs);
    for (std::size_t k = 0; k < own.size() && static_cast<int>(k) < options.refine_starts; ++k) {
      starts.push_back(own[k]);
    }
  }

  // Fine: all the asked parameters jointly, from each start.
  const bool fit_offset = options.targets.time_offset, fit_bias = options.targets.gyro_bias,
             fit_readout = options.targets.readout;
  const double readout_reach_ms = options.max_readout_change > 0 && exposure.readout_ns > 0
                                      ? options.max_readout_change * exposure.readout_ns * 1e-6
                                      : 20.0;
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // rad/s², at the current start
  bool free_bias = fit_bias;  // false: the bias stays at bias_centre (the log's, when trusted)
  auto unpack = [&](const std::vector<double>& x, int64_t base_offset) {
    MotionParameters p = given;
    p.gyro_bias_rad_s = bias_centre;
    std::size_t k = 0;
    p.time_offset_ns = base_offset;
    if (fit_offset) p.time_offset_ns = base_offset + std::llround(x[k++] * 1e6);
    if (free_bias) {
      for (int a = 0; a < 3; ++a) p.gyro_bias_rad_s[a] = bias_centre[a] + x[k++] * 0.01;
      // camera = imu + offset: a later offset reads earlier samples, ω(t - δ) ≈ ω(t) - α δ,
      // which a bias change of -α δ undoes in the kernels' linear drift.
      p.gyro_bias_rad_s -= acceleration * ((p.time_offset_ns - base_offset) * 1e-9);
    }
    if (fit_readout) p.readout_ns = given.readout_ns + std::llround(x[k++] * 1e6);
    return p;
  };
  int64_t start_offset = 0;
  auto in_bounds = [&](const MotionParameters& p) {
    if (fit_offset && std::llabs(p.time_offset_ns - start_offset) > separation) return false;
    if ((p.gyro_bias_rad_s - given.gyro_bias_rad_s).cwiseAbs().maxCoeff() > options.max_bias_rad_s)
      return false;
    if (std::llabs(p.time_offset_ns - given.time_offset_ns) > range + step) return false;
    if (p.readout_ns < 0 || std::fabs((p.readout_ns - given.readout_ns) * 1e-6) > readout_reach_ms)
      return false;
    return true;
  };
  auto simplex_steps = [&]() {
    std::vector<double> steps;
    if (fit_offset) steps.push_back(std::max(1.0, step * 1e-6));
    if (free_bias)
      for (int a = 0; a < 3; ++a) steps.push_back(1.0);
    if (fit_readout) steps.push_back(std::max(1.0, 0.2 * readout_reach_ms));
    return steps;
  };

  std::vector<MotionParameters> refined_parameters;
  // The basins are decided by a phase-aware measure at the fine scale (the spectral one cannot
  // tell a kernel from its mirror image and prefers wrong basins on some photos; measured in
  // docs/calibration.md): the sparsity of the deconvolved patches.
  std::unique_ptr<BlurObjective> check_storage;
  const bool own_check_patches =
      options.vote_patches > 0 && options.vote_patches != options.patches;
  if (!second || fine_side != coarse_side || own_check_patches) {
    BlurObjectiveOptions o = objective_options;
    o.measure = BlurMeasure::kDeconvSparsity;
    if (own_check_patches) {
      o.patches = options.vote_patches;
      o.patch_px = fine.patch_px();
    }
    check_storage = std::make_unique<BlurObjective>(blurred, log, camera, exposure, o);
  }
  const BlurObjective& check = check_storage ? *check_storage : *second;
  // The third opinion: Hu et al.'s autocorrelation cue on twice as many, twice as large patches.
  BlurObjectiveOptions ao = objective_options;
  ao.measure = BlurMeasure::kAutocorrelationPeak;
  ao.patches = 2 * options.patches;
  ao.patch_px = std::min(512, 2 * fine.patch_px());
  const BlurObjective autocorrelation(blurred, log, camera, exposure, ao);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::size_t s = starts[k];
    const int64_t base = fit_offset ? offsets[s] : given.time_offset_ns;
    start_offset = base;
    const bool from_log_bias = k >= given_starts;
    bias_centre = from_log_bias ? log_bias.bias_rad_s : given.gyro_bias_rad_s;
    free_bias = fit_bias && !(from_log_bias && options.log_bias_fixed);
    const std::vector<double> steps = simplex_steps(), x0(steps.size(), 0.0);
    if (options.decorrelate_bias && fit_offset && fit_bias) {
      acceleration =
          MeanAngularAcceleration(log, exposure.start_ns - base, exposure.end_ns() - base);
    }
    auto f = [&](const std::vector<double>& x) {
      const MotionParameters p = unpack(x, base);
      if (!in_bounds(p)) return std::numeric_limits<double>::infinity();
      return fine.Cost(p) + bias_prior_cost(p);
    };
    double value = 0;
    std::vector<double> x = x0;
    if (steps.empty()) {  // nothing free: the bias alone asked, and fixed at the log's
      value = f(x0);
      ++summary.evaluations;
    } else {
      const int budget = options.max_refine_evaluations / options.refine_starts;
      x = NelderMead(f, x0, steps, budget, &value, &summary.evaluations);
      // A second, smaller simplex from the result: NM stalls on the small kernel-raster ripples.
      std::vector<double> small = steps;
      for (double& v : small) v *= 0.3;
      x = NelderMead(f, x, small, budget / 2, &value, &summary.evaluations);
    }
    const MotionParameters refined = unpack(x, base);
    OnlineCalibrationSummary::Candidate cand;
    cand.offset_s = refined.time_offset_ns * 1e-9;
    cand.bias = refined.gyro_bias_rad_s;
    cand.from_log_bias = from_log_bias;
    cand.fine_cost = value;
    cand.coarse_score = combined(coarse.Cost(refined), second ? second->Cost(refined) : 0.0);
    cand.patch_costs = {fine.PatchCosts(refined), check.PatchCosts(refined),
                        autocorrelation.PatchCosts(refined)};
    cand.checks = {Mean(cand.patch_costs[1]), Mean(cand.patch_costs[2])};
    if (extra_measure) cand.checks.push_back(extra_measure(refined));
    summary.evaluations += 3;
    summary.candidates.push_back(cand);
    refined_parameters.push_back(refined);
  }
  // The given values compete as they are.
  {
    OnlineCalibrationSummary::Candidate cand;
    cand.offset_s = given.time_offset_ns * 1e-9;
    cand.bias = given.gyro_bias_rad_s;
    cand.patch_costs = {fine.PatchCosts(given), check.PatchCosts(given),
                        autocorrelation.PatchCosts(given)};
    cand.fine_cost = Mean(cand.patch_costs[0]);
    cand.coarse_score = combined(coarse.Cost(given), second ? second->Cost(given) : 0.0);
    cand.checks = {Mean(cand.patch_costs[1]), Mean(cand.patch_costs[2])};
    if (extra_measure) cand.checks.push_back(extra_measure(given));
    summary.evaluations += 4;
    summary.candidates.push_back(cand);
    refined_parameters.push_back(given);
  }
  // Basins are decided by vote: the spectral likelihood (fine), the sparsity and the
  // autocorrelation of the deconvolved patches each name their best candidate; they fail on
  // different photos (docs/calibration.md). Ties: the spectral measure (the most reliable alone).
  const std::size_t count = summary.candidates.size();
  std::vector<int> votes(count, 0);
  auto score_of = [&](std::size_t i, int m) {
    const auto& c = summary.candidates[i];
    const double v = m == 0 ? c.fine_cost : c.checks[m - 1];
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  };
  const int measures = extra_measure ? 4 : 3;
  for (int m = 0; m < measures; ++m) {
    std::size_t first = 0;
    for (std::size_t i = 1; i < count; ++i)
      if (score_of(i, m) < score_of(first, m)) first = i;
    if (std::isfinite(score_of(first, m))) ++votes[first];
  }
  // Candidates that ended in the same basin (offsets within basin_merge_ms; the given values
  // stand alone) pool their votes, so that two searches finding one basin do not split its vote.
  // Basins tied on votes: the best spectral cost in each. Within the basin: the most votes, then
  // the log's bias (an independent measurement the photo agrees with), then the spectral cost.
  std::vector<int> basin_votes(votes);
  std::vector<double> basin_spectral(count);
  for (std::size_t i = 0; i < count; ++i) basin_spectral[i] = score_of(i, 0);
  for (std::size_t i = 0; i + 1 < count; ++i) {
    for (std::size_t j = 0; j + 1 < count; ++j) {
      const double apart_ms =
          std::fabs(summary.candidates[i].offset_s - summary.candidates[j].offset_s) * 1e3;
      if (j == i || apart_ms > options.basin_merge_ms) continue;
      basin_votes[i] += votes[j];
      basin_spectral[i] = std::min(basin_spectral[i], score_of(j, 0));
    }
  }
  std::size_t chosen = 0;
  for (std::size_t i = 1; i < count; ++i) {
    const auto key = [&](std::size_t k) {
      return std::make_tuple(-basin_votes[k], basin_spectral[k], -votes[k],
                             !summary.candidates[k].from_log_bias, score_of(k, 0));
    };
    if (key(i) < key(chosen)) chosen = i;
  }
  const bool given_chosen = chosen + 1 == count;
  summary.log_bias_chosen = summary.candidates[chosen].from_log_bias;
  // The walk and the polish keep the chosen search's prior.
  bias_centre = summary.log_bias_chosen ? log_bias.bias_rad_s : given.gyro_bias_rad_s;
  // A trusted log bias stays as it is: the walk and the polish would move it.
  const bool bias_settled = summary.log_bias_chosen && options.log_bias_fixed;
  MotionParameters best = refined_parameters[chosen];
  double best_cost = summary.candidates[chosen].fine_cost;
  double best_score = score_of(chosen, 1);
  summary.cost_best = best_cost;
  summary.cost_given = summary.candidates.back().fine_cost;
  summary.margin_given = summary.cost_given - best_cost;
  if (!std::isfinite(best_cost))
    return finish("kept the given values: no candidate could be evaluated");
  // Confidence: the share of the measures that agree on the chosen basin.
  result.confidence = std::min(1.0, basin_votes[chosen] / static_cast<double>(measures));
  summary.detail = fine.Detail(refined_parameters[chosen]);
  // How many patches agree, per measure: the share whose own best candidate is the chosen one,
  // and the share on which the chosen candidate beats the given values.
  for (int m = 0; m < 3; ++m) {
    const std::size_t patches = summary.candidates[chosen].patch_costs[m].size();
    int best_here = 0, beats_given = 0;
    for (std::size_t i = 0; i < patches; ++i) {
      std::size_t first = 0;
      for (std::size_t k = 1; k < count; ++k) {
        if (summary.candidates[k].patch_costs[m][i] < summary.candidates[first].patch_costs[m][i])
          first = k;
      }
      best_here += first == chosen;
      beats_given += summary.candidates[chosen].patch_costs[m][i] <
                     summary.candidates.back().patch_costs[m][i];
    }
    summary.patch_agreement.push_back(patches ? static_cast<double>(best_here) / patches : 0.0);
    summary.patch_beats_given.push_back(patches ? static_cast<double>(beats_given) / patches : 0.0);
  }
  {
    double runner = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < count; ++i) {
      if (i != chosen) runner = std::min(runner, score_of(i, 1));
    }
    summary.margin_runner_up = std::isfinite(runner) ? runner - best_score : 0;
  }
  // The sparsity on more patches than the fine ones (the walk's judge, the polish), each count
  // built once.
  std::map<int, std::unique_ptr<BlurObjective>> sparsity_by_patches;
  auto sparsity_on = [&](int patches) -> const BlurObjective& {
    if (patches <= 0 || patches == check.patches()) return check;
    std::unique_ptr<BlurObjective>& slot = sparsity_by_patches[patches];
    if (!slot) {
      BlurObjectiveOptions o = objective_options;
      o.measure = BlurMeasure::kDeconvSparsity;
      o.patches = patches;
      o.patch_px = fine.patch_px();
      slot = std::make_unique<BlurObjective>(blurred, log, camera, exposure, o);
    }
    return *slot;
  };
  // The valley walk (calib/valley_walk.h): the spectral refinement can stop at the mirrored-bend
  // minimum along the valley; the sparsity of many deconvolved patches tells the two apart.
  if (options.valley_walk && !given_chosen && !bias_settled && fit_offset && fit_bias) {
    const BlurObjective& judge = sparsity_on(options.valley_judge_patches);
    auto fit_cost = [&](const MotionParameters& p) {
      const Eigen::Vector3d db = p.gyro_bias_rad_s - given.gyro_bias_rad_s;
      if (db.cwiseAbs().maxCoeff() > options.max_bias_rad_s)
        return std::numeric_limits<double>::infinity();
      if (std::llabs(p.time_offset_ns - given.time_offset_ns) > range + step) {
        return std::numeric_limits<double>::infinity();
      }
      return fine.Cost(p) + bias_prior_cost(p);
    };
    ValleyWalkOptions vo = options.valley;
    vo.bias_per_ms = -1e-3 * MeanAngularAcceleration(log, exposure.start_ns - best.time_offset_ns,
                                                     exposure.end_ns() - best.time_offset_ns);
    const ValleyWalkResult walk = WalkOffsetValley(
        fit_cost, [&](const MotionParameters& p) { return judge.Cost(p); }, best, vo);
    summary.evaluations += walk.evaluations;
    summary.valley_profile = walk.profile;
    // Moved only where the autocorrelation cue is not worse there (the sparsity judge alone was
    // confidently wrong on one photo in 24: docs/calibration.md, "Valley walk").
    if (walk.parameters.time_offset_ns != best.time_offset_ns &&
        (!options.valley_gate ||
         autocorrelation.Cost(walk.parameters) <= autocorrelation.Cost(best))) {
      summary.valley_shift_ms = (walk.parameters.time_offset_ns - best.time_offset_ns) * 1e-6;
      best = walk.parameters;
      best_score = check.Cost(best);
    }
    summary.evaluations += 2;
  }
  // At a trusted log bias only the offset is left: a scan around the refined one on the walk's
  // judge (the one-dimensional simplex on the spectral cost stopped up to 1 ms off).
  if (bias_settled && fit_offset && options.log_bias_scan_ms > 0) {
    const BlurObjective& judge = sparsity_on(options.valley_judge_patches);
    const MotionParameters from = best;
    double lowest = judge.Cost(from);
    const int reach =
        static_cast<int>(std::floor(options.log_bias_scan_ms / options.log_bias_scan_step_ms));
    for (int i = -reach; i <= reach; ++i) {
      MotionParameters p = from;
      p.time_offset_ns += std::llround(i * options.log_bias_scan_step_ms * 1e6);
      if (i == 0 || std::llabs(p.time_offset_ns - given.time_offset_ns) > range + step) continue;
      const double cost = judge.Cost(p);
      ++summary.evaluations;
      if (cost < lowest) {
        lowest = cost;
        best = p;
      }
    }
  }
  // Polish within the chosen basin on the check measure itself (phase-aware, it sees the
  // bias better than the spectral measure; docs/calibration.md), from the spectral optimum.
  // (Equal first steps in pixels of kernel drift measured worse than equal steps in rad/s, and
  // a joint offset or no gate did not help; 24 patches did, measured on 48 validation cases:
  // docs/calibration.md.)
  if (options.polish_evaluations > 0 && !given_chosen && !bias_settled && fit_bias) {
    const BlurObjective& polish = sparsity_on(options.polish_patches);
    const MotionParameters from = best;
    const bool polish_offset = fit_offset && options.polish_offset_ms > 0;
    auto unpack_polish = [&](const std::vector<double>& x) {
      MotionParameters p = from;
      for (int a = 0; a < 3; ++a) p.gyro_bias_rad_s[a] = from.gyro_bias_rad_s[a] + x[a];
      if (polish_offset) p.time_offset_ns = from.time_offset_ns + std::llround(x[3] * 1e6);
      return p;
    };
    auto g = [&](const std::vector<double>& x) {
      const MotionParameters p = unpack_polish(x);
      const Eigen::Vector3d db = p.gyro_bias_rad_s - given.gyro_bias_rad_s;
      if (db.cwiseAbs().maxCoeff() > options.max_bias_rad_s)
        return std::numeric_limits<double>::infinity();
      if (polish_offset && std::fabs(x[3]) > options.polish_offset_ms)
        return std::numeric_limits<double>::infinity();
      const double drift = bias_drift_px(p);
      return polish.Cost(p) + options.polish_bias_prior * drift * drift;
    };
    double value = 0;
    const std::vector<double> zero(polish_offset ? 4 : 3, 0.0);
    std::vector<double> steps(zero.size(), options.polish_step_rad_s);
    if (polish_offset) steps[3] = 0.5 * options.polish_offset_ms;
    const double start_value = g(zero);
    const std::vector<double> x =
        NelderMead(g, zero, steps, options.polish_evaluations, &value, &summary.evaluations);
    const MotionParameters polished = unpack_polish(x);
    // Kept only where the autocorrelation cue agrees that it is better (the sparsity measure
    // alone overshoots on some photos; docs/calibration.md).
    if (std::isfinite(value) && value < start_value &&
        (!options.polish_gate || autocorrelation.Cost(polished) < autocorrelation.Cost(from))) {
      best = polished;
      best_score = check.Cost(best);
    }
    summary.evaluations += 4;
  }
  result.estimated_time_offset_ns = best.time_offset_ns;
  result.estimated_gyro_bias_rad_s = best.gyro_bias_rad_s;
  result.estimated_readout_ns = best.readout_ns;
  if (given_chosen) return finish("kept the given values: they explain the blur at least as well");
  if (summary.detail < options.min_detail) {
    result.confidence = 0;
    return finish("kept the given values: too little detail at the pixel scale");
  }
  if (result.confidence < options.min_confidence) {
    return finish("kept the given values: low confidence");
  }
  // Only for an estimate that is applied: the fit costs about as much as all the steps above.
  if (options.reblur_fit && (fit_offset || fit_bias)) {
    ReblurFitOptions o = options.reblur;
    o.fit_offset = o.fit_offset && fit_offset;
    o.fit_bias = o.fit_bias && fit_bias;
    const ReblurFitResult fit = FitByReblur(blurred, log, camera, exposure, best, o);
    summary.evaluations += fit.evaluations;
    summary.reblur_cost_change = fit.cost_end / fit.cost_start - 1;
    if (fit.cost_end < fit.cost_start) {
      best = fit.parameters;
      result.estimated_time_offset_ns = best.time_offset_ns;
      result.estimated_gyro_bias_rad_s = best.gyro_bias_rad_s;
    }
  }
  result.applied = true;
  result.camera.time_offset_ns = best.time_offset_ns;
  result.gyro_bias_rad_s = best.gyro_bias_rad_s;
  result.exposure.readout_ns = best.readout_ns;
  result.camera.readout_ns = best.readout_ns;
  return finish("applied");
}

}  // namespace unshake
