// Simulated robot side-camera sequences: a textured wall (a real photo) slides past the camera
// at a constant image velocity while the shutter is open (a plain exposure or a flutter code);
// blur is averaged in linear light at dense sub-steps, then seeded noise and 8-bit sRGB
// quantization. Optionally the camera is yawed relative to the wall (a slanted wall): each
// frame is then the fronto-parallel frame seen through H = K R(θ) K⁻¹.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/kernel/linear_kernel.h"

namespace unshake {

struct WallSequenceOptions {
  int frame_width = 640;
  int frame_height = 480;
  int frames = 6;
  double frame_interval_s = 1.0 / 30;
  Eigen::Vector2d velocity_px_s{900, 0};  // of the image content (fronto-parallel view)
  ShutterTimeline shutter = ShutterTimeline::Plain(26'000'000);
  double wall_scale = 1.0;     // the photo is resized by this before use
  double noise_sigma = 0.002;  // Gaussian, linear light, before quantization
  bool quantize = true;        // 8-bit sRGB round trip
  uint64_t seed = 1;
  double max_step_px = 0.2;   // largest motion between sub-steps
  double yaw_deg = 0;         // camera yaw relative to the wall
  double yaw_rate_deg_s = 0;  // constant change of the yaw over the sequence
  double focal_px = 0;        // for the yaw; 0: frame width (about 53° field of view)
  void Validate() const;
};

struct WallSequence {
  std::vector<cv::Mat> blurred;  // linear CV_32F, the photo's channel count
  std::vector<cv::Mat> sharp;    // the view at the middle of each capture window
  std::vector<double> yaw_deg;   // per frame
  cv::Mat kernel;                // the fronto-parallel blur kernel (exact)
};

// `wall` is a linear CV_32FC1/3 photo; throws std::invalid_argument when the sequence does not
// fit on it (make the frames smaller, the sequence shorter, or wall_scale larger).
WallSequence SimulateWallSequence(const cv::Mat& wall, const WallSequenceOptions& options);

}  // namespace unshake
