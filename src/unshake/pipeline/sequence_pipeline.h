// The robot side-camera job: a sequence of frames of a wall sliding past, the frame interval
// and the shutter timing -> inter-frame velocity, the linear (plain or coded) blur kernel, the
// camera's yaw relative to the wall, deblurred frames, and a report.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unshake/kernel/linear_kernel.h"
#include "unshake/motion/template_matching.h"
#include "unshake/restore/linear_blur.h"
#include "unshake/util/progress.h"

namespace unshake {

enum class YawMode {
  kFixed,  // yaw_deg as given (0: the camera faces the wall)
  kAuto,   // per frame: predicted from earlier frames (constant rate), searched within
           // ±yaw_search_deg for the rectification whose patches move uniformly (a slant makes
           // the near side move faster), ties broken by the least gradient energy (ringing)
           // of the deblurred frame
};

// The longest exposure window, in frame intervals (SequenceOptions::Validate).
constexpr double kMaxExposureWindowIntervals = 10;

struct SequenceOptions {
  double frame_interval_s = 0;
  ShutterTimeline shutter = ShutterTimeline::Plain(1);
  YawMode yaw_mode = YawMode::kFixed;
  double yaw_deg = 0;         // kFixed: the yaw; kAuto: the first prediction
  double yaw_search_deg = 5;  // kAuto: searched within ± this of the prediction
  double yaw_step_deg = 0.5;  // kAuto: finest step of the search
  double focal_px = 0;        // for the yaw homography; 0: the frame width
  int border_neighbours = 3;  // frames on each side that fill a frame's surroundings
  VelocityOptions velocity;
  // deblur.iterations = 0 is the real-time direct solve; `unshake sequence` uses 80 (the
  // border-aware refinement, docs/robot.md).
  LinearDeblurOptions deblur;
  ProgressCallback progress;  // "motion" per frame (yaw auto), "restore" per frame
  void Validate() const;
};

struct SequenceFrameReport {
  double yaw_deg = 0;
  double gradient_energy = 0;  // of the deblurred frame (the yaw search's criterion)
  double noise_sigma = 0;
  double regularization = 0;
  double observed_border_fraction = 0;
};

struct SequenceResult {
  std::vector<cv::Mat> deblurred;  // linear, each the input's size and channels
  VelocityEstimate velocity;
  cv::Mat kernel;
  double blur_length_px = 0;
  std::vector<SequenceFrameReport> frames;
  std::map<std::string, double> seconds;  // per stage
  std::string summary;
  nlohmann::json report;  // the command's report
};

// Deblurs a sequence of linear CV_32FC1/3 frames of one size (at least two).
SequenceResult DeblurSequence(const std::vector<cv::Mat>& frames, const SequenceOptions& options);

// H = K R(θ) K⁻¹ for a yaw θ about the camera's y axis: maps camera pixels to the
// fronto-parallel (rectified) view. K has focal `focal_px` and the frame's centre.
cv::Matx33d YawRectification(double yaw_deg, double focal_px, cv::Size frame_size);

}  // namespace unshake
