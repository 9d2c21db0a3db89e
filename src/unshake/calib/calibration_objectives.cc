#include "unshake/calib/calibration_objectives.h"

#include <algorithm>
#include <stdexcept>

#include "unshake/kernel/trajectory.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/util/errors.h"

namespace unshake {

void CalibrationObjectivesOptions::Validate() const {
  Require(coarse_long_side_px >= 64 && fine_long_side_px >= 64,
          "calibration working sizes must be at least 64 px");
  Require(patches >= 1, "patches must be at least 1");
  Require(min_patch_px >= 16, "min_patch_px must be at least 16");
  Require(spectrum_bands >= 1, "spectrum_bands must be at least 1");
  Require(vote_patches >= 0, "vote_patches must not be negative");
}

namespace {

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

double LargestBlurPx(const ImuLog& log, const Camera& camera, const Exposure& exposure,
                     const SearchSpace& space) {
  const int64_t range = space.offset_range_ns;
  double blur_px = 0;
  for (int64_t d = -range; d <= range; d += std::max<int64_t>(space.step_ns, 10'000'000)) {
    MotionParameters p = space.given;
    p.time_offset_ns += d;
    blur_px = std::max(blur_px, BlurExtentPx(log, camera, exposure, p));
  }
  return std::max(blur_px, BlurExtentPx(log, camera, exposure, space.given));
}

CalibrationObjectives::CalibrationObjectives(const cv::Mat& blurred, const ImuLog& log,
                                             const Camera& camera, const Exposure& exposure,
                                             double blur_px,
                                             const CalibrationObjectivesOptions& options)
    : blurred_(&blurred), log_(&log), camera_(camera), exposure_(exposure), options_(options) {
  const int long_side = std::max(camera.width, camera.height);
  // Enough resolution that the blur stays visible at the coarse scale.
  const int coarse_side = std::min(
      long_side,
      std::max(options.coarse_long_side_px,
               static_cast<int>(long_side * std::min(1.0, 10.0 / std::max(1.0, blur_px)))));
  const int fine_side = std::min(long_side, std::max(options.fine_long_side_px, coarse_side));
  BlurObjectiveOptions o;
  o.measure = options.measure;
  o.patches = options.patches;
  o.spectrum_bands = options.spectrum_bands;
  o.min_patch_px = options.min_patch_px;
  o.expected_blur_px = blur_px;
  o.max_long_side_px = coarse_side;
  Own(std::make_unique<BlurObjective>(blurred, log, camera, exposure, o), &coarse_);
  if (options.hybrid_basins && options.measure != BlurMeasure::kDeconvSparsity) {
    BlurObjectiveOptions s = o;
    s.measure = BlurMeasure::kDeconvSparsity;
    Own(std::make_unique<BlurObjective>(blurred, log, camera, exposure, s), &second_);
  }
  o.max_long_side_px = fine_side;
  fine_options_ = o;
  if (fine_side != coarse_side) {
    Own(std::make_unique<BlurObjective>(blurred, log, camera, exposure, o), &fine_);
  } else {
    fine_ = std::make_unique<CountedObjective>(coarse_->objective(), &evaluations_);
  }
}

const CountedObjective& CalibrationObjectives::Own(std::unique_ptr<BlurObjective> objective,
                                                   std::unique_ptr<CountedObjective>* slot) {
  *slot = std::make_unique<CountedObjective>(*objective, &evaluations_);
  owned_.push_back(std::move(objective));
  return **slot;
}

void CalibrationObjectives::BuildVoters() {
  const BlurObjective& fine = fine_->objective();
  const bool fine_is_coarse = &fine == &coarse_->objective();
  const bool own_check_patches =
      options_.vote_patches > 0 && options_.vote_patches != options_.patches;
  // The coarse second opinion serves as the check where it is at the fine scale already.
  if (!second_ || !fine_is_coarse || own_check_patches) {
    BlurObjectiveOptions o = fine_options_;
    o.measure = BlurMeasure::kDeconvSparsity;
    if (own_check_patches) {
      o.patches = options_.vote_patches;
      o.patch_px = fine.patch_px();
    }
    Own(std::make_unique<BlurObjective>(*blurred_, *log_, camera_, exposure_, o), &check_);
  } else {
    check_ = std::make_unique<CountedObjective>(second_->objective(), &evaluations_);
  }
  BlurObjectiveOptions a = fine_options_;
  a.measure = BlurMeasure::kAutocorrelationPeak;
  a.patches = 2 * options_.patches;
  a.patch_px = std::min(512, 2 * fine.patch_px());
  Own(std::make_unique<BlurObjective>(*blurred_, *log_, camera_, exposure_, a), &autocorrelation_);
}

const CountedObjective& CalibrationObjectives::SparsityOn(int patches) {
  if (patches <= 0 || patches == check_->objective().patches()) return *check_;
  std::unique_ptr<CountedObjective>& slot = sparsity_by_patches_[patches];
  if (!slot) {
    BlurObjectiveOptions o = fine_options_;
    o.measure = BlurMeasure::kDeconvSparsity;
    o.patches = patches;
    o.patch_px = fine_->objective().patch_px();
    Own(std::make_unique<BlurObjective>(*blurred_, *log_, camera_, exposure_, o), &slot);
  }
  return *slot;
}

}  // namespace unshake
