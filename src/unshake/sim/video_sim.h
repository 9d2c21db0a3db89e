// A video simulator with known truth: a camera that walks past a textured plane while it turns
// (a gyro's rotation), with a rolling shutter. Rendered by ray casting the plane at dense times
// of every row's exposure, not through the kernel code, so that it checks the video kernels
// (rotation from the gyro plus the translation the gyro cannot see) independently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct WalkingClipOptions {
  int frames = 10;
  double frame_rate_hz = 30;
  double exposure_s = 0.02;
  double first_exposure_start_s = 0;  // camera clock
  // The camera centre moves with this world velocity (x right, y down, z forward at the first
  // frame), plus a vertical bob of `bob_amplitude_m` at `bob_frequency_hz` (a walker's steps).
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d(1.5, 0, 0);
  double bob_amplitude_m = 0.01;
  double bob_frequency_hz = 2;
  double plane_depth_m = 2.75;  // the fronto-parallel plane z = depth (world axes)
  double noise_sigma = 0;       // Gaussian, linear light
  uint64_t seed = 0;
  double max_step_px = 0.3;  // largest image motion between rendering sub-samples

  void Validate() const;
};

struct SimulatedFrame {
  cv::Mat blurred;  // linear, rolling shutter, noise (not quantized)
  cv::Mat sharp;    // the latent: the global-shutter view at the exposure's reference time
  Exposure exposure;
};

// The camera centre in world axes at camera time t (metres).
Eigen::Vector3d WalkingPosition(const WalkingClipOptions& options, int64_t t_ns);

// Renders the clip. `texture` (linear CV_32FC1/3) is the plane's pattern, mirrored to tile the
// plane, one texel per pixel at the plane's depth; `rotation` gives R(t) on the camera clock
// and must cover every exposure.
std::vector<SimulatedFrame> SimulateWalkingClip(const cv::Mat& texture,
                                                const CameraMotion& rotation, const Camera& camera,
                                                const WalkingClipOptions& options);

}  // namespace unshake
