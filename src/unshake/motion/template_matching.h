// Inter-frame motion of a camera sliding along a wall, by template matching: a distinctive
// patch (the largest summed Sobel gradient magnitude among random candidates) is found in the
// next frame by normalized cross-correlation, first along the horizontal, then by a local 2-D
// search; the peak is refined to sub-pixel precision; ambiguous or textureless matches are
// rejected; a constant-velocity model combines the frame pairs of a sequence robustly.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace unshake {

struct TemplateMatchOptions {
  int patch_size_px = 64;  // side of the square template
  int candidates = 96;     // random candidate positions per frame
  int patches = 4;         // best candidates matched per pair (spread over the frame)
  uint64_t seed = 1;
  int max_shift_px = 0;         // horizontal search range; 0: the whole frame width
  int vertical_search_px = 12;  // radius of the 2-D local search around the horizontal peak
  double min_ncc = 0.6;         // reject weaker peaks
  double min_peak_ratio = 1.5;  // (1 - runner-up NCC + 0.01) / (1 - best NCC + 0.01), the
                                // runner-up being the best peak away from the main one
  double min_texture = 0.004;   // mean gradient magnitude per pixel of a patch (images in [0,1])
  bool refine = true;           // refine the NCC peak by ECC (Lucas–Kanade-type) alignment
  int refine_iterations = 50;   // at most, per patch
  void Validate() const;
};

// One template matched from frame a into frame b.
struct PatchMatch {
  cv::Point origin_px;                    // top-left of the template in frame a
  Eigen::Vector2d displacement_px{0, 0};  // content moved by this from a to b
  double ncc = 0;
  double peak_ratio = 0;
  double texture = 0;
  bool accepted = false;
  std::string reason;  // why it was rejected
};

struct PairDisplacement {
  Eigen::Vector2d displacement_px{0, 0};  // median of the accepted patches
  std::vector<PatchMatch> matches;
  int accepted = 0;
  bool valid() const { return accepted > 0; }
  std::string summary;
};

// The displacement of image content from frame a to frame b (b(p) ≈ a(p - d)). Gray or colour
// CV_32F (or 8-bit) frames of one size.
PairDisplacement MatchFramePair(const cv::Mat& a, const cv::Mat& b,
                                const TemplateMatchOptions& options = {});

struct VelocityOptions {
  TemplateMatchOptions matching;
  int max_gap = 2;           // also match frames k and k+2 (constant velocity)
  double outlier_px = 0.75;  // residual (per frame of gap) beyond which a pair is an outlier
  void Validate() const;
};

struct VelocityEstimate {
  Eigen::Vector2d velocity_px_s{0, 0};
  Eigen::Vector2d displacement_per_frame_px{0, 0};
  struct Pair {
    int first = 0, second = 0;
    PairDisplacement match;
    bool inlier = false;
  };
  std::vector<Pair> pairs;
  int inliers = 0;
  double rms_residual_px = 0;
  std::string summary;
};

// Velocity of the content over a sequence taken `frame_interval_s` apart, px/s. Throws
// std::invalid_argument with fewer than two frames or when no pair could be matched.
VelocityEstimate EstimateSequenceVelocity(const std::vector<cv::Mat>& frames,
                                          double frame_interval_s,
                                          const VelocityOptions& options = {});

}  // namespace unshake
