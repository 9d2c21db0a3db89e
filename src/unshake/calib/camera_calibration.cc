#include "unshake/calib/camera_calibration.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "unshake/calib/online_calibration.h"  // SignedAxisPermutations
#include "unshake/motion/camera_motion.h"
#include "unshake/util/errors.h"

namespace unshake {

void CameraCalibrationOptions::Validate() const {
  Require(min_fov_deg > 0 && max_fov_deg > min_fov_deg && max_fov_deg < 179,
          "calibration: need 0 < min_fov_deg < max_fov_deg < 179");
  Require(fov_steps >= 4, "calibration: fov_steps must be at least 4");
  Require(loss_scale > 0, "calibration: loss_scale must be positive");
  Require(max_iterations > 0, "calibration: max_iterations must be positive");
  Require(min_matches >= 4, "calibration: min_matches must be at least 4");
  Require(min_pairs >= 1, "calibration: min_pairs must be at least 1");
  Require(min_rotation_deg >= 0, "calibration: min_rotation_deg must not be negative");
  Require(time_offset_range_ns >= 0 && time_offset_step_ns > 0,
          "calibration: the time offset range must not be negative and its step positive");
  features.Validate();
}

std::string CameraCalibrationSummary::BriefReport() const {
  if (candidates.empty()) return "no calibration";
  char offset[64] = "";
  if (!time_offset_curve.empty())
    std::snprintf(offset, sizeof offset, "; time offset %.4f s", time_offset_s);
  const AxisCandidate& b = candidates.front();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "fx %.2f fy %.2f cx %.2f cy %.2f, imu_to_camera rows [%g %g %g] [%g %g %g] "
                "[%g %g %g]; median error %.3f px (next axes %.3f px, margin %.1fx); %d of %d "
                "pairs, %d matches%s",
                b.fx, b.fy, b.cx, b.cy, b.cam_from_imu(0, 0), b.cam_from_imu(0, 1),
                b.cam_from_imu(0, 2), b.cam_from_imu(1, 0), b.cam_from_imu(1, 1),
                b.cam_from_imu(1, 2), b.cam_from_imu(2, 0), b.cam_from_imu(2, 1),
                b.cam_from_imu(2, 2), b.median_error_px,
                candidates.size() > 1 ? candidates[1].median_error_px : 0.0, margin, pairs_used,
                pairs, matches, offset);
  return buf;
}

namespace {

// One match of one pair, with the pair's rotation in camera axes: x_j ~ K R K^-1 x_i.
struct Match {
  const Eigen::Matrix3d* rotation;
  Eigen::Vector2d xi, xj;
};

// Intrinsics as the solver sees them: fx, fy/fx, cx, cy.
using Intrinsics = Eigen::Vector4d;

// x' = pi(K R K^-1 x); false when the point turns behind the camera.
template <typename T>
bool Transfer(const T* p, const Eigen::Matrix3d& r, const Eigen::Vector2d& x, T* out) {
  const T fx = p[0], fy = p[0] * p[1];
  const T ray[3] = {(T(x.x()) - p[2]) / fx, (T(x.y()) - p[3]) / fy, T(1)};
  T q[3];
  for (int k = 0; k < 3; ++k)
    q[k] = T(r(k, 0)) * ray[0] + T(r(k, 1)) * ray[1] + T(r(k, 2)) * ray[2];
  if (!(q[2] > T(1e-3))) return false;
  out[0] = fx * q[0] / q[2] + p[2];
  out[1] = fy * q[1] / q[2] + p[3];
  return true;
}

// Symmetric transfer error of one match (px); large when a point turns behind the camera.
double MatchError(const Intrinsics& p, const Match& m) {
  double fwd[2], bwd[2];
  const Eigen::Matrix3d back = m.rotation->transpose();
  if (!Transfer(p.data(), *m.rotation, m.xi, fwd) || !Transfer(p.data(), back, m.xj, bwd)) {
    return 1e6;
  }
  return 0.5 * (std::hypot(fwd[0] - m.xj.x(), fwd[1] - m.xj.y()) +
                std::hypot(bwd[0] - m.xi.x(), bwd[1] - m.xi.y()));
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::vector<double> Errors(const Intrinsics& p, const std::vector<Match>& matches) {
  std::vector<double> e(matches.size());
  for (std::size_t k = 0; k < matches.size(); ++k) e[k] = MatchError(p, matches[k]);
  return e;
}

struct TransferResidual {
  const Eigen::Matrix3d* rotation;
  Eigen::Vector2d xi, xj;

  template <typename T>
  bool operator()(const T* p, T* r) const {
    T fwd[2], bwd[2];
    const Eigen::Matrix3d back = rotation->transpose();
    if (!Transfer(p, *rotation, xi, fwd) || !Transfer(p, back, xj, bwd)) {
      for (int k = 0; k < 4; ++k) r[k] = T(1e3);  // flat under the robust loss
      return true;
    }
    r[0] = fwd[0] - T(xj.x());
    r[1] = fwd[1] - T(xj.y());
    r[2] = bwd[0] - T(xi.x());
    r[3] = bwd[1] - T(xi.y());
    return true;
  }
};

// Refines p from the scan's best; returns the iterations used.
int Refine(Intrinsics& p, const std::vector<Match>& matches, double scale, double f_lo, double f_hi,
           int width, int height, const CameraCalibrationOptions& options, double* cost = nullptr) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::CauchyLoss loss(scale);
  for (const Match& m : matches) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TransferResidual, 4, 4>(
                                 new TransferResidual{m.rotation, m.xi, m.xj}),
                             &loss, p.data());
  }
  std::vector<int> fixed;
  if (!options.fit_fy) fixed.push_back(1);
  if (!options.fit_principal_point) fixed.insert(fixed.end(), {2, 3});
  if (!fixed.empty()) problem.SetManifold(p.data(), new ceres::SubsetManifold(4, fixed));
  problem.SetParameterLowerBound(p.data(), 0, f_lo);
  problem.SetParameterUpperBound(p.data(), 0, f_hi);
  if (options.fit_fy) {
    problem.SetParameterLowerBound(p.data(), 1, 0.5);
    problem.SetParameterUpperBound(p.data(), 1, 2.0);
  }
  if (options.fit_principal_point) {
    problem.SetParameterLowerBound(p.data(), 2, 0);
    problem.SetParameterUpperBound(p.data(), 2, width - 1);
    problem.SetParameterLowerBound(p.data(), 3, 0);
    problem.SetParameterUpperBound(p.data(), 3, height - 1);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (cost) *cost = summary.final_cost;
  return static_cast<int>(summary.iterations.size());
}

// Throws unless the log covers every photo's time at the camera's time offset.
void RequirePhotosCovered(const ImuLog& log, const std::vector<int64_t>& times_ns, int64_t offset) {
  for (std::size_t k = 0; k < times_ns.size(); ++k) {
    const int64_t t = times_ns[k] - offset;  // on the IMU clock
    if (t < log.begin_ns() || t > log.end_ns()) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s does not cover photo %zu (t = %.6f s on the camera clock; the log spans "
                    "%.6f..%.6f s)",
                    log.source().c_str(), k, times_ns[k] * 1e-9, (log.begin_ns() + offset) * 1e-9,
                    (log.end_ns() + offset) * 1e-9);
      throw std::invalid_argument(buf);
    }
  }
}

// The gyro's rotation between the photos of each pair, in IMU axes, at a time offset.
// Integrated with identity axes: integrating with A gives A M A^T, so one integration serves
// all 24 permutations.
std::vector<Eigen::Matrix3d> GyroRotations(const ImuLog& log,
                                           const std::vector<const PhotoPair*>& used,
                                           const std::vector<int64_t>& times_ns, int64_t offset) {
  const auto [lo, hi] = std::minmax_element(times_ns.begin(), times_ns.end());
  GyroIntegrationOptions integration;
  integration.time_offset_ns = offset;
  const CameraMotion motion = CameraMotion::FromGyro(log, *lo, *hi, integration);
  std::vector<Eigen::Matrix3d> out;
  for (const PhotoPair* p : used) out.push_back(motion.RefFromCam(times_ns[p->j], times_ns[p->i]));
  return out;
}

// The matches of the used pairs, each pointing at its pair's rotation in camera axes.
struct MatchSet {
  std::vector<Eigen::Matrix3d> cam_rotation;
  std::vector<Match> all, sample;

  MatchSet(const std::vector<const PhotoPair*>& used, std::size_t max_sample)
      : cam_rotation(used.size()) {
    for (std::size_t k = 0; k < used.size(); ++k) {
      for (std::size_t m = 0; m < used[k]->x_i.size(); ++m) {
        all.push_back({&cam_rotation[k], used[k]->x_i[m], used[k]->x_j[m]});
      }
    }
    const std::size_t stride = std::max<std::size_t>(1, all.size() / max_sample);
    for (std::size_t k = 0; k < all.size(); k += stride) sample.push_back(all[k]);
  }
  void SetAxes(const Eigen::Matrix3d& a, const std::vector<Eigen::Matrix3d>& imu_rotation) {
    for (std::size_t k = 0; k < cam_rotation.size(); ++k) {
      cam_rotation[k] = a * imu_rotation[k] * a.transpose();
    }
  }
};

// The fx of the field-of-view scan with the smallest median error on `matches`.
Intrinsics ScanFocal(Intrinsics p, const std::vector<Match>& matches, double f_lo, double f_hi,
                     int steps, double* best_median) {
  Intrinsics best = p;
  *best_median = INFINITY;
  for (int step = 0; step < steps; ++step) {
    p[0] = f_lo * std::pow(f_hi / f_lo, step / (steps - 1.0));
    const double median = Median(Errors(p, matches));
    if (median < *best_median) *best_median = median, best = p;
  }
  return best;
}

// The pairs with at least options.min_matches matches (checked: they name existing photos and
// the log covers them), counted into `s`; throws when fewer than options.min_pairs remain.
std::vector<const PhotoPair*> UsablePairs(const std::vector<PhotoPair>& pairs,
                                          const std::vector<int64_t>& times_ns, const ImuLog& log,
                                          int64_t offset, const CameraCalibrationOptions& options,
                                          CameraCalibrationSummary& s) {
  const int n = static_cast<int>(times_ns.size());
  std::vector<const PhotoPair*> used;
  for (const PhotoPair& p : pairs) {
    Require(
        p.i >= 0 && p.i < n && p.j >= 0 && p.j < n && p.i != p.j && p.x_i.size() == p.x_j.size(),
        "calibration: a photo pair names photos that do not exist or has unequal matches");
    if (static_cast<int>(p.x_i.size()) >= options.min_matches) used.push_back(&p);
  }
  s.pairs_used = static_cast<int>(used.size());
  Require(s.pairs_used >= options.min_pairs,
          "calibration: only " + std::to_string(s.pairs_used) + " of " + std::to_string(s.pairs) +
              " photo pairs have at least " + std::to_string(options.min_matches) +
              " feature matches (need " + std::to_string(options.min_pairs) +
              "): the photos must overlap and show texture");
  for (const PhotoPair* p : used) {
    const auto [a, b] = std::minmax(times_ns[p->i], times_ns[p->j]);
    log.RequireCoverage(a - offset, b - offset);
    s.matches += static_cast<int>(p->x_i.size());
  }
  return used;
}

// The pairs' rotation spread (RMS angle about the principal axes of their rotation vectors)
// and largest rotation into `s`; throws unless the gyro turns about two axes: one axis leaves
// the camera axes undetermined.
void RequireRotationSpread(const std::vector<Eigen::Matrix3d>& imu_rotation,
                           const CameraCalibrationOptions& options, CameraCalibrationSummary& s) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Matrix3d& m : imu_rotation) {
    const Eigen::AngleAxisd aa(m);
    const Eigen::Vector3d v = aa.angle() * aa.axis();
    scatter += v * v.transpose();
    s.max_pair_rotation_deg = std::max(s.max_pair_rotation_deg, aa.angle() * 180 / M_PI);
  }
  scatter /= static_cast<double>(imu_rotation.size());
  const Eigen::Vector3d spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  for (int k = 0; k < 3; ++k)
    s.rotation_spread_deg[k] = std::sqrt(std::max(0.0, spread[2 - k])) * 180 / M_PI;
  char why[256];
  std::snprintf(why, sizeof why,
                "calibration: the gyro rotates too little between the photos (RMS %.2f and %.2f "
                "deg about its two main axes; need %.2f about both): turn the camera about two "
                "axes between shots",
                s.rotation_spread_deg[0], s.rotation_spread_deg[1], options.min_rotation_deg);
  Require(s.rotation_spread_deg[1] >= options.min_rotation_deg, why);
}

// What every fit of the call shares: the pairs, the photos' times, the fx range of the field of
// view range, the starting intrinsics and the robust loss's scale.
struct FitContext {
  const std::vector<const PhotoPair*>& used;
  const std::vector<int64_t>& times_ns;
  const ImuLog& log;
  const Camera& initial;
  const CameraCalibrationOptions& options;
  double scale = 0;           // px, the robust loss's
  double f_lo = 0, f_hi = 0;  // px
  Intrinsics start_p;
  std::vector<Eigen::Matrix3d> permutations = SignedAxisPermutations();

  FitContext(const std::vector<const PhotoPair*>& used_, const std::vector<int64_t>& times_ns_,
             const ImuLog& log_, const Camera& initial_, const CameraCalibrationOptions& options_)
      : used(used_), times_ns(times_ns_), log(log_), initial(initial_), options(options_) {
    const double long_side = std::max(initial.width, initial.height);
    scale = std::max(1.0, options.loss_scale * long_side);
    auto fx_of_fov = [&](double fov_deg) {
      return (initial.width / 2.0) / std::tan(fov_deg * M_PI / 360);
    };
    f_hi = fx_of_fov(options.min_fov_deg);
    f_lo = fx_of_fov(options.max_fov_deg);
    start_p = Intrinsics(f_lo, initial.fy / initial.fx, initial.cx, initial.cy);
  }
};

// Coarse offset search: every offset of the grid in [o_lo, o_hi], every permutation, the fx
// scan on a small sample; the median error curve into `s`. Returns the best offset and axes.
std::pair<int64_t, const Eigen::Matrix3d*> ScanTimeOffset(const FitContext& fit, int64_t o_lo,
                                                          int64_t o_hi, int64_t offset,
                                                          CameraCalibrationSummary& s) {
  const CameraCalibrationOptions& options = fit.options;
  MatchSet coarse(fit.used, 1000);
  int64_t best_offset = offset;
  double best_median = INFINITY;
  const Eigen::Matrix3d* best_axes = &fit.permutations[0];
  for (int64_t o = o_lo; o <= o_hi; o += options.time_offset_step_ns) {
    const std::vector<Eigen::Matrix3d> rot = GyroRotations(fit.log, fit.used, fit.times_ns, o);
    double offset_median = INFINITY;
    for (const Eigen::Matrix3d& a : fit.permutations) {
      coarse.SetAxes(a, rot);
      double median;
      ScanFocal(fit.start_p, coarse.sample, fit.f_lo, fit.f_hi, options.fov_steps / 2, &median);
      offset_median = std::min(offset_median, median);
      if (median < best_median) best_median = median, best_offset = o, best_axes = &a;
    }
    s.time_offset_curve.emplace_back(o * 1e-9, offset_median);
  }
  return {best_offset, best_axes};
}

// Fine offset search: golden section over one grid step either side of the coarse best, fx
// refined by Ceres at each offset (the cost is Ceres's final cost).
int64_t PolishTimeOffset(const FitContext& fit, int64_t o_lo, int64_t o_hi, int64_t best_offset,
                         const Eigen::Matrix3d& best_axes) {
  const CameraCalibrationOptions& options = fit.options;
  MatchSet fine(fit.used, 3000);
  auto cost = [&](double o) {
    fine.SetAxes(best_axes, GyroRotations(fit.log, fit.used, fit.times_ns, std::llround(o)));
    double median, c = 0;
    Intrinsics p =
        ScanFocal(fit.start_p, fine.sample, fit.f_lo, fit.f_hi, options.fov_steps, &median);
    Refine(p, fine.all, fit.scale, fit.f_lo, fit.f_hi, fit.initial.width, fit.initial.height,
           options, &c);
    return c;
  };
  double a = std::max<double>(o_lo, best_offset - options.time_offset_step_ns);
  double b = std::min<double>(o_hi, best_offset + options.time_offset_step_ns);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double c = b - g * (b - a), d = a + g * (b - a), fc = cost(c), fd = cost(d);
  while (b - a > 2e5) {  // 0.2 ms
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = cost(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = cost(d);
    }
  }
  return std::llround((a + b) / 2);
}

// The time offset that best explains the matches, searched around `offset` where the log covers
// every photo (coarse grid, then golden section); checked to cover every used pair.
int64_t FitTimeOffset(const FitContext& fit, int64_t offset, CameraCalibrationSummary& s) {
  const CameraCalibrationOptions& options = fit.options;
  // Offsets where the log covers every photo, within the range around the given one.
  const auto [t_lo, t_hi] = std::minmax_element(fit.times_ns.begin(), fit.times_ns.end());
  const int64_t o_lo = std::max(offset - options.time_offset_range_ns, *t_hi - fit.log.end_ns());
  const int64_t o_hi = std::min(offset + options.time_offset_range_ns, *t_lo - fit.log.begin_ns());
  const auto [coarse_offset, axes] = ScanTimeOffset(fit, o_lo, o_hi, offset, s);
  const int64_t best_offset = PolishTimeOffset(fit, o_lo, o_hi, coarse_offset, *axes);
  for (const PhotoPair* p : fit.used) {
    const auto [ta, tb] = std::minmax(fit.times_ns[p->i], fit.times_ns[p->j]);
    fit.log.RequireCoverage(ta - best_offset, tb - best_offset);
  }
  return best_offset;
}

// The intrinsics fitted with axes `a` (fx scan, then Ceres) and their errors on all matches.
AxisCandidate FitAxes(const FitContext& fit, const Eigen::Matrix3d& a,
                      const std::vector<Eigen::Matrix3d>& imu_rotation, MatchSet& set) {
  set.SetAxes(a, imu_rotation);
  double median;
  Intrinsics best =
      ScanFocal(fit.start_p, set.sample, fit.f_lo, fit.f_hi, fit.options.fov_steps, &median);
  AxisCandidate c;
  c.cam_from_imu = a;
  c.iterations = Refine(best, set.all, fit.scale, fit.f_lo, fit.f_hi, fit.initial.width,
                        fit.initial.height, fit.options);
  const std::vector<double> errors = Errors(best, set.all);
  c.median_error_px = Median(errors);
  double sum = 0;
  int inliers = 0;
  for (double e : errors) {
    if (e < 3 * fit.scale) sum += e * e, ++inliers;
  }
  c.inlier_fraction = inliers / static_cast<double>(errors.size());
  c.rms_inlier_error_px = inliers ? std::sqrt(sum / inliers) : 0;
  c.fx = best[0];
  c.fy = best[0] * best[1];
  c.cx = best[2];
  c.cy = best[3];
  return c;
}

}  // namespace

CameraCalibrationResult CalibrateCamera(const std::vector<PhotoPair>& pairs,
                                        const std::vector<int64_t>& times_ns, const ImuLog& log,
                                        const Camera& initial,
                                        const CameraCalibrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.Validate();
  initial.Validate();
  // The fit matches features through pinhole homographies; a lens's distortion would bias fx
  // and the axes, and the result would carry coefficients it never fitted.
  Require(initial.lens.is_pinhole(), "calibration: the camera's " +
                                         LensModelName(initial.lens.model) +
                                         " lens is not modelled by `calibrate` (pinhole only)");
  const int n = static_cast<int>(times_ns.size());
  Require(n >= 2, "calibration: need at least two photos");
  const int64_t offset = initial.time_offset_ns;
  RequirePhotosCovered(log, times_ns, offset);

  CameraCalibrationResult result;
  CameraCalibrationSummary& s = result.summary;
  s.photos = n;
  s.pairs = static_cast<int>(pairs.size());
  const std::vector<const PhotoPair*> used = UsablePairs(pairs, times_ns, log, offset, options, s);
  std::vector<Eigen::Matrix3d> imu_rotation = GyroRotations(log, used, times_ns, offset);
  RequireRotationSpread(imu_rotation, options, s);

  const FitContext fit(used, times_ns, log, initial, options);
  int64_t best_offset = offset;
  if (options.fit_time_offset) {
    best_offset = FitTimeOffset(fit, offset, s);
    imu_rotation = GyroRotations(log, used, times_ns, best_offset);
  }
  // Every axis permutation fitted; the best (smallest median error) first.
  MatchSet set(used, 3000);
  for (const Eigen::Matrix3d& a : fit.permutations) {
    s.candidates.push_back(FitAxes(fit, a, imu_rotation, set));
  }
  std::sort(s.candidates.begin(), s.candidates.end(),
            [](const AxisCandidate& x, const AxisCandidate& y) {
              return x.median_error_px < y.median_error_px;
            });
  const AxisCandidate& b = s.candidates.front();
  s.margin = s.candidates[1].median_error_px / std::max(b.median_error_px, 1e-9);
  result.camera = initial;
  result.camera.fx = b.fx;
  result.camera.fy = b.fy;
  result.camera.cx = b.cx;
  result.camera.cy = b.cy;
  result.camera.cam_from_imu = b.cam_from_imu;
  result.camera.time_offset_ns = best_offset;
  s.time_offset_s = best_offset * 1e-9;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

CameraCalibrationResult CalibrateCameraFromPhotos(const std::function<cv::Mat(int)>& photo,
                                                  const std::vector<int64_t>& times_ns,
                                                  const ImuLog& log, const Camera& initial,
                                                  const CameraCalibrationOptions& options,
                                                  const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.Validate();
  initial.Validate();
  Require(initial.lens.is_pinhole(), "calibration: the camera's " +
                                         LensModelName(initial.lens.model) +
                                         " lens is not modelled by `calibrate` (pinhole only)");
  const int n = static_cast<int>(times_ns.size());
  Require(n >= 2, "calibration: need at least two photos");
  RequirePhotosCovered(log, times_ns, initial.time_offset_ns);  // before the slow part
  std::vector<PhotoPair> pairs;
  PhotoFeatures previous;
  for (int k = 0; k < n; ++k) {
    const cv::Mat image = photo(k);
    Require(image.cols == initial.width && image.rows == initial.height,
            "calibration: photo " + std::to_string(k) + " is " + std::to_string(image.cols) + "x" +
                std::to_string(image.rows) + ", not " + std::to_string(initial.width) + "x" +
                std::to_string(initial.height) + " like the camera");
    PhotoFeatures current = DetectFeatures(image, options.features);
    if (k > 0) {
      FeatureMatches m = MatchFeatures(previous, current, options.features);
      pairs.push_back({k - 1, k, std::move(m.a_px), std::move(m.b_px)});
    }
    previous = std::move(current);
    ReportProgress(progress, "features", (k + 1.0) / n);
  }
  CameraCalibrationResult result = CalibrateCamera(pairs, times_ns, log, initial, options);
  ReportProgress(progress, "solve", 1.0);
  result.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace unshake
