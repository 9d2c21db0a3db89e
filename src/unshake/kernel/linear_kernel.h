// The blur kernel of a uniform linear motion (a robot's side camera sliding along a wall) for
// a shutter timeline: a plain exposure (a box) or a flutter code (the open chops laid along
// the motion). The latent frame is the view at the middle of the capture window.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unshake/kernel/flutter_code.h"

namespace unshake {

// When the shutter is open during one frame's capture window.
struct ShutterTimeline {
  std::vector<uint8_t> code;  // empty: a plain exposure
  int64_t chop_ns = 0;        // coded: length of one chop
  int64_t exposure_ns = 0;    // plain: exposure time

  static ShutterTimeline Plain(int64_t exposure_ns);
  static ShutterTimeline Coded(const FlutterCode& code, int64_t chop_ns);

  bool coded() const { return !code.empty(); }
  // Start of the first chop to the end of the last (the plain exposure itself).
  int64_t window_ns() const;
  // Total open time.
  int64_t open_ns() const;
  // Open intervals relative to the middle of the capture window, ns: [begin, end) pairs.
  std::vector<std::pair<int64_t, int64_t>> OpenIntervalsNs() const;
  std::string Describe() const;
  void Validate() const;
};

struct LinearKernelOptions {
  double max_step_px = 0.05;  // largest motion between consecutive trajectory samples
  void Validate() const;
};

// The kernel (B = L ⊛ k, odd square size, sum 1, centre = the latent's reference time, the
// middle of the capture window) of an image translating by `velocity_px_s` (image content
// moves by +v·t) while `shutter` is open.
cv::Mat LinearKernel(const Eigen::Vector2d& velocity_px_s, const ShutterTimeline& shutter,
                     const LinearKernelOptions& options = {});

// Blur extent along the motion over the capture window, px.
double LinearBlurLengthPx(const Eigen::Vector2d& velocity_px_s, const ShutterTimeline& shutter);

}  // namespace unshake
