// The blur simulator: DESIGN.md's physics, directly. Each row is exposed over its own window;
// at dense sub-sample times the latent is warped by q(t) and the views are averaged in linear
// light; then noise. (8-bit quantization happens when the result is written.) With camera
// translation (docs/translation.md) each pixel also moves with the scene depth it sees.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct SimulateOptions {
  double noise_sigma = 0;  // Gaussian, in linear light
  uint64_t seed = 0;
  double max_step_px = 0.25;  // largest motion between consecutive sub-samples
  void Validate() const;
};

// `latent` is linear CV_32FC1/3 of the camera's size; outside the frame it is replicated.
cv::Mat SimulateBlur(const cv::Mat& latent, const CameraMotion& motion, const Camera& camera,
                     const Exposure& exposure, const SimulateOptions& options = {});

// How many sub-samples SimulateBlur uses.
int SimulationSubsamples(const CameraMotion& motion, const Camera& camera, const Exposure& exposure,
                         double max_step_px);

}  // namespace unshake
