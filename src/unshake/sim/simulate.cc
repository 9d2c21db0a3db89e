#include "unshake/sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "unshake/kernel/trajectory.h"
#include "unshake/util/errors.h"

namespace unshake {

void SimulateOptions::Validate() const {
  Require(noise_sigma >= 0 && noise_sigma < 0.5, "simulate: noise sigma must be in [0, 0.5)");
  Require(max_step_px > 0 && max_step_px <= 1, "simulate: sub-sample step must be in (0, 1] px");
}

int SimulationSubsamples(const CameraMotion& motion, const Camera& camera, const Exposure& exposure,
                         double max_step_px) {
  constexpr int kProbe = 64;
  // Rotation moves the image most at corners and edges; with a depth grid the nearest part of
  // the scene can be anywhere, so translation probes a finer grid.
  const int probes = motion.has_translation() ? 9 : 3;
  double step = 0;
  for (int j = 0; j < probes; ++j) {
    const double y = (camera.height - 1.0) * j / (probes - 1);
    for (int i = 0; i < probes; ++i) {
      const double x = (camera.width - 1.0) * i / (probes - 1);
      step = std::max(step, PixelTrajectory(motion, camera, exposure, {x, y}, kProbe).MaxStepPx());
    }
  }
  return std::clamp(static_cast<int>(std::ceil(kProbe * step / max_step_px * 1.1)), kProbe,
                    1 << 15);
}

cv::Mat SimulateBlur(const cv::Mat& latent, const CameraMotion& motion, const Camera& camera,
                     const Exposure& exposure, const SimulateOptions& options) {
  options.Validate();
  camera.Validate();
  exposure.Validate();
  Require(latent.type() == CV_32FC1 || latent.type() == CV_32FC3,
          "simulate needs a CV_32FC1 or CV_32FC3 image");
  Require(latent.cols == camera.width && latent.rows == camera.height,
          "simulate: image size " + std::to_string(latent.cols) + "x" +
              std::to_string(latent.rows) + " differs from the camera's " +
              std::to_string(camera.width) + "x" + std::to_string(camera.height));
  const int n = SimulationSubsamples(motion, camera, exposure, options.max_step_px);
  const int ch = latent.channels();
  const int w = latent.cols, h = latent.rows;
  cv::Mat out(latent.size(), latent.type());
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < h; ++y) {
    std::vector<double> acc(static_cast<std::size_t>(w) * ch, 0.0);
    // The kernels' own warps (trajectory.h), so that both describe the same physics; each pixel
    // sees the scene at the depth there.
    const std::vector<RowWarp> warps = RowWarps(motion, camera, exposure, y, n);
    std::vector<double> inverse_depth(w);
    for (int x = 0; x < w; ++x) inverse_depth[x] = WarpInverseDepth(motion, camera, {x, y});
    // Through a lens each pixel is undistorted once, not at every sub-sample.
    std::vector<Eigen::Vector3d> lens_ray_px;
    if (!camera.lens.is_pinhole()) {
      for (int x = 0; x < w; ++x) lens_ray_px.push_back(RowWarp::LensRayPx(camera, {x, y}));
    }
    for (int j = 0; j < n; ++j) {
      for (int x = 0; x < w; ++x) {
        const Eigen::Vector2d q = lens_ray_px.empty()
                                      ? warps[j].Apply({x, y}, inverse_depth[x])
                                      : warps[j].ApplyToLensRay(lens_ray_px[x], inverse_depth[x]);
        const double qx = std::clamp(q.x(), 0.0, w - 1.0);
        const double qy = std::clamp(q.y(), 0.0, h - 1.0);
        const int x0 = std::min(static_cast<int>(qx), w - 2 < 0 ? 0 : w - 2);
        const int y0 = std::min(static_cast<int>(qy), h - 2 < 0 ? 0 : h - 2);
        const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
        const double ax = qx - x0, ay = qy - y0;
        const float* r0 = latent.ptr<float>(y0);
        const float* r1 = latent.ptr<float>(y1);
        double* a = acc.data() + static_cast<std::size_t>(x) * ch;
        for (int c = 0; c < ch; ++c) {
          a[c] += (1 - ay) * ((1 - ax) * r0[x0 * ch + c] + ax * r0[x1 * ch + c]) +
                  ay * ((1 - ax) * r1[x0 * ch + c] + ax * r1[x1 * ch + c]);
        }
      }
    }
    float* dst = out.ptr<float>(y);
    for (std::size_t i = 0; i < acc.size(); ++i) dst[i] = static_cast<float>(acc[i] / n);
  }
  if (options.noise_sigma > 0) {
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(options.noise_sigma));
    for (int y = 0; y < h; ++y) {
      float* row = out.ptr<float>(y);
      for (int i = 0; i < w * ch; ++i) row[i] += noise(rng);
    }
  }
  return out;
}

}  // namespace unshake
