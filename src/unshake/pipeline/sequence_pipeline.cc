#include "unshake/pipeline/sequence_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"
#include "unshake/util/timer.h"

namespace unshake {

void SequenceOptions::Validate() const {
  Require(std::isfinite(frame_interval_s) && frame_interval_s > 0,
          "sequence: the frame interval must be positive");
  shutter.Validate();
  // The blur is the frame-to-frame motion times window / interval: a window of many intervals is
  // a unit mix-up (ms typed as s), and its kernels would outgrow any frame. The robot captures
  // use up to 3.1 intervals (Raskar's 52 ms code at 60 fps).
  const double window_intervals = shutter.window_ns() * 1e-9 / frame_interval_s;
  if (!(window_intervals <= kMaxExposureWindowIntervals)) {
    char what[200];
    std::snprintf(what, sizeof what,
                  "sequence: the exposure window (%s) is %.3g frame intervals long; it must be at "
                  "most %.0f",
                  shutter.Describe().c_str(), window_intervals, kMaxExposureWindowIntervals);
    throw std::invalid_argument(what);
  }
  Require(std::isfinite(yaw_deg) && std::abs(yaw_deg) < 45, "sequence: yaw must be within ±45°");
  Require(yaw_search_deg >= 0 && yaw_search_deg <= 20, "sequence: yaw search must be in [0, 20]°");
  Require(yaw_step_deg > 0 && yaw_step_deg <= 5, "sequence: yaw step must be in (0, 5]°");
  Require(focal_px >= 0 && std::isfinite(focal_px), "sequence: focal length must be >= 0");
  Require(border_neighbours >= 0 && border_neighbours <= 8,
          "sequence: border neighbours must be in [0, 8]");
  velocity.Validate();
  deblur.Validate();
}

cv::Matx33d YawRectification(double yaw_deg, double focal_px, cv::Size frame_size) {
  const double t = yaw_deg * std::numbers::pi / 180;
  const double cx = (frame_size.width - 1) / 2.0, cy = (frame_size.height - 1) / 2.0;
  const cv::Matx33d K(focal_px, 0, cx, 0, focal_px, cy, 0, 0, 1);
  const cv::Matx33d R(std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t));
  return K * R * K.inv();
}

namespace {

struct Context {
  const std::vector<cv::Mat>* frames;
  const SequenceOptions* options;
  cv::Size size;
  double focal_px;
  double noise_sigma;
};

cv::Mat Rectify(const cv::Mat& frame, double yaw_deg, const Context& ctx) {
  if (yaw_deg == 0) return frame;
  cv::Mat out;
  cv::warpPerspective(frame, out, cv::Mat(YawRectification(yaw_deg, ctx.focal_px, ctx.size)),
                      ctx.size, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

// The rectified result seen by the camera again; where it has nothing, the input frame.
cv::Mat Unrectify(const cv::Mat& rectified, const cv::Mat& input, double yaw_deg,
                  const Context& ctx) {
  if (yaw_deg == 0) return rectified;
  const cv::Mat H(YawRectification(yaw_deg, ctx.focal_px, ctx.size));
  cv::Mat out, valid;
  cv::warpPerspective(rectified, out, H, ctx.size, cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT);
  cv::warpPerspective(cv::Mat(ctx.size, CV_8U, cv::Scalar(255)), valid, H, ctx.size,
                      cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
  input.copyTo(out, valid == 0);
  return out;
}

// Mean squared gradient of a frame's luminance over its central part (ringing raises it).
double GradientEnergy(const cv::Mat& image) {
  cv::Mat g = image;
  if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  const cv::Rect inner(g.cols / 10, g.rows / 10, g.cols - g.cols / 5, g.rows - g.rows / 5);
  cv::Mat gx, gy;
  cv::Sobel(g(inner), gx, CV_32F, 1, 0, 1);
  cv::Sobel(g(inner), gy, CV_32F, 0, 1, 1);
  return (cv::mean(gx.mul(gx))[0] + cv::mean(gy.mul(gy))[0]);
}

// Frame k's canvas: the frame itself, and around it what its neighbours saw there (content
// moves by u px per frame), nearest neighbours first.
void BuildCanvas(const std::vector<cv::Mat>& rect, int k, const Eigen::Vector2d& u,
                 const LinearDeblurrer& deblurrer, int neighbours, cv::Mat& canvas, cv::Mat& mask) {
  const cv::Size cs = deblurrer.canvas_size();
  const cv::Rect fr = deblurrer.frame_rect();
  canvas = cv::Mat::zeros(cs, rect[k].type());
  mask = cv::Mat::zeros(cs, CV_8U);
  rect[k].copyTo(canvas(fr));
  mask(fr).setTo(255);
  const int n = static_cast<int>(rect.size());
  const int W = fr.width, H = fr.height;
  for (int step = 1; step <= neighbours; ++step) {
    for (int j : {k - step, k + step}) {
      if (j < 0 || j >= n) continue;
      const Eigen::Vector2d d = (j - k) * u;
      // Canvas pixel c is frame k's pixel c - tl, seen in frame j at c - tl + d; keep the
      // canvas pixels whose sample lies inside frame j (one pixel in, for the cubic).
      const int x0 = std::max(0, static_cast<int>(std::ceil(fr.x - d.x() + 1)));
      const int x1 = std::min(cs.width, static_cast<int>(std::floor(fr.x - d.x() + W - 2)) + 1);
      const int y0 = std::max(0, static_cast<int>(std::ceil(fr.y - d.y() + 1)));
      const int y1 = std::min(cs.height, static_cast<int>(std::floor(fr.y - d.y() + H - 2)) + 1);
      if (x1 <= x0 || y1 <= y0) continue;
      const cv::Rect valid(x0, y0, x1 - x0, y1 - y0);
      cv::Mat need = mask(valid) == 0;
      if (cv::countNonZero(need) == 0) continue;
      const cv::Mat M =
          (cv::Mat_<double>(2, 3) << 1, 0, x0 - fr.x + d.x(), 0, 1, y0 - fr.y + d.y());
      cv::Mat warped;
      cv::warpAffine(rect[j], warped, M, valid.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
      warped.copyTo(canvas(valid), need);
      mask(valid).setTo(255, need);
    }
  }
}

struct YawTrial {
  double yaw_deg = 0;
  double energy = 0;     // gradient energy of the deblurred frame
  double spread_px = 0;  // how much the patches' displacements differ (0 on a fronto wall)
  Eigen::Vector2d u{0, 0};
  bool valid = false;
};

// Deblurs frame k as if the camera were yawed by `yaw_deg`, from its pair with a neighbour
// (no borders from other frames: this is only for comparing yaws).
YawTrial TryYaw(const Context& ctx, int k, double yaw_deg) {
  const auto& frames = *ctx.frames;
  const int j = k + 1 < static_cast<int>(frames.size()) ? k + 1 : k - 1;
  YawTrial t;
  t.yaw_deg = yaw_deg;
  const cv::Mat a = Rectify(frames[k], yaw_deg, ctx), b = Rectify(frames[j], yaw_deg, ctx);
  TemplateMatchOptions m = ctx.options->velocity.matching;
  m.patches = std::max(m.patches, 8);  // spread over the frame: a slant shows as disagreement
  m.candidates = std::max(m.candidates, 200);
  const PairDisplacement pd = MatchFramePair(a, b, m);
  if (pd.accepted < 3) return t;
  // A slanted wall moves faster on its near side: the patches' horizontal displacements then
  // grow across the frame. Their slope over the patch positions, times the frame width.
  double sx = 0, sd = 0, sxx = 0, sxd = 0, cnt = 0;
  for (const auto& pm : pd.matches) {
    if (!pm.accepted) continue;
    const double x = pm.origin_px.x, d = pm.displacement_px.x();
    sx += x;
    sd += d;
    sxx += x * x;
    sxd += x * d;
    cnt += 1;
  }
  const double var = sxx / cnt - (sx / cnt) * (sx / cnt);
  t.spread_px = var > 0 ? std::abs((sxd / cnt - sx / cnt * sd / cnt) / var) * ctx.size.width : 0;
  t.u = pd.displacement_px / (j - k);
  const cv::Mat kernel = LinearKernel(t.u / ctx.options->frame_interval_s, ctx.options->shutter);
  LinearDeblurOptions dopt = ctx.options->deblur;
  dopt.noise_sigma = ctx.noise_sigma;
  const LinearDeblurrer deblurrer(ctx.size, kernel, dopt);
  t.energy = GradientEnergy(Unrectify(deblurrer.Deblur(a).latent, frames[k], yaw_deg, ctx));
  t.valid = true;
  return t;
}

YawTrial SearchYaw(const Context& ctx, int k, double predicted_deg) {
  const SequenceOptions& o = *ctx.options;
  YawTrial best;
  auto consider = [&](double yaw) {
    if (std::abs(yaw) >= 45) return;
    const YawTrial t = TryYaw(ctx, k, yaw);
    // The uniform motion of a fronto-parallel view first; ringing (energy) among equals.
    const bool better = !best.valid || t.spread_px < best.spread_px - 0.05 ||
                        (std::abs(t.spread_px - best.spread_px) <= 0.05 && t.energy < best.energy);
    if (t.valid && better) best = t;
  };
  // Coarse: 1° (or the step, if coarser) over the window; then halve around the best.
  double step = std::max(1.0, o.yaw_step_deg);
  for (double y = -o.yaw_search_deg; y <= o.yaw_search_deg + 1e-9; y += step)
    consider(predicted_deg + y);
  while (best.valid && step > o.yaw_step_deg + 1e-9) {
    step = std::max(step / 2, o.yaw_step_deg);
    const double centre = best.yaw_deg;
    consider(centre - step);
    consider(centre + step);
  }
  Require(best.valid, "sequence: no yaw in the search window gave a frame match");
  return best;
}

nlohmann::json Vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

// One noise level for the sequence: the given one, or the median of the frames' estimates.
double SequenceNoiseSigma(const std::vector<cv::Mat>& frames, const SequenceOptions& options) {
  if (options.deblur.noise_sigma >= 0) return options.deblur.noise_sigma;
  const int n = static_cast<int>(frames.size());
  std::vector<double> s;
  for (const cv::Mat& f : frames) s.push_back(EstimateNoiseSigma(f));
  std::nth_element(s.begin(), s.begin() + n / 2, s.end());
  return s[n / 2];
}

// Yaw per frame and the per-frame displacement in the rectified view.
struct FrameMotion {
  std::vector<double> yaw_deg;
  std::vector<Eigen::Vector2d> u_px;
};

// YawMode::kAuto: each frame's yaw searched around the constant-angular-velocity prediction,
// and the sequence's velocity the median of the frames' displacements (robust to a bad pair).
FrameMotion TrackYaw(const Context& ctx, VelocityEstimate& velocity) {
  const SequenceOptions& options = *ctx.options;
  const int n = static_cast<int>(ctx.frames->size());
  FrameMotion motion{std::vector<double>(n, options.yaw_deg), std::vector<Eigen::Vector2d>(n)};
  std::vector<double>& yaw = motion.yaw_deg;
  for (int k = 0; k < n; ++k) {
    // Constant angular velocity from the two previous choices.
    double predicted = options.yaw_deg;
    if (k >= 2)
      predicted = 2 * yaw[k - 1] - yaw[k - 2];
    else if (k == 1)
      predicted = yaw[0];
    const YawTrial t = SearchYaw(ctx, k, predicted);
    yaw[k] = t.yaw_deg;
    motion.u_px[k] = t.u;
    ReportProgress(options.progress, "motion", (k + 1.0) / n);
  }
  std::vector<double> ux, uy;
  for (const auto& v : motion.u_px) {
    ux.push_back(v.x());
    uy.push_back(v.y());
  }
  std::nth_element(ux.begin(), ux.begin() + n / 2, ux.end());
  std::nth_element(uy.begin(), uy.begin() + n / 2, uy.end());
  velocity.displacement_per_frame_px = {ux[n / 2], uy[n / 2]};
  velocity.velocity_px_s = velocity.displacement_per_frame_px / options.frame_interval_s;
  velocity.summary = "per-frame matches in the rectified views (yaw auto)";
  return motion;
}

// YawMode::kFixed: one yaw, and the constant velocity fitted to the rectified frames' pairs.
FrameMotion FixedYawMotion(const Context& ctx, VelocityEstimate& velocity) {
  const SequenceOptions& options = *ctx.options;
  const int n = static_cast<int>(ctx.frames->size());
  FrameMotion motion{std::vector<double>(n, options.yaw_deg), std::vector<Eigen::Vector2d>(n)};
  std::vector<cv::Mat> rect;
  for (const cv::Mat& f : *ctx.frames) rect.push_back(Rectify(f, options.yaw_deg, ctx));
  velocity = EstimateSequenceVelocity(rect, options.frame_interval_s, options.velocity);
  std::fill(motion.u_px.begin(), motion.u_px.end(), velocity.displacement_per_frame_px);
  return motion;
}

// Every frame deblurred on its canvas (borders filled from its neighbours) and seen by the
// camera again, into result.deblurred and result.frames. With a fixed yaw every frame shares one
// deblurrer and one set of rectified frames; with yaw auto each frame has its own.
void RestoreFrames(const Context& ctx, const FrameMotion& motion, SequenceResult& result) {
  const std::vector<cv::Mat>& frames = *ctx.frames;
  const SequenceOptions& options = *ctx.options;
  const int n = static_cast<int>(frames.size());
  const std::vector<double>& yaw = motion.yaw_deg;
  const std::vector<Eigen::Vector2d>& u = motion.u_px;
  LinearDeblurOptions dopt = options.deblur;
  dopt.noise_sigma = ctx.noise_sigma;
  const bool uniform = options.yaw_mode == YawMode::kFixed;
  std::unique_ptr<LinearDeblurrer> shared;
  std::vector<cv::Mat> rect_fixed;
  if (uniform) {
    shared = std::make_unique<LinearDeblurrer>(ctx.size, result.kernel, dopt);
    for (const cv::Mat& f : frames) rect_fixed.push_back(Rectify(f, options.yaw_deg, ctx));
  }
  result.frames.resize(n);
  result.deblurred.resize(n);
  for (int k = 0; k < n; ++k) {
    std::unique_ptr<LinearDeblurrer> own;
    std::vector<cv::Mat> rect_own;
    const LinearDeblurrer* deblurrer = shared.get();
    const std::vector<cv::Mat>* rect = &rect_fixed;
    if (!uniform) {
      own = std::make_unique<LinearDeblurrer>(
          ctx.size, LinearKernel(u[k] / options.frame_interval_s, options.shutter), dopt);
      deblurrer = own.get();
      // Only the neighbours that can fill the borders need rectifying.
      for (int j = 0; j < n; ++j) {
        rect_own.push_back(std::abs(j - k) <= options.border_neighbours
                               ? Rectify(frames[j], yaw[k], ctx)
                               : frames[j]);
      }
      rect = &rect_own;
    }
    cv::Mat canvas, mask;
    BuildCanvas(*rect, k, u[k], *deblurrer, options.border_neighbours, canvas, mask);
    const LinearDeblurResult r = deblurrer->DeblurCanvas(canvas, mask);
    result.deblurred[k] = Unrectify(r.latent, frames[k], yaw[k], ctx);
    SequenceFrameReport& fr = result.frames[k];
    fr.yaw_deg = yaw[k];
    fr.noise_sigma = r.summary.noise_sigma;
    fr.regularization = r.summary.regularization;
    fr.observed_border_fraction = r.summary.observed_border_fraction;
    fr.gradient_energy = GradientEnergy(result.deblurred[k]);
    ReportProgress(options.progress, "restore", (k + 1.0) / n);
  }
}

// The JSON report of a finished sequence (docs/robot.md's fields).
nlohmann::json SequenceReport(const SequenceResult& result, const Context& ctx) {
  const SequenceOptions& options = *ctx.options;
  nlohmann::json j;
  j["frames"] = static_cast<int>(ctx.frames->size());
  j["frame_interval_s"] = options.frame_interval_s;
  j["velocity_px_s"] = Vec(result.velocity.velocity_px_s);
  j["displacement_per_frame_px"] = Vec(result.velocity.displacement_per_frame_px);
  j["velocity_summary"] = result.velocity.summary;
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : result.velocity.pairs) {
    pairs.push_back({{"first", p.first},
                     {"second", p.second},
                     {"displacement_px", Vec(p.match.displacement_px)},
                     {"patches_agreeing", p.match.accepted},
                     {"inlier", p.inlier}});
  }
  j["pairs"] = pairs;
  j["shutter"] = {{"description", options.shutter.Describe()},
                  {"coded", options.shutter.coded()},
                  {"window_s", options.shutter.window_ns() * 1e-9},
                  {"open_s", options.shutter.open_ns() * 1e-9}};
  if (options.shutter.coded()) {
    std::string bits;
    for (uint8_t b : options.shutter.code) bits += b ? '1' : '0';
    j["shutter"]["code"] = bits;
    j["shutter"]["chop_s"] = options.shutter.chop_ns * 1e-9;
  }
  j["kernel"] = {{"width", result.kernel.cols},
                 {"height", result.kernel.rows},
                 {"blur_length_px", result.blur_length_px}};
  j["yaw"] = {{"mode", options.yaw_mode == YawMode::kAuto ? "auto" : "fixed"},
              {"focal_px", ctx.focal_px}};
  j["noise_sigma"] = ctx.noise_sigma;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const auto& f : result.frames) {
    per_frame.push_back({{"yaw_deg", f.yaw_deg},
                         {"gradient_energy", f.gradient_energy},
                         {"regularization", f.regularization},
                         {"observed_border_fraction", f.observed_border_fraction}});
  }
  j["per_frame"] = per_frame;
  j["seconds"] = result.seconds;
  j["summary"] = result.summary;
  return j;
}

}  // namespace

SequenceResult DeblurSequence(const std::vector<cv::Mat>& frames, const SequenceOptions& options) {
  options.Validate();
  Require(frames.size() >= 2, "sequence: need at least two frames");
  for (const cv::Mat& f : frames) {
    Require(f.type() == CV_32FC1 || f.type() == CV_32FC3, "sequence: frames must be CV_32FC1/3");
    Require(f.size() == frames[0].size() && f.type() == frames[0].type(),
            "sequence: all frames must have one size and channel count");
  }
  StageTimer timer;
  SequenceResult result;
  Context ctx{&frames, &options, frames[0].size(),
              options.focal_px > 0 ? options.focal_px : frames[0].cols, 0.0};
  const int n = static_cast<int>(frames.size());

  timer.Start("noise");
  ctx.noise_sigma = SequenceNoiseSigma(frames, options);
  timer.Start("motion");
  const FrameMotion motion = options.yaw_mode == YawMode::kAuto
                                 ? TrackYaw(ctx, result.velocity)
                                 : FixedYawMotion(ctx, result.velocity);
  timer.Start("kernel");
  result.kernel = LinearKernel(result.velocity.velocity_px_s, options.shutter);
  result.blur_length_px = LinearBlurLengthPx(result.velocity.velocity_px_s, options.shutter);
  timer.Start("restore");
  RestoreFrames(ctx, motion, result);
  timer.Stop();
  result.seconds = timer.seconds();

  std::ostringstream s;
  s << n << " frames, " << result.velocity.summary << "; " << options.shutter.Describe()
    << ", blur " << result.blur_length_px << " px";
  result.summary = s.str();
  result.report = SequenceReport(result, ctx);
  return result;
}

}  // namespace unshake
