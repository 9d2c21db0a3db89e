#include "unshake/pipeline/photo_pipeline.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <future>
#include <optional>
#include <sstream>

#include "unshake/calib/kernel_refinement.h"
#include "unshake/calib/rotation_centre.h"
#include "unshake/guard/log_consistency.h"
#include "unshake/kernel/psf.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/restore/eff_solve.h"
#include "unshake/util/errors.h"
#include "unshake/util/timer.h"

namespace unshake {

Camera CameraForImage(const Camera& camera, int width, int height, std::string* warning) {
  if (camera.width == width && camera.height == height) return camera;
  const double sx = static_cast<double>(width) / camera.width;
  const double sy = static_cast<double>(height) / camera.height;
  if (std::fabs(sx / sy - 1) > 0.01) {
    throw std::invalid_argument("the photo is " + std::to_string(width) + "x" +
                                std::to_string(height) + " but the camera is " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                " (different aspect ratio)");
  }
  Camera scaled = camera.Scaled(sx);
  scaled.width = width;
  scaled.height = height;
  if (warning) {
    std::ostringstream s;
    s << "camera intrinsics scaled by " << sx << " to the photo's " << width << "x" << height;
    *warning = s.str();
  }
  return scaled;
}

CameraMotion PhotoMotion(const ImuLog& log, const PhotoOptions& options,
                         TranslationSummary* translation) {
  options.camera.Validate();
  options.exposure.Validate();
  GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(options.camera);
  gyro.gyro_bias_rad_s = options.gyro_bias_rad_s;
  const Exposure& e = options.exposure;
  CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), gyro);
  const TranslationSummary summary =
      AddTranslation(motion, log, e.start_ns, e.end_ns(), gyro, options.translation);
  if (translation) *translation = summary;
  return motion;
}

nlohmann::json DescribeTranslation(const TranslationSummary& t) {
  auto vector = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json j = {{"source", t.source}, {"depth", t.depth}};
  if (t.source == "rotation-centre") j["rotation_centre_m"] = vector(t.rotation_centre_cam_m);
  if (t.accel) {
    j["accel"] = {{"gravity_cam_m_s2", vector(t.accel->gravity_cam_m_s2)},
                  {"gravity_m_s2", t.accel->gravity_cam_m_s2.norm()},
                  {"initial_velocity_cam_m_s", vector(t.accel->initial_velocity_cam_m_s)},
                  {"max_displacement_m", t.accel->max_displacement_m},
                  {"window_s", (t.accel->window_end_ns - t.accel->window_begin_ns) * 1e-9},
                  {"samples", t.accel->samples}};
  }
  return j;
}

KernelField PhotoKernelField(const ImuLog& log, const PhotoOptions& options) {
  return BuildKernelField(PhotoMotion(log, options), options.camera, options.exposure,
                          options.kernels);
}

int RestorationTilePx(const KernelField& field) {
  const int size = 2 * std::max(field.MaxRadiusX(), field.MaxRadiusY()) + 1;
  // At most ~400 restoration tiles: on large photos each FFT window's margins then stay a
  // modest fraction of its tile (12 MP: ~170 px tiles).
  const int by_count =
      static_cast<int>(std::sqrt(static_cast<double>(field.width()) * field.height() / 400.0));
  // At least 48 px: smaller tiles' windows are mostly margin, and 48 px measured better than
  // 32 px, tiles alone and refined on the exact model (docs/photo.md).
  return std::max({48, size / 2, by_count});
}

namespace {
// Where the tiles alone restore (the exact model does not refine them), tiles larger than the
// count rule's measured better and faster on 1-12 MP photos with long blurs: up to
// kRestoreTileBlurs blur lengths, as long as neighbouring tiles' trajectories differ by at most
// kRestoreDifferenceFraction of the blur's length (docs/photo.md, "Restoration grid").
constexpr double kRestoreTileBlurs = 6;
constexpr double kRestoreDifferenceFraction = 0.1;
// A tile's kernel then misses its data's by up to half that difference, at its edges: the
// tiles' model error, as noise σ (linear light) per px of the tolerance (measured with it),
// up to the tolerance of the longest blur measured (59 px). Beyond, on the Shield tablet's
// 166 px blur, 0.0127 smoothed the shelves' books back together (docs/photo.md).
constexpr double kModelErrorPerDifferencePx = 0.00076;
constexpr double kModelErrorMaxDifferencePx = 6;
// Measured from 1 MP up; small photos keep the count rule's grid even where the tiles alone
// restore them (--forward-model tiles).
constexpr double kCoarseRestorationPixels = 0.5e6;

bool TilesAloneRestore(const KernelField& field, const DeconvOptions& deconv) {
  const DeconvMethod method =
      deconv.method == DeconvMethod::kAuto ? ChooseMethod(field, 0) : deconv.method;
  return !UseEffModel(deconv.forward_model, field, method);
}

// How far neighbouring restoration tiles' trajectories may differ, px, and their largest size
// (0, 0: the kernel grid's own tolerance, and no limit).
struct RestorationTolerance {
  double difference_px = 0;
  int max_tile_px = 0;
};
RestorationTolerance CoarseRestorationTolerance(const KernelField& field,
                                                const PhotoOptions& options) {
  Require(options.restore_tile_blurs >= 0 && options.restore_tile_blurs <= 1000 &&
              options.restore_difference_fraction >= 0 && options.restore_difference_fraction <= 10,
          "photo: restoration grid limits must be in [0, 1000] blurs and [0, 10] of the blur");
  // Small photos, the exact model and one kernel everywhere (the tiles are exact) keep the grid.
  const double pixels = static_cast<double>(field.width()) * field.height();
  if (pixels <= kCoarseRestorationPixels || !TilesAloneRestore(field, options.deconv) ||
      field.IsUniform()) {
    return {};
  }
  const double blur_px = PredictedBlurPx(field);
  const double blurs =
      options.restore_tile_blurs > 0 ? options.restore_tile_blurs : kRestoreTileBlurs;
  const double fraction = options.restore_difference_fraction > 0
                              ? options.restore_difference_fraction
                              : kRestoreDifferenceFraction;
  return {fraction * blur_px, std::max(1, static_cast<int>(std::lround(blurs * blur_px)))};
}

// PhotoRestorationField with the coarse tolerance already worked out.
KernelField RestorationField(const CameraMotion& motion, const KernelField& field,
                             const PhotoOptions& options, const RestorationTolerance& coarse) {
  // Restoring tiles much smaller than their FFT margins wastes most of the work, and measured
  // no better (docs/photo.md): restore on a grid of tiles at least half the kernel size.
  KernelFieldOptions restore_grid = options.kernels;
  restore_grid.min_tile_px =
      std::max(restore_grid.min_tile_px,
               options.restore_tile_px > 0 ? options.restore_tile_px : RestorationTilePx(field));
  if (coarse.max_tile_px > 0) {
    restore_grid.max_tile_px = coarse.max_tile_px;
    restore_grid.max_neighbour_difference_px =
        std::max(restore_grid.max_neighbour_difference_px, coarse.difference_px);
  }
  const bool same =
      restore_grid.min_tile_px <= options.kernels.min_tile_px &&
      restore_grid.max_neighbour_difference_px <= options.kernels.max_neighbour_difference_px &&
      restore_grid.max_tile_px == options.kernels.max_tile_px;
  return same ? field : BuildKernelField(motion, options.camera, options.exposure, restore_grid);
}

// The model-error allowance for the tiles restored on the `coarse` grid (DeconvOptions'
// automatic one, -1, where there is none); a given one is kept.
double RestorationModelErrorSigma(const RestorationTolerance& coarse, const PhotoOptions& options) {
  if (options.deconv.model_error_sigma >= 0) return options.deconv.model_error_sigma;
  if (coarse.max_tile_px == 0) return -1;
  return kModelErrorPerDifferencePx * std::min(coarse.difference_px, kModelErrorMaxDifferencePx);
}
}  // namespace

KernelField PhotoRestorationField(const CameraMotion& motion, const KernelField& field,
                                  const PhotoOptions& options) {
  return RestorationField(motion, field, options, CoarseRestorationTolerance(field, options));
}

namespace {
// A kernel's support (values above 1% of its peak) as its bounding box's width and height.
cv::Size KernelSupportPx(const cv::Mat& k) {
  double peak;
  cv::minMaxLoc(k, nullptr, &peak);
  int x0 = k.cols, x1 = -1, y0 = k.rows, y1 = -1;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) {
      if (k.at<float>(y, x) > 0.01 * peak) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  return {x1 - x0 + 1, y1 - y0 + 1};
}
}  // namespace

nlohmann::json DescribeKernelField(const KernelField& field) {
  // Measured on both cores (a 6 MP photo's field has hundreds of kernels), reported in order.
  const int count = field.size();
  std::vector<cv::Size> support(count);
  std::vector<Eigen::Vector2d> centroid(count);
  std::exception_ptr failure;  // (a kernel summing to 0): rethrown after the OpenMP loop
#pragma omp parallel for schedule(static) if (count > 16)
  for (int i = 0; i < count; ++i) {
    const cv::Mat& k = field.kernel(i % field.tiles_x(), i / field.tiles_x());
    support[i] = KernelSupportPx(k);
    try {
      centroid[i] = KernelCentroid(k);
    } catch (...) {
#pragma omp critical(unshake_describe_kernel_field)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  nlohmann::json tiles = nlohmann::json::array();
  double max_extent = 0;
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const int i = ty * field.tiles_x() + tx;
      const cv::Mat& k = field.kernel(tx, ty);
      max_extent = std::max<double>(max_extent, std::max(support[i].width, support[i].height));
      const Eigen::Vector2d c = field.TileCentre(tx, ty), m = centroid[i];
      tiles.push_back({{"tile", {tx, ty}},
                       {"centre_px", {c.x(), c.y()}},
                       {"size", {k.cols, k.rows}},
                       {"extent_px", {support[i].width, support[i].height}},
                       {"centroid_px", {m.x(), m.y()}}});
    }
  }
  const std::string category = max_extent <= 3    ? "none"
                               : max_extent <= 15 ? "small"
                               : max_extent <= 50 ? "medium"
                                                  : "large";
  return {{"grid", {field.tiles_x(), field.tiles_y()}},
          {"max_extent_px", max_extent},
          {"blur_category", category},
          {"tiles", tiles}};
}

namespace {
// Estimates r/Z from the photo (calib/rotation_centre.h) with `options`' calibrated offset and
// bias, and where it clearly explains the blur better turns `options`' translation into that
// swing: only r/Z is observable, so a given depth Z gives r = (r/Z)·Z (the nearest depth of a
// grid), and without one the scene is put at 1 m (the same warps).
//
// "Clearly" was measured. Simulated pivots 0.3–0.5 m behind the lens lowered the cost by
// 4.6–10% and moved the kernels by 4–10 px. kodim01 blurred by rotation alone got a spurious
// pivot at −1.1% and 1.1 px, which cost 2.2 dB when applied.
constexpr double kMinCentreCostDrop = 0.02;  // relative
constexpr double kMinCentreKernelChangePx = 2.0;
nlohmann::json CalibrateRotationCentre(const cv::Mat& blurred, const ImuLog& log,
                                       PhotoOptions& options) {
  PhotoOptions rotation_only = options;
  rotation_only.translation = {};
  const CameraMotion motion = PhotoMotion(log, rotation_only);
  const RotationCentreEstimate e =
      EstimateRotationCentre(blurred, motion, options.camera, options.exposure);
  // The accelerometer's translation, when asked for, is measured and stays.
  const bool apply =
      e.kernel_change_px >= kMinCentreKernelChangePx &&
      e.cost < e.cost_rotation_only - kMinCentreCostDrop * std::fabs(e.cost_rotation_only) &&
      options.translation.source != TranslationOptions::Source::kAccelerometer;
  const double depth_m =
      options.translation.depth.is_far() ? 1.0 : 1.0 / options.translation.depth.MaxInverseDepth();
  const Eigen::Vector3d r = e.PivotAt(depth_m), q = e.pivot_over_depth;
  if (apply) {
    if (options.translation.depth.is_far()) options.translation.depth = SceneDepth::Constant(1.0);
    options.translation.source = TranslationOptions::Source::kRotationCentre;
    options.translation.rotation_centre_cam_m = r;
  }
  return {{"pivot_over_depth", {q.x(), q.y(), q.z()}},
          {"rotation_centre_m", {r.x(), r.y(), r.z()}},
          {"depth_m", depth_m},
          {"kernel_change_px", e.kernel_change_px},
          {"cost", e.cost},
          {"cost_rotation_only", e.cost_rotation_only},
          {"applied", apply}};
}
// Where calibration cannot run, the photo is restored with the given values and the report and
// a warning say why: calibration never ends a job (issue 16).
PhotoResult DeblurUncalibrated(const cv::Mat& blurred, const ImuLog& log,
                               const PhotoOptions& options, const std::string& why) {
  PhotoOptions given = options;
  given.calibrate = false;
  PhotoResult result = DeblurPhoto(blurred, log, given);
  const std::string warning = "calibration skipped (" + why + "): restored with the given values";
  result.warnings.push_back(warning);
  result.report["warnings"].push_back(warning);
  result.report["calibration"] = {
      {"applied", false}, {"skipped", why}, {"calibrated", options.calibration.targets.ToString()}};
  return result;
}

// The calibration's uncertainty per parameter and the apply rule's decisions
// (calib/calibration_uncertainty.h), where the search measured them.
void AddUncertainty(const OnlineCalibrationSummary& s, nlohmann::json& report) {
  report["vote_share"] = s.vote_share;
  const CalibrationUncertainty& u = s.uncertainty;
  if (!u.measured) return;
  const ParameterDecisions& d = s.parameters;
  report["time_offset_uncertainty_ms"] = u.time_offset_ms;
  report["time_offset_uncertainty_bounded"] = u.time_offset_bounded;
  report["time_offset_uncertainty_px"] = u.time_offset_kernel_change_px;
  const Eigen::Vector3d& b = u.gyro_bias_rad_s;
  const Eigen::Vector3d& px = u.gyro_bias_drift_px;
  report["gyro_bias_uncertainty_rad_s"] = {b.x(), b.y(), b.z()};
  report["gyro_bias_uncertainty_px"] = {px.x(), px.y(), px.z()};
  report["estimate_kernel_change_px"] = u.estimate_change_px;
  report["given_values_excess"] = u.given_excess;  // standard errors; < 1: indistinguishable
  report["parameters"] = {
      {"time_offset", {{"applied", d.time_offset.applied}, {"why", d.time_offset.why}}},
      {"gyro_bias", {{"applied", d.gyro_bias.applied}, {"why", d.gyro_bias.why}}}};
}

// Calibrates from the photo, then deblurs with the calibrated values.
PhotoResult DeblurCalibrated(const cv::Mat& blurred, const ImuLog& log,
                             const PhotoOptions& options) {
  ReportProgress(options.progress, "calibration", 0);
  std::optional<OnlineCalibrationResult> calibration;
  try {
    calibration = CalibrateOnline(blurred, log, options.camera, options.exposure,
                                  options.gyro_bias_rad_s, options.calibration);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {  // (too small, no texture, a failed search)
    return DeblurUncalibrated(blurred, log, options, e.what());
  }
  const OnlineCalibrationResult& c = *calibration;
  ReportProgress(options.progress, "calibration", 1);
  PhotoOptions calibrated = options;
  calibrated.calibrate = false;
  calibrated.camera = c.camera;
  calibrated.exposure = c.exposure;
  calibrated.gyro_bias_rad_s = c.gyro_bias_rad_s;
  nlohmann::json centre;
  if (options.calibration.targets.rotation_centre) {
    try {
      centre = CalibrateRotationCentre(blurred, log, calibrated);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {  // the rotation centre stays as given
      centre = {{"applied", false}, {"skipped", e.what()}};
    }
  }
  PhotoResult result = DeblurPhoto(blurred, log, calibrated);
  const Eigen::Vector3d& b = c.gyro_bias_rad_s;
  const Eigen::Vector3d& eb = c.estimated_gyro_bias_rad_s;
  const Eigen::Vector3d& lb = c.summary.log_bias;
  result.report["calibration"] = {{"time_offset_s", c.camera.time_offset_ns * 1e-9},
                                  {"gyro_bias_rad_s", {b.x(), b.y(), b.z()}},
                                  {"readout_s", c.exposure.readout_ns * 1e-9},
                                  {"confidence", c.confidence},
                                  {"applied", c.applied},
                                  {"decision", c.summary.decision},
                                  {"calibrated", options.calibration.targets.ToString()},
                                  {"estimate",
                                   {{"time_offset_s", c.estimated_time_offset_ns * 1e-9},
                                    {"gyro_bias_rad_s", {eb.x(), eb.y(), eb.z()}},
                                    {"readout_s", c.estimated_readout_ns * 1e-9}}},
                                  {"evaluations", c.summary.evaluations},
                                  {"patches", c.summary.patches},
                                  {"log_bias",
                                   {{"rad_s", {lb.x(), lb.y(), lb.z()}},
                                    {"searched", c.summary.log_bias_searched},
                                    {"chosen", c.summary.log_bias_chosen}}},
                                  {"valley_shift_s", c.summary.valley_shift_ms * 1e-3},
                                  {"reblur_cost_change", c.summary.reblur_cost_change}};
  AddUncertainty(c.summary, result.report["calibration"]);
  result.report["seconds"]["calibration"] = c.summary.seconds;
  if (!centre.is_null()) result.report["calibration"]["rotation_centre"] = centre;
  return result;
}
}  // namespace

namespace {
// The bias from sensor fusion (motion/orientation_filter.h), then the photo deblurred with it.
PhotoResult DeblurFused(const cv::Mat& blurred, const ImuLog& log, const PhotoOptions& options) {
  PhotoOptions fused = options;
  fused.fuse_gyro_bias = false;
  const int64_t start_imu_ns = options.exposure.start_ns - options.camera.time_offset_ns;
  const OrientationTrack track = FuseOrientation(log, options.fusion);
  fused.gyro_bias_rad_s = track.BiasAt(start_imu_ns);
  PhotoResult result = DeblurPhoto(blurred, log, fused);
  const Eigen::Vector3d& b = fused.gyro_bias_rad_s;
  result.report["gyro_bias"] = {{"source", "sensor fusion (complementary filter)"},
                                {"rad_s", {b.x(), b.y(), b.z()}},
                                {"accelerometer_corrections", track.corrected_samples},
                                {"magnetometer", !log.mag_ut().empty()}};
  return result;
}

// The kernels restored with, refined from the photo (calib/kernel_refinement.h). Refinement
// never ends a job: where it fails the gyro's kernels stay, and a warning says why.
nlohmann::json RefineRestorationField(const cv::Mat& blurred, const CameraMotion& motion,
                                      const PhotoOptions& options, KernelField& restore_field,
                                      std::vector<std::string>& warnings) {
  try {
    const KernelRefinementResult r = RefineKernelField(
        blurred, motion, options.camera, options.exposure, restore_field, options.refinement);
    restore_field = r.field;
    return {{"tiles", r.summary.tiles},
            {"refined", r.summary.refined},
            {"regions", r.summary.regions},
            {"weight_change", r.summary.weight_change},
            {"mean_cost_change", r.summary.mean_cost_change}};
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    warnings.push_back(std::string("refinement skipped (") + e.what() +
                       "): restored with the gyro's kernels");
    return {{"applied", false}, {"skipped", e.what()}};
  }
}

// The guard's decision before restoring (guard/guard.h): a blur too small to restore, or a
// log that does not explain the photo, leaves the input as it is. Returns the report's entry;
// `restore` says whether to restore.
nlohmann::json DecideGuard(const cv::Mat& blurred, const ImuLog& log, const PhotoOptions& options,
                           const KernelField& field, StageTimer& timer, bool* restore) {
  *restore = false;
  if (GuardSkips(field, options.guard)) return SkippedReport(field, options.guard);
  LogConsistency consistency;
  if (options.guard.enabled && options.guard.check_log) {
    timer.Start("guard");
    consistency = CheckLogConsistency(blurred, log, options.camera, options.exposure,
                                      options.gyro_bias_rad_s, options.guard.log);
  }
  if (consistency.measured && !consistency.consistent) return KeptInputReport(field, consistency);
  *restore = true;
  return DeblurredReport(field, consistency, options.guard);
}

struct Restoration {
  nlohmann::json faces, low_light;  // the report's entries (null where not run)
};

// Restores `blurred` into result.latent: the deconvolution, then the faces (found in the
// blurred photo while it restores, on the core the restoration leaves idle at times), then the
// low-light denoising of what the deconvolution left.
Restoration Restore(const cv::Mat& blurred, const KernelField& restore_field,
                    double model_error_sigma, const PhotoOptions& options, StageTimer& timer,
                    PhotoResult& result) {
  timer.Start("restore");
  DeconvOptions deconv = options.deconv;
  deconv.progress = options.progress;
  deconv.model_error_sigma = model_error_sigma;
  std::future<std::vector<Face>> blurred_faces = std::async(std::launch::async, [&] {
    return FacesNeeded(options.faces) ? DetectFaces(blurred, options.faces.detection)
                                      : std::vector<Face>{};
  });
  DeconvResult restored = DeconvolveField(blurred, restore_field, deconv);
  result.deconv = restored.summary;
  result.latent = std::move(restored.latent);
  Restoration r;
  if (options.faces.enabled) {
    timer.Start("faces");
    FaceAdaptiveResult faces = AdaptFaces(blurred, result.latent, blurred_faces.get(),
                                          restore_field, result.deconv.noise_sigma, options.faces);
    result.latent = std::move(faces.latent);
    r.faces = faces.Report();
  }
  timer.Start("low_light");
  const LowLightResult low_light =
      DenoiseResidual(result.latent, result.deconv.noise_sigma, options.low_light);
  result.latent = low_light.latent;
  r.low_light = {{"applied", low_light.applied},
                 {"input_noise_sigma", result.deconv.noise_sigma},
                 {"residual_noise_code_values", low_light.residual_noise},
                 {"strength", low_light.strength}};
  return r;
}

// Rule 3 (guard/ghost_check.h): the regions where the restoration ghosts keep the input.
void KeepInputWhereGhosts(const cv::Mat& blurred, const PhotoOptions& options, StageTimer& timer,
                          PhotoResult& result, nlohmann::json& guard) {
  timer.Start("ghost_check");
  const GhostCheck check = CheckGhosts(blurred, result.latent, result.field, options.guard.ghosts);
  AddGhostCheck(check, options.guard.ghosts, guard);
  if (check.AllKept()) {
    result.latent = blurred.clone();
    result.restored = false;
  } else if (check.regions_kept > 0) {
    BlendWithInput(blurred, check.deblurred_weight, result.latent);
  }
}
}  // namespace

PhotoResult DeblurPhoto(const cv::Mat& blurred, const ImuLog& log, const PhotoOptions& options) {
  Require(blurred.cols == options.camera.width && blurred.rows == options.camera.height,
          "photo size differs from the camera's (use CameraForImage)");
  options.deconv.Validate();  // before the guard may decide to restore nothing
  if (options.fuse_gyro_bias) return DeblurFused(blurred, log, options);
  if (options.calibrate) return DeblurCalibrated(blurred, log, options);
  StageTimer timer;
  PhotoResult result;
  timer.Start("kernels");
  ReportProgress(options.progress, "kernels", 0);
  TranslationSummary translation;
  const CameraMotion motion = PhotoMotion(log, options, &translation);
  result.field = BuildKernelField(motion, options.camera, options.exposure, options.kernels);
  const RestorationTolerance coarse = CoarseRestorationTolerance(result.field, options);
  KernelField restore_field = RestorationField(motion, result.field, options, coarse);
  ReportProgress(options.progress, "kernels", 1);
  result.warnings = log.Gaps();
  nlohmann::json refinement;
  if (options.refine) {
    timer.Start("refinement");
    refinement = RefineRestorationField(blurred, motion, options, restore_field, result.warnings);
  }
  bool restore = false;
  nlohmann::json guard = DecideGuard(blurred, log, options, result.field, timer, &restore);
  Restoration restoration;
  result.restored = restore;
  if (restore) {
    restoration = Restore(blurred, restore_field, RestorationModelErrorSigma(coarse, options),
                          options, timer, result);
    if (options.guard.enabled) KeepInputWhereGhosts(blurred, options, timer, result, guard);
  } else {
    result.latent = blurred.clone();
  }
  timer.Stop();
  const DeconvSummary& d = result.deconv;
  result.report = {{"kernels", DescribeKernelField(result.field)},
                   {"method", restore ? MethodName(d.method) : "none"},
                   {"restore_grid", {restore_field.tiles_x(), restore_field.tiles_y()}},
                   {"parameters",
                    {{"noise_sigma", d.noise_sigma},
                     {"model_error_sigma", d.model_error_sigma},
                     {"regularization", d.regularization},
                     {"iterations", d.iterations},
                     {"windows", d.windows}}},
                   {"guard", guard},
                   {"seconds", timer.seconds()},
                   {"warnings", result.warnings}};
  result.report["translation"] = DescribeTranslation(translation);
  if (options.refine) result.report["refinement"] = refinement;
  if (!restoration.faces.is_null()) result.report["faces"] = restoration.faces;
  if (!restoration.low_light.is_null()) result.report["low_light"] = restoration.low_light;
  return result;
}

}  // namespace unshake
