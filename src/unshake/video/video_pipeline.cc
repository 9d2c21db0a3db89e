#include "unshake/video/video_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <opencv2/imgproc.hpp>

#include "unshake/motion/camera_motion.h"
#include "unshake/restore/noise.h"
#include "unshake/util/errors.h"
#include "unshake/video/video_kernels.h"

namespace unshake {

DeconvOptions VideoOptions::FastVideoDeconv() {
  DeconvOptions d;
  d.method = DeconvMethod::kHl;
  d.forward_model = ForwardModel::kTiles;
  d.iterations = 3;
  d.hl_polish = 0;
  d.hl_refill = 0;
  // The frame's edges with the masked (unknown-boundary) data term, one CG step.
  d.unknown_boundary = true;
  d.cg_iterations = 1;
  d.colour = DeconvColour::kPerChannel;
  return d;
}

GuardOptions VideoOptions::VideoGuard() {
  GuardOptions g;
  g.check_log = false;  // a clip's frames share one log: the clip's clock is checked once (not yet)
  g.skip_max_shift_px = 0.5;
  return g;
}

namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A frame in the window, with what its neighbours need of it.
struct WindowFrame {
  VideoFrame frame;
  cv::Mat grey;  // CV_8UC1 sRGB luminance, for the flow
  Exposure exposure;
};

Exposure FrameExposure(const FrameTime& t, const Camera& camera) {
  Exposure e;
  e.start_ns = t.exposure_start_ns;
  e.duration_ns = t.exposure_ns;
  e.readout_ns = t.readout_ns >= 0 ? t.readout_ns : camera.readout_ns;
  e.Validate();
  return e;
}

// The flow's input: the stored (sRGB) frame's luminance, 8-bit.
cv::Mat GreyForFlow(const cv::Mat& encoded) {
  cv::Mat eight = encoded, grey;
  if (encoded.depth() == CV_16U)
    encoded.convertTo(eight, CV_MAKETYPE(CV_8U, encoded.channels()), 1.0 / 257);
  if (eight.channels() == 3) {
    cv::cvtColor(eight, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = eight;
  }
  return grey;
}

nlohmann::json VectorJson(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

// The work on one frame, given its neighbours' flows (either may be absent).
class FrameRestorer {
 public:
  FrameRestorer(const ImuLog& log, const VideoOptions& options)
      : log_(log),
        options_(options),
        log_begin_ns_(log.gyro_rad_s().t_ns.front() + options.camera.time_offset_ns),
        log_end_ns_(log.gyro_rad_s().t_ns.back() + options.camera.time_offset_ns) {}

  // Frames in --frames, and of those the ones the log does not cover.
  int in_range() const { return in_range_; }
  int uncovered() const { return uncovered_; }
  int64_t log_begin_ns() const { return log_begin_ns_; }
  int64_t log_end_ns() const { return log_end_ns_; }

  // Restores `self` (its frame's `linear` becomes the output, or is emptied for a pass-through)
  // and returns the frame's report.
  nlohmann::json Restore(WindowFrame& self, const WindowFrame* previous, const WindowFrame* next,
                         const PairFlow* from_previous, const PairFlow* to_next,
                         VideoResult& totals) {
    const Clock::time_point start = Clock::now();
    const Camera& camera = options_.camera;
    if (!options_.Restores(self.frame.index))
      return PassThrough(self, totals, start, "outside --frames");
    ++in_range_;
    // The log may start or end inside the clip (a GoPro's gyro starts a few ms after its first
    // frame): such frames use the neighbours it covers, or pass through.
    if (!Covers(self.exposure.start_ns, self.exposure.end_ns())) {
      ++uncovered_;
      return PassThrough(self, totals, start, "the IMU log does not cover this frame's exposure");
    }
    if (previous && !Covers(previous->exposure.start_ns, self.exposure.end_ns()))
      previous = nullptr, from_previous = nullptr;
    if (next && !Covers(self.exposure.start_ns, next->exposure.end_ns()))
      next = nullptr, to_next = nullptr;
    const int64_t begin = previous ? previous->exposure.start_ns : self.exposure.start_ns;
    const int64_t end = next ? next->exposure.end_ns() : self.exposure.end_ns();
    GyroIntegrationOptions gyro = GyroIntegrationOptions::FromCamera(camera);
    gyro.gyro_bias_rad_s = options_.gyro_bias_rad_s;
    const CameraMotion motion = CameraMotion::FromGyro(log_, begin, end, gyro);
    const cv::Size grid = VideoTileGrid(motion, camera, self.exposure, options_.tile_px);
    const TranslationField translation =
        Translation(self, previous, next, from_previous, to_next, motion, grid);
    // A blur beyond a quarter of the frame cannot be restored from one frame (nor held in memory
    // for an absurd log): the frame passes through.
    const double max_extent_px = std::min(camera.width, camera.height) / 4.0;
    const std::vector<Trajectory> trajectories =
        VideoTrajectories(motion, camera, self.exposure, grid, translation, max_extent_px);
    if (!(MaxExtentPx(trajectories) <= max_extent_px)) {
      return PassThrough(self, totals, start,
                         "the blur reaches beyond a quarter of the frame (" +
                             std::to_string(static_cast<int>(max_extent_px)) + " px)");
    }
    const KernelField field = RasterizeVideoField(camera, grid, trajectories, max_extent_px);
    nlohmann::json report = {{"frame", self.frame.index},
                             {"exposure_start_s", self.exposure.start_ns * 1e-9},
                             {"exposure_s", self.exposure.duration_ns * 1e-9},
                             {"grid", {grid.width, grid.height}},
                             {"blur_px", PredictedBlurPx(field)}};
    if (!translation.velocity_px_s.empty()) {
      const double exposure_s = self.exposure.duration_ns * 1e-9;
      report["translation"] = {{"median_px_s", VectorJson(translation.median_px_s)},
                               {"max_exposure_shift_px", translation.MaxSpeedPxS() * exposure_s}};
    }
    if (GuardSkips(field, options_.guard)) {
      self.frame.linear.release();  // pass the stored frame through, bit for bit
      ++totals.skipped;
      report["guard"] = SkippedReport(field, options_.guard);
      report["seconds"] = SecondsSince(start);
      return report;
    }
    DeconvOptions deconv = options_.deconv;
    deconv.noise_sigma =
        deconv.noise_sigma >= 0 ? deconv.noise_sigma : EstimateNoiseSigma(self.frame.linear);
    DeconvResult restored = DeconvolveField(self.frame.linear, field, deconv);
    report["method"] = MethodName(restored.summary.method);
    report["noise_sigma"] = deconv.noise_sigma;
    report["guard"] = DeblurredReport(field, {}, options_.guard);
    KeepInputWhereGhosts(self, field, restored.latent, totals, report["guard"]);
    report["seconds"] = SecondsSince(start);
    return report;
  }

 private:
  // Rule 3 (guard/ghost_check.h): `latent` becomes the frame's output, with the input kept in
  // the regions where it ghosts; where all do, the stored frame passes through.
  void KeepInputWhereGhosts(WindowFrame& self, const KernelField& field, cv::Mat& latent,
                            VideoResult& totals, nlohmann::json& guard) const {
    const GhostCheckOptions& ghosts = options_.guard.ghosts;
    const GhostCheck check = options_.guard.enabled
                                 ? CheckGhosts(self.frame.linear, latent, field, ghosts)
                                 : GhostCheck{};
    if (check.measured) AddGhostCheck(check, ghosts, guard);
    if (check.AllKept()) {
      self.frame.linear.release();
      ++totals.skipped;
      return;
    }
    ++totals.restored;
    if (check.regions_kept > 0) {
      ++totals.partial;
      BlendWithInput(self.frame.linear, check.deblurred_weight, latent);
    }
    self.frame.linear = std::move(latent);
  }

  // The stored frame goes out bit for bit.
  static nlohmann::json PassThrough(WindowFrame& self, VideoResult& totals, Clock::time_point start,
                                    const std::string& reason) {
    self.frame.linear.release();
    ++totals.skipped;
    return {{"frame", self.frame.index},
            {"exposure_start_s", self.exposure.start_ns * 1e-9},
            {"guard", {{"decision", "skipped"}, {"reason", reason}}},
            {"seconds", SecondsSince(start)}};
  }

  // The translation the flows towards the neighbours show (none without flows).
  TranslationField Translation(const WindowFrame& self, const WindowFrame* previous,
                               const WindowFrame* next, const PairFlow* from_previous,
                               const PairFlow* to_next, const CameraMotion& motion,
                               cv::Size grid) const {
    if (!options_.translation_from_flow || !(from_previous || to_next)) return {};
    const Camera& camera = options_.camera;
    std::vector<TranslationField> fields;
    if (from_previous) {
      fields.push_back(ResidualVelocity(from_previous->backward, from_previous->trusted_b,
                                        from_previous->downscale, motion, camera, self.exposure,
                                        previous->exposure, grid.width, grid.height));
    }
    if (to_next) {
      fields.push_back(ResidualVelocity(to_next->forward, to_next->trusted_a, to_next->downscale,
                                        motion, camera, self.exposure, next->exposure, grid.width,
                                        grid.height));
    }
    return CombineVelocities(fields, self.exposure.duration_ns, options_.flow);
  }

  // Whether the log covers [begin, end] of the camera clock.
  bool Covers(int64_t begin_ns, int64_t end_ns) const {
    return log_begin_ns_ <= begin_ns && end_ns <= log_end_ns_;
  }

  const ImuLog& log_;
  const VideoOptions& options_;
  int64_t log_begin_ns_, log_end_ns_;
  int uncovered_ = 0, in_range_ = 0;
};

// Numbers beyond physical sense are errors, not frames passed through: no gyro turns faster
// than kMaxRateRadS (consumer gyros saturate at 35 rad/s), no lens sees less than ~1° or
// more than ~170° across the frame.
constexpr double kMaxRateRadS = 100;
void CheckPhysicalSense(const ImuLog& log, const Camera& camera) {
  const SensorSeries& gyro = log.gyro_rad_s();
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    Require(gyro.values[i].allFinite() && gyro.values[i].norm() <= kMaxRateRadS,
            "video: gyro sample " + std::to_string(i) + " (t " +
                std::to_string(gyro.t_ns[i] * 1e-9) + " s) turns faster than 100 rad/s");
  }
  for (double f : {camera.fx, camera.fy}) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "video: a focal length of %g px for a %d px wide frame is beyond any lens "
                  "(0.04 to 60 widths)",
                  f, camera.width);
    Require(f >= 0.04 * camera.width && f <= 60.0 * camera.width, what);
  }
}

}  // namespace

FrameTiming TimingFromTable(std::vector<FrameTime> times) {
  return [times = std::move(times)](const VideoFrame& frame) {
    Require(frame.index >= 0 && frame.index < static_cast<int>(times.size()),
            "video: no exposure time for frame " + std::to_string(frame.index) +
                " (the frame times have " + std::to_string(times.size()) + ")");
    return times[frame.index];
  };
}

namespace {
// The report's "summary": the counts and the speed.
nlohmann::json Summary(const VideoResult& result, int not_covered) {
  return {{"frames", result.frames},
          {"restored", result.restored},
          {"partial", result.partial},
          {"skipped", result.skipped},
          {"not_covered_by_the_log", not_covered},
          {"seconds", result.seconds},
          {"frames_per_s", result.frames / std::max(result.seconds, 1e-9)}};
}
}  // namespace

VideoResult DeblurVideo(FrameSource& source, const FrameTiming& timing, const ImuLog& log,
                        const VideoOptions& options, FrameSink& sink) {
  options.camera.Validate();
  options.flow.Validate();
  options.guard.Validate();
  options.deconv.Validate();
  Require(source.frame_size() == cv::Size(options.camera.width, options.camera.height),
          "video: the frames are not of the camera's size");
  Require(!log.gyro_rad_s().empty(), "video: the IMU log has no gyro samples");
  CheckPhysicalSense(log, options.camera);
  const Clock::time_point start = Clock::now();
  VideoResult result;
  result.report["frames"] = nlohmann::json::array();
  FrameRestorer restorer(log, options);
  // The window: the previous frame, this one and the next, with the flows between them.
  std::deque<WindowFrame> window;
  std::deque<PairFlow> flows;  // flows[k] is between window[k] and window[k + 1]
  auto read_one = [&]() -> bool {
    WindowFrame w;
    if (!source.Read(w.frame)) return false;
    w.grey = GreyForFlow(w.frame.encoded);
    w.exposure = FrameExposure(timing(w.frame), options.camera);
    // Frames outside --frames pass through: only their restored neighbours need their flow.
    if (!window.empty()) {
      const bool needed = options.translation_from_flow &&
                          (options.Restores(w.frame.index) || options.Restores(w.frame.index - 1));
      flows.push_back(needed ? ComputePairFlow(window.back().grey, w.grey, options.flow)
                             : PairFlow{});
    }
    window.push_back(std::move(w));
    return true;
  };
  const int count = source.frame_count();
  read_one();
  bool more = read_one();
  std::size_t self = 0;  // index in the window of the frame to restore next
  while (self < window.size()) {
    WindowFrame& frame = window[self];
    const WindowFrame* previous = self > 0 ? &window[self - 1] : nullptr;
    const WindowFrame* next = self + 1 < window.size() ? &window[self + 1] : nullptr;
    const PairFlow* from_previous =
        self > 0 && !flows[self - 1].forward.empty() ? &flows[self - 1] : nullptr;
    const PairFlow* to_next = next && !flows[self].forward.empty() ? &flows[self] : nullptr;
    result.report["frames"].push_back(
        restorer.Restore(frame, previous, next, from_previous, to_next, result));
    sink.Write(frame.frame);
    ++result.frames;
    ReportProgress(options.progress, "frames",
                   static_cast<double>(result.frames) / std::max(1, count));
    // Slide: keep the restored frame's input only as long as its successor needs it as a
    // neighbour; its output has gone to the sink.
    if (self == 1) {
      window.pop_front();
      flows.pop_front();
    } else {
      ++self;
    }
    if (more) more = read_one();
#ifdef __GLIBC__
    // Each frame's windows have other sizes: without handing the freed pages back, the heap's
    // fragments grow the process by ~2 MB a frame (karma.mp4: 914 MB after 331 frames, 210 MB
    // with this). Every 4 frames, so that the pages are not faulted in again every frame.
    if (result.frames % 4 == 0) malloc_trim(0);
#endif
  }
  // A log of another clock (or an offset typed wrong) covers no frame: that is an error, not a
  // clip passed through.
  Require(restorer.in_range() == 0 || restorer.uncovered() < restorer.in_range(),
          "video: the IMU log (camera clock " + std::to_string(restorer.log_begin_ns() * 1e-9) +
              " to " + std::to_string(restorer.log_end_ns() * 1e-9) +
              " s) covers none of the frames' exposures (a clock or time-offset mismatch?)");
  result.seconds = SecondsSince(start);
  result.report["summary"] = Summary(result, restorer.uncovered());
  return result;
}

}  // namespace unshake
