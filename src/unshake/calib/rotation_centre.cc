#include "unshake/calib/rotation_centre.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "unshake/calib/edge_patches.h"
#include "unshake/image/fft.h"
#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

void RotationCentreOptions::Validate() const {
  Require(max_long_side_px >= 64, "rotation centre: max_long_side_px must be at least 64");
  Require(patches >= 1, "rotation centre: patches must be at least 1");
  Require(patch_px == 0 || patch_px >= 32, "rotation centre: patch_px must be 0 or at least 32");
  Require(spectrum_bands >= 1, "rotation centre: spectrum_bands must be at least 1");
  Require(min_z < 0 && max_z > 0 && min_z > -5 && max_z < 1,
          "rotation centre: need -5 < min_z < 0 < max_z < 1");
  Require(max_lateral >= 0 && max_lateral < 5, "rotation centre: max_lateral must be in [0, 5)");
  Require(grid_step > 0 && grid_step <= max_z - min_z,
          "rotation centre: grid_step must be in (0, max_z - min_z]");
  Require(max_evaluations >= 10, "rotation centre: max_evaluations must be at least 10");
}

CameraMotion WithPivotOverDepth(const CameraMotion& motion,
                                const Eigen::Vector3d& pivot_over_depth) {
  CameraMotion m = motion;
  m.SetTranslation(CameraTranslation::AboutPivot(pivot_over_depth), SceneDepth::Constant(1.0));
  return m;
}

namespace {

struct Patch {
  cv::Mat grey;
  Eigen::Vector2d centre;  // working scale
};

// Trajectories at the patch centres (working scale), not centred, at the same 64 times.
std::vector<Trajectory> Trajectories(const CameraMotion& motion, const Camera& camera,
                                     const Exposure& exposure, const std::vector<Patch>& patches) {
  std::vector<Trajectory> out;
  for (const Patch& p : patches)
    out.push_back(PixelTrajectory(motion, camera, exposure, p.centre, 64));
  return out;
}

}  // namespace

RotationCentreEstimate EstimateRotationCentre(const cv::Mat& blurred, const CameraMotion& motion,
                                              const Camera& camera, const Exposure& exposure,
                                              const RotationCentreOptions& options) {
  options.Validate();
  camera.Validate();
  exposure.Validate();
  Require(blurred.type() == CV_32FC1 || blurred.type() == CV_32FC3,
          "rotation centre needs a linear CV_32FC1 or CV_32FC3 photo");
  Require(blurred.cols == camera.width && blurred.rows == camera.height,
          "photo size differs from the camera's");
  const WorkingPhoto photo = MakeWorkingPhoto(blurred, camera, options.max_long_side_px);
  const cv::Mat& work = photo.grey;
  const double scale = photo.scale;
  const Camera& cam = photo.camera;
  const double sigma = std::max(1e-4, EstimateNoiseSigma(work));

  // Patch side from the largest rotation-only blur at the corners, with room for the swing.
  double blur = 0;
  for (double x : {0.0, work.cols - 1.0}) {
    for (double y : {0.0, work.rows - 1.0}) {
      blur = std::max(blur, 2 * DenseTrajectory(motion, cam, exposure, {x, y}, 0.5).MaxExtentPx());
    }
  }
  int n = options.patch_px;
  if (n == 0)
    n = std::clamp(FastFftSize(static_cast<int>(std::ceil(2.5 * blur * (1 - options.min_z)))), 64,
                   256);
  n = PatchSide(n, work.size());

  // Edge-rich patches (central differences here: the choice this estimate was measured with).
  cv::Mat gx, gy;
  cv::Sobel(work, gx, CV_32F, 1, 0, 1);
  cv::Sobel(work, gy, CV_32F, 0, 1, 1);
  std::vector<Patch> patches;
  for (const EdgePatch& e : ChooseEdgePatches(work, gx, gy, n, options.patches, 0.01)) {
    patches.push_back({work(e.rect).clone(), e.centre});
  }
  Require(!patches.empty(), "the photo is too small to estimate the rotation centre from");

  RotationCentreEstimate estimate;
  estimate.patches = static_cast<int>(patches.size());
  auto cost = [&](const Eigen::Vector3d& s) {
    ++estimate.evaluations;
    const CameraMotion m = WithPivotOverDepth(motion, s);
    double total = 0;
    for (const Patch& p : patches) {
      Trajectory t = DenseTrajectory(m, cam, exposure, p.centre, 0.25);
      t.ShiftBy(t.MeanPx());  // no measure sees a shift
      const cv::Mat kernel = RasterizePsf(t);
      if (kernel.rows > n) return std::numeric_limits<double>::infinity();
      total += PatchBlurCost(p.grey, kernel, options.measure, sigma, options.spectrum_bands);
    }
    return total / patches.size();
  };

  // The z component on a grid (it scales the blur: the cost has one clear basin), then a
  // coordinate search with shrinking steps over the components asked for.
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  estimate.cost_rotation_only = cost(best);
  double best_cost = estimate.cost_rotation_only;
  const int low = static_cast<int>(std::ceil(options.min_z / options.grid_step - 1e-9));
  const int high = static_cast<int>(std::floor(options.max_z / options.grid_step + 1e-9));
  for (int i = low; i <= high; ++i) {
    if (i == 0) continue;
    const Eigen::Vector3d s(0, 0, i * options.grid_step);
    const double v = cost(s);
    if (v < best_cost) best_cost = v, best = s;
  }
  const int axes = options.lateral ? 3 : 1;
  for (double step = options.grid_step; step >= options.grid_step / 16; step /= 2) {
    bool moved = true;
    while (moved && estimate.evaluations < options.max_evaluations) {
      moved = false;
      for (int k = 0; k < axes && estimate.evaluations < options.max_evaluations; ++k) {
        const int axis = options.lateral ? k : 2;
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d s = best;
          s[axis] += sign * step;
          if (axis == 2)
            s[axis] = std::clamp(s[axis], options.min_z, options.max_z);
          else
            s[axis] = std::clamp(s[axis], -options.max_lateral, options.max_lateral);
          if (s == best) continue;
          const double v = cost(s);
          if (v < best_cost) {
            best_cost = v, best = s, moved = true;
            break;
          }
        }
      }
    }
  }
  estimate.pivot_over_depth = best;
  estimate.cost = best_cost;
  const std::vector<Trajectory> before = Trajectories(motion, cam, exposure, patches);
  const std::vector<Trajectory> after =
      Trajectories(WithPivotOverDepth(motion, best), cam, exposure, patches);
  for (std::size_t i = 0; i < patches.size(); ++i) {
    for (std::size_t j = 0; j < before[i].displacement_px.size(); ++j) {
      estimate.kernel_change_px =
          std::max(estimate.kernel_change_px,
                   (before[i].displacement_px[j] - after[i].displacement_px[j]).norm() / scale);
    }
  }
  return estimate;
}

}  // namespace unshake
