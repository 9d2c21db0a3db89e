// The image motion the gyro cannot see (GyroDVD's decomposed model): optical flow between
// neighbouring frames minus the flow the gyro's rotation predicts between them is the parallax
// of the camera's translation. Divided by the time between the frames it is a velocity in px/s,
// which the video kernels spread linearly over each frame's exposure (video_kernels.h).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/motion/camera_motion.h"
#include "unshake/sensor/camera.h"

namespace unshake {

struct FlowTranslationOptions {
  // Flow runs on frames shrunk by this factor: the translation is smooth, and at 640x360 a
  // half-size DIS flow takes a few milliseconds.
  int flow_downscale = 2;
  // A flow vector is trusted where following it forward and back returns within this (px, full
  // size) and the frame has texture there.
  double max_round_trip_px = 1.0;
  double min_gradient = 4;  // mean |∇| (8-bit units) over the flow's 5x5 neighbourhood
  // A tile with fewer trusted vectors than this fraction takes the frame's median over its flows.
  double min_trusted_fraction = 0.15;
  // Velocities that move the image less than this over the exposure are left out (the gyro
  // explains the flow there).
  double min_exposure_shift_px = 0.25;

  void Validate() const;
};

// The flow between two neighbouring frames, both ways, at the flow's scale (CV_32FC2, in
// pixels of the shrunk frames): a(p) = b(p + forward(p)), b(p) = a(p + backward(p)).
struct PairFlow {
  cv::Mat forward, backward;
  cv::Mat trusted_a, trusted_b;  // CV_8U masks of round-trip consistent, textured vectors
  int downscale = 1;
};

// `grey_a`, `grey_b`: CV_8UC1 frames of the camera's size (sRGB-coded luminance).
PairFlow ComputePairFlow(const cv::Mat& grey_a, const cv::Mat& grey_b,
                         const FlowTranslationOptions& options);

// The translation velocity of one frame on a grid of tiles, in px/s (full size): per tile the
// median of the trusted residual flow, divided by the time to the neighbour.
struct TranslationField {
  int tiles_x = 0, tiles_y = 0;
  std::vector<Eigen::Vector2d> velocity_px_s;             // row-major
  std::vector<double> trusted_fraction;                   // per tile, of the flow vectors it covers
  Eigen::Vector2d median_px_s = Eigen::Vector2d::Zero();  // over all trusted vectors

  const Eigen::Vector2d& at(int tx, int ty) const { return velocity_px_s[ty * tiles_x + tx]; }
  double MaxSpeedPxS() const;
};

// The residual velocity field of the frame exposed over `self` from its flow `to_neighbour`
// (self -> neighbour, with its trust mask) towards the frame exposed over `neighbour`.
// `motion` must cover both exposures.
TranslationField ResidualVelocity(const cv::Mat& to_neighbour, const cv::Mat& trusted,
                                  int downscale, const CameraMotion& motion, const Camera& camera,
                                  const Exposure& self, const Exposure& neighbour, int tiles_x,
                                  int tiles_y);

// One field from the frame's fields towards its neighbours (one or two), each tile weighted by
// its trust; tiles trusted too little take the median, and speeds that move the image less than
// `min_exposure_shift_px` over `exposure_ns` become zero.
TranslationField CombineVelocities(const std::vector<TranslationField>& fields, int64_t exposure_ns,
                                   const FlowTranslationOptions& options);

}  // namespace unshake
