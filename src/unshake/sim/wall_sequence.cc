#include "unshake/sim/wall_sequence.h"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/util/errors.h"

namespace unshake {

void WallSequenceOptions::Validate() const {
  Require(frame_width >= 16 && frame_height >= 16, "wall sequence: frames must be at least 16 px");
  Require(frames >= 1, "wall sequence: need at least one frame");
  Require(std::isfinite(frame_interval_s) && frame_interval_s > 0,
          "wall sequence: frame interval must be positive");
  Require(velocity_px_s.allFinite(), "wall sequence: velocity must be finite");
  shutter.Validate();
  Require(wall_scale > 0, "wall sequence: wall scale must be positive");
  Require(noise_sigma >= 0 && noise_sigma < 0.5, "wall sequence: noise sigma must be in [0, 0.5)");
  Require(max_step_px > 0 && max_step_px <= 1, "wall sequence: max step must be in (0, 1]");
  Require(std::abs(yaw_deg) < 45 && std::isfinite(yaw_rate_deg_s),
          "wall sequence: yaw must be within ±45°");
  Require(focal_px >= 0, "wall sequence: focal length must be >= 0");
}

namespace {

// Homography from fronto-parallel frame coordinates to the yawed camera's: H = K R K⁻¹ maps a
// camera ray to the rectified one; the camera sees the rectified image through its inverse.
cv::Mat YawHomography(double yaw_deg, double focal_px, cv::Size size) {
  const double t = yaw_deg * std::numbers::pi / 180;
  const double cx = (size.width - 1) / 2.0, cy = (size.height - 1) / 2.0;
  cv::Matx33d K(focal_px, 0, cx, 0, focal_px, cy, 0, 0, 1);
  cv::Matx33d R(std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t));
  return cv::Mat(K * R * K.inv());
}

// Exact rendering of horizontal motion: each row of the wall is upsampled by `s` in x (cubic),
// a pixel integrates its area (s fine samples), and the motion sweeps the fine grid one sample
// at a time, so sums over time and area are differences of double prefix sums. `starts` holds,
// per open run, the fine-grid start positions [u0, u1) of pixel 0's area (the others follow
// at +s per pixel). Returns the frame (fw x fh) from wall rows y0 .. y0 + fh - 1.
cv::Mat RenderRows(const cv::Mat& wall, int y0, int fw, int fh, int s,
                   const std::vector<std::pair<int64_t, int64_t>>& runs) {
  const int nch = wall.channels();
  cv::Mat out(fh, fw, wall.type());
  std::vector<double> G, Hs;
  int64_t count = 0;
  for (const auto& [u0, u1] : runs) {
    count += u1 - u0;
    Require(u0 >= 0 && u1 + static_cast<int64_t>(fw) * s <= static_cast<int64_t>(wall.cols) * s,
            "wall sequence: a view leaves the wall");
  }
  for (int y = 0; y < fh; ++y) {
    cv::Mat row = wall.row(y0 + y), fine;
    cv::resize(row, fine, cv::Size(wall.cols * s, 1), 0, 0, cv::INTER_CUBIC);
    const int n = fine.cols;
    for (int c = 0; c < nch; ++c) {
      // G[i] = Σ_{j<i} F[j], Hs[i] = Σ_{j<i} G[j]
      G.assign(n + 1, 0.0);
      Hs.assign(n + 2, 0.0);
      const float* f = fine.ptr<float>(0);
      for (int i = 0; i < n; ++i) G[i + 1] = G[i] + std::max(0.0f, f[i * nch + c]);
      for (int i = 0; i <= n; ++i) Hs[i + 1] = Hs[i] + G[i];
      float* o = out.ptr<float>(y);
      for (int x = 0; x < fw; ++x) {
        double sum = 0;
        for (const auto& [u0, u1] : runs) {
          const int64_t a = u0 + static_cast<int64_t>(x) * s, b = u1 + static_cast<int64_t>(x) * s;
          if (b <= a) continue;
          // Σ_{u=a}^{b-1} (G[u+s] - G[u]) = (Hs[b+s] - Hs[a+s]) - (Hs[b] - Hs[a])
          sum += (Hs[b + s] - Hs[a + s]) - (Hs[b] - Hs[a]);
        }
        o[x * nch + c] = static_cast<float>(sum / (static_cast<double>(count) * s));
      }
    }
  }
  return out;
}

}  // namespace

WallSequence SimulateWallSequence(const cv::Mat& wall_in, const WallSequenceOptions& o) {
  o.Validate();
  Require(wall_in.type() == CV_32FC1 || wall_in.type() == CV_32FC3,
          "wall sequence: the wall must be CV_32FC1 or CV_32FC3");
  cv::Mat wall = wall_in;
  if (o.wall_scale != 1.0) {
    cv::resize(wall_in, wall, cv::Size(), o.wall_scale, o.wall_scale,
               o.wall_scale > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    wall = cv::max(wall, 0.0);
  }
  const double window_s = o.shutter.window_ns() * 1e-9;
  // The wall point seen by frame pixel p at time t is p + origin - v t, with t the time since
  // frame 0's capture window opened. Place the origin so that every view stays on the wall.
  const double t_end = (o.frames - 1) * o.frame_interval_s + window_s;
  const Eigen::Vector2d span0 = -o.velocity_px_s * 0.0, span1 = -o.velocity_px_s * t_end;
  const Eigen::Vector2d lo = span0.cwiseMin(span1), hi = span0.cwiseMax(span1);
  // A yawed view sees a wider part of the fronto-parallel plane: leave room for it.
  const int slack = o.yaw_deg != 0 || o.yaw_rate_deg_s != 0 ? o.frame_width / 4 : 2;
  const double need_w = hi.x() - lo.x() + o.frame_width + 2 * slack;
  const double need_h = hi.y() - lo.y() + o.frame_height + 2 * slack;
  // (+2: the exact renderer's cubic upsampling and pixel areas reach half a pixel further.)
  if (need_w + 2 > wall.cols || need_h > wall.rows) {
    throw std::invalid_argument("wall sequence: the wall (" + std::to_string(wall.cols) + "x" +
                                std::to_string(wall.rows) + " px) is too small for the sequence (" +
                                std::to_string(static_cast<int>(std::ceil(need_w))) + "x" +
                                std::to_string(static_cast<int>(std::ceil(need_h))) + " px)");
  }
  const Eigen::Vector2d origin(std::floor((wall.cols - need_w) / 2) + slack - lo.x(),
                               std::floor((wall.rows - need_h) / 2) + slack - lo.y());
  const double focal = o.focal_px > 0 ? o.focal_px : o.frame_width;
  const int fw = o.frame_width + 2 * slack, fh = o.frame_height + 2 * slack;  // fronto view

  // The fronto-parallel view (with slack around it) at time t.
  auto view = [&](double t_s) {
    const Eigen::Vector2d o_t = origin - o.velocity_px_s * t_s;
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, o_t.x() - slack, 0, 1, o_t.y() - slack);
    cv::Mat out;
    cv::warpAffine(wall, out, m, cv::Size(fw, fh), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    return out;
  };
  // The camera's image of a fronto view, for the frame's yaw.
  auto camera = [&](const cv::Mat& fronto, double yaw_deg) {
    const cv::Rect inner(slack, slack, o.frame_width, o.frame_height);
    if (yaw_deg == 0) return cv::Mat(fronto(inner).clone());
    const cv::Mat H = YawHomography(yaw_deg, focal, {o.frame_width, o.frame_height});
    // The camera pixel p sees the rectified pixel H p; the fronto view is offset by slack.
    cv::Mat shift = (cv::Mat_<double>(3, 3) << 1, 0, slack, 0, 1, slack, 0, 0, 1);
    cv::Mat map = shift * H;
    cv::Mat out;
    cv::warpPerspective(fronto, out, map, {o.frame_width, o.frame_height},
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    return out;
  };

  WallSequence seq;
  seq.kernel = LinearKernel(o.velocity_px_s, o.shutter);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<float> gauss(0.0f, static_cast<float>(o.noise_sigma));
  const double speed = o.velocity_px_s.norm();
  const double w_half = window_s / 2;
  // Exact path: horizontal motion on integer wall rows (the common case); otherwise dense
  // sub-steps of bilinear warps.
  const int s = 8;
  const bool exact = o.velocity_px_s.y() == 0 && origin.y() == std::floor(origin.y());
  auto fine_runs = [&](double t0, const std::vector<std::pair<int64_t, int64_t>>& intervals) {
    // Fine start of pixel 0's area (wall x = origin - slack - v t - 0.5) over each interval.
    std::vector<std::pair<int64_t, int64_t>> runs;
    for (const auto& [b_ns, e_ns] : intervals) {
      const double ta = t0 + w_half + b_ns * 1e-9, tb = t0 + w_half + e_ns * 1e-9;
      const double ua = s * (origin.x() - slack - o.velocity_px_s.x() * ta - 0.5);
      const double ub = s * (origin.x() - slack - o.velocity_px_s.x() * tb - 0.5);
      int64_t lo = std::llround(std::min(ua, ub)), hi = std::llround(std::max(ua, ub));
      if (hi == lo) hi = lo + 1;  // no motion: one position
      runs.push_back({lo, hi});
    }
    return runs;
  };
  const int row0 = static_cast<int>(origin.y()) - slack;
  for (int k = 0; k < o.frames; ++k) {
    const double t0 = k * o.frame_interval_s;
    const double yaw = o.yaw_deg + o.yaw_rate_deg_s * (t0 + w_half);
    cv::Mat blurred_fronto, sharp_fronto;
    if (exact) {
      blurred_fronto =
          RenderRows(wall, row0, fw, fh, s, fine_runs(t0, o.shutter.OpenIntervalsNs()));
      // The sharp view: one fine position at the middle of the window.
      const double um = s * (origin.x() - slack - o.velocity_px_s.x() * (t0 + w_half) - 0.5);
      const int64_t u = std::llround(um);
      sharp_fronto = RenderRows(wall, row0, fw, fh, s, {{u, u + 1}});
      seq.blurred.push_back(cv::Mat());
      seq.sharp.push_back(camera(sharp_fronto, yaw));
    } else {
      cv::Mat sum = cv::Mat::zeros(fh, fw, wall.type());
      double total = 0;
      for (const auto& [b_ns, e_ns] : o.shutter.OpenIntervalsNs()) {
        const double d = (e_ns - b_ns) * 1e-9;
        const int steps = std::max(1, static_cast<int>(std::ceil(speed * d / o.max_step_px)));
        for (int i = 0; i < steps; ++i) {
          const double t = t0 + w_half + b_ns * 1e-9 + (i + 0.5) * d / steps;
          cv::accumulate(view(t), sum);
          total += 1;
        }
      }
      blurred_fronto = sum / total;
      seq.blurred.push_back(cv::Mat());
      seq.sharp.push_back(camera(view(t0 + w_half), yaw));
    }
    cv::Mat blurred = camera(blurred_fronto, yaw);
    if (o.noise_sigma > 0) {
      cv::Mat noise(blurred.size(), blurred.type());
      float* p = noise.ptr<float>(0);
      for (std::size_t i = 0; i < noise.total() * noise.channels(); ++i) p[i] = gauss(rng);
      blurred += noise;
    }
    if (o.quantize) {
      cv::Mat code;
      EncodeForWriting(blurred, {.bit_depth = 8}).convertTo(code, CV_32F, 1.0 / 255);
      blurred = SrgbToLinear(code);
    } else {
      blurred = cv::min(cv::max(blurred, 0.0), 1.0);
    }
    seq.blurred.back() = blurred;
    seq.yaw_deg.push_back(yaw);
  }
  return seq;
}

}  // namespace unshake
