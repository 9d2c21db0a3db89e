#include "unshake/calib/reblur_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "unshake/calib/edge_patches.h"
#include "unshake/calib/nelder_mead.h"
#include "unshake/kernel/psf.h"
#include "unshake/kernel/trajectory.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"

namespace unshake {

void ReblurFitOptions::Validate() const {
  Require(patches >= 1, "reblur fit: patches must be at least 1");
  Require(max_kernel_px >= 8, "reblur fit: max_kernel_px must be at least 8");
  Require(alternations >= 1, "reblur fit: alternations must be at least 1");
  Require(latent_prior_scale > 0, "reblur fit: latent_prior_scale must be positive");
  Require(evaluations >= 5, "reblur fit: evaluations must be at least 5");
  Require(max_offset_change_ns >= 0, "reblur fit: max_offset_change_ns must not be negative");
}

namespace {

// The extent (px) of the largest kernel among the frame's centre and corners.
double LargestKernelPx(const CameraMotion& motion, const Camera& camera, const Exposure& exposure) {
  double largest = 0;
  const double w = camera.width - 1, h = camera.height - 1;
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(w / 2, h / 2), Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
        Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    largest = std::max(largest, DenseTrajectory(motion, camera, exposure, p, 0.5).SpanPx());
  }
  return largest;
}

struct Patch {
  cv::Mat blurred;  // CV_32FC1, the working scale
  Eigen::Vector2d centre;
  // Subtracted from every candidate's displacements: the start's mean displacement.
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  cv::Mat latent;
  int margin = 0;  // the data term ignores this rim (the kernel reaches past the patch)
};

// ∇ of (a − b) over the interior, summed squares per pixel.
double GradientResidual(const cv::Mat& a, const cv::Mat& b, int margin) {
  const cv::Rect inner(margin, margin, a.cols - 2 * margin, a.rows - 2 * margin);
  cv::Mat r = a(inner) - b(inner);
  double sum = 0;
  for (int y = 0; y + 1 < r.rows; ++y) {
    const float* row = r.ptr<float>(y);
    const float* next = r.ptr<float>(y + 1);
    for (int x = 0; x + 1 < r.cols; ++x) {
      const double gx = row[x + 1] - row[x], gy = next[x] - row[x];
      sum += gx * gx + gy * gy;
    }
  }
  return sum / std::max(1, (r.rows - 1) * (r.cols - 1));
}

}  // namespace

ReblurFitResult FitByReblur(const cv::Mat& blurred, const ImuLog& log, const Camera& camera,
                            const Exposure& exposure, const MotionParameters& start,
                            const ReblurFitOptions& options) {
  options.Validate();
  ReblurFitResult result;
  result.parameters = start;
  Exposure start_exposure = exposure;
  const std::optional<CameraMotion> start_motion = MotionForParameters(log, start_exposure, start);
  if (!start_motion) return result;
  const double blur = LargestKernelPx(*start_motion, camera, start_exposure);
  const double scale = std::min(1.0, options.max_kernel_px / std::max(1.0, blur));
  const int long_side = std::max(camera.width, camera.height);

  const WorkingPhoto photo = MakeWorkingPhoto(
      blurred, camera, std::max(32, static_cast<int>(std::lround(long_side * scale))));
  result.scale = photo.scale;
  const double sigma = std::max(1e-4, EstimateNoiseSigma(photo.grey));

  // The blur measures' choice of patches (calib/edge_patches.h), at 1% clipped pixels at most.
  const int side =
      PatchSide(std::clamp(2 * static_cast<int>(std::ceil(1.75 * blur * scale + 16)), 64, 256),
                photo.grey.size());
  cv::Mat gx, gy;
  ForwardDifferences(photo.grey, gx, gy);
  std::vector<Patch> patches;
  for (const EdgePatch& e : ChooseEdgePatches(photo.grey, gx, gy, side, options.patches, 0.01)) {
    Patch p;
    p.blurred = photo.grey(e.rect).clone();
    p.centre = e.centre;
    patches.push_back(p);
  }
  result.patches = static_cast<int>(patches.size());
  if (patches.empty()) return result;

  // The kernels of `parameters` at the patches (empty where the log does not cover them).
  auto kernels = [&](const MotionParameters& parameters) {
    std::vector<cv::Mat> out(patches.size());
    Exposure e = exposure;
    const std::optional<CameraMotion> motion = MotionForParameters(log, e, parameters);
    if (!motion) return out;
    for (std::size_t i = 0; i < patches.size(); ++i) {
      Trajectory t = DenseTrajectory(*motion, photo.camera, e, patches[i].centre, 0.25);
      t.ShiftBy(patches[i].shift);
      out[i] = RasterizePsf(t);
    }
    return out;
  };
  {  // The start's mean displacement is every candidate's origin: a latent then stays aligned.
    Exposure e = exposure;
    const std::optional<CameraMotion> motion = MotionForParameters(log, e, start);
    for (Patch& p : patches)
      p.shift = DenseTrajectory(*motion, photo.camera, e, p.centre, 0.25).MeanPx();
  }
  const std::vector<cv::Mat> start_kernels = kernels(start);
  const int reach_px = 4;  // what the searched ranges may add to a kernel's half-size
  for (std::size_t i = 0; i < patches.size(); ++i) {
    patches[i].margin =
        std::min(start_kernels[i].rows / 2 + reach_px, patches[i].blurred.rows / 2 - 8);
  }

  DeconvOptions deconv;
  deconv.method = DeconvMethod::kHl;
  deconv.noise_sigma = sigma;
  deconv.hl_polish = 0;
  deconv.regularization =
      options.latent_prior_scale / AutoHyperLaplacianWeight(sigma, KernelField());
  auto deblur_patches = [&](const MotionParameters& parameters) {
    const std::vector<cv::Mat> k = kernels(parameters);
#pragma omp parallel for schedule(dynamic) num_threads(2)
    for (std::size_t i = 0; i < patches.size(); ++i) {
      patches[i].latent = Deconvolve(patches[i].blurred, k[i], deconv).latent;
    }
  };
  auto cost = [&](const MotionParameters& parameters) {
    const std::vector<cv::Mat> k = kernels(parameters);
    std::vector<double> c(patches.size(), std::numeric_limits<double>::infinity());
#pragma omp parallel for schedule(dynamic) num_threads(2)
    for (std::size_t i = 0; i < patches.size(); ++i) {
      if (k[i].empty() || k[i].rows / 2 > patches[i].margin) continue;
      cv::Mat flipped, reblurred;
      cv::flip(k[i], flipped, -1);  // filter2D correlates
      cv::filter2D(patches[i].latent, reblurred, CV_32F, flipped, cv::Point(-1, -1), 0,
                   cv::BORDER_REPLICATE);
      c[i] = GradientResidual(reblurred, patches[i].blurred, patches[i].margin);
    }
    double sum = 0;
    for (double v : c) sum += v;
    return sum / (patches.size() * sigma * sigma);
  };

  // x = [offset change (ms)], relative to `start`.
  const double max_offset_change_ms = options.max_offset_change_ns / 1e6;
  auto unpack = [&](const std::vector<double>& x) {
    MotionParameters p = start;
    p.time_offset_ns += std::llround(x[0] * 1e6);
    return p;
  };
  auto in_range = [&](const std::vector<double>& x) {
    return !(std::fabs(x[0]) > max_offset_change_ms);
  };
  std::vector<double> x = {0}, step = {0.5};
  for (int a = 0; a < options.alternations; ++a) {
    deblur_patches(unpack(x));
    double value = 0;
    x = NelderMead(
        [&](const std::vector<double>& v) {
          return in_range(v) ? cost(unpack(v)) : std::numeric_limits<double>::infinity();
        },
        x, step, options.evaluations, &value, &result.evaluations);
    for (double& s : step) s *= 0.5;
  }
  result.parameters = unpack(x);
  deblur_patches(result.parameters);
  result.cost_end = cost(result.parameters);
  result.cost_start = cost(start);
  return result;
}

}  // namespace unshake
