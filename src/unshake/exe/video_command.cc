// unshake video: deblur every frame of a video or an image sequence with the gyro's rotation
// and the translation the optical flow shows (docs/video.md).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <set>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/video/video_file.h"
#include "unshake/video/video_pipeline.h"

namespace unshake::cli {

namespace {

struct VideoArgs {
  std::string input, output, report, imu, imu_format = "auto", camera, frame_times, frames;
  std::string exposure;  // seconds or a fraction such as 1/50
  double readout_s = NAN, time_offset_s = NAN;
  double noise = -1;  // < 0: estimated per frame
  std::vector<double> gyro_bias;
  bool no_translation = false, no_guard = false;
  int crf = 18;
};

std::atomic<bool> interrupted{false};
void OnInterrupt(int) { interrupted = true; }

// A number that is the whole of `text`, or NaN.
double WholeNumber(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    return used == text.size() ? v : NAN;
  } catch (const std::exception&) {
    return NAN;
  }
}

double ParseSeconds(const std::string& text, const std::string& flag) {
  const auto slash = text.find('/');
  const double value = slash == std::string::npos ? WholeNumber(text)
                                                  : WholeNumber(text.substr(0, slash)) /
                                                        WholeNumber(text.substr(slash + 1));
  Require(std::isfinite(value) && value > 0 && value <= 10,
          flag + " must be a time in (0, 10] s, e.g. 0.02 or 1/50");
  return value;
}

// "A:B" (either end may be left out) as first and last frame.
std::pair<int, int> ParseFrameRange(const std::string& text) {
  if (text.empty()) return {0, -1};
  const auto colon = text.find(':');
  Require(colon != std::string::npos, "--frames must be A:B (frames counted from 0)");
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  const double first = a.empty() ? 0 : WholeNumber(a), last = b.empty() ? -1 : WholeNumber(b);
  Require(first >= 0 && first < 1e9 && first == std::floor(first) && last < 1e9 &&
              last == std::floor(last) && (last < 0 || last >= first),
          "--frames must be A:B with whole numbers 0 <= A <= B (frames counted from 0)");
  return {static_cast<int>(first), static_cast<int>(last)};
}

// Draws "frames 120/362, 6.1 frames/s, 40 s left" as --progress says (JSON lines with
// --progress json); stops the job on Ctrl-C.
ProgressCallback VideoProgress(int total) {
  const ProgressMode mode = CurrentProgressMode();
  const bool draw =
      mode == ProgressMode::kAlways || (mode == ProgressMode::kAuto && isatty(STDERR_FILENO));
  const ProgressCallback json = mode == ProgressMode::kJson ? TerminalProgress() : nullptr;
  const auto start = std::chrono::steady_clock::now();
  return [draw, json, total, start](std::string_view stage, double fraction) {
    if (interrupted) throw std::runtime_error("interrupted: no output written");
    if (json) json(stage, fraction);
    if (!draw) return;
    const double done = fraction * total;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = done / std::max(seconds, 1e-9);
    std::fprintf(stderr, "\rframes %d/%d, %.1f frames/s, %.0f s left   ",
                 static_cast<int>(done + 0.5), total, rate, (total - done) / std::max(rate, 1e-9));
  };
}

void RunVideo(const VideoArgs& a) {
  const bool input_is_pattern = IsFramePattern(a.input);
  const bool output_is_pattern = IsFramePattern(a.output);
  Require(input_is_pattern || std::filesystem::is_regular_file(a.input),
          "the input " + a.input +
              " is neither a video file nor a frame pattern such as frame%03d.png");
  if (!output_is_pattern) CheckOutput(a.output, {a.input, a.imu, a.camera, a.frame_times});
  if (!a.report.empty()) CheckOutput(a.report, {a.input, a.imu, a.camera, a.frame_times, a.output});
  std::unique_ptr<FrameSource> source =
      input_is_pattern ? OpenFramePattern(a.input) : OpenVideoFile(a.input);
  // Every output (each frame of an output pattern, the report) against every input: the input
  // frames, the log, the camera, the frame times.
  std::set<std::filesystem::path> inputs;
  const int first = input_is_pattern ? FirstPatternNumber(a.input) : 0;
  for (int i = 0; input_is_pattern && i < source->frame_count(); ++i) {
    inputs.insert(std::filesystem::weakly_canonical(PatternPath(a.input, first + i)));
  }
  for (const std::string& path :
       {input_is_pattern ? std::string() : a.input, a.imu, a.camera, a.frame_times}) {
    if (!path.empty()) inputs.insert(std::filesystem::weakly_canonical(path));
  }
  auto require_not_input = [&](const std::filesystem::path& out) {
    if (inputs.count(std::filesystem::weakly_canonical(out)))
      throw IoError(out.string(), "this output would overwrite an input");
  };
  if (!a.report.empty()) require_not_input(a.report);
  if (output_is_pattern) {
    CheckOutput(PatternPath(a.output, first), {});
    for (int i = 0; i < source->frame_count(); ++i) {
      const std::filesystem::path out = PatternPath(a.output, first + i);
      require_not_input(out);
      if (!a.report.empty() &&
          std::filesystem::weakly_canonical(out) == std::filesystem::weakly_canonical(a.report)) {
        throw IoError(a.report, "the report would overwrite an output frame");
      }
    }
  }
  // The gyro: --imu, or the video's own GPMF track.
  Require(!a.imu.empty() || !input_is_pattern, "an image sequence needs --imu");
  const ImuLog log = a.imu.empty() ? ReadImuLog(a.input, ImuFormat::kGpmf)
                                   : ReadImuLog(a.imu, ParseImuFormat(a.imu_format));
  Camera camera = ReadCameraJson(a.camera);
  if (!std::isnan(a.readout_s)) {
    Require(std::isfinite(a.readout_s) && a.readout_s >= 0 && a.readout_s <= 1,
            "--readout must be in [0, 1] s");
    camera.readout_ns = SecondsToNs(a.readout_s);
  }
  if (!std::isnan(a.time_offset_s)) {
    Require(std::isfinite(a.time_offset_s) && std::fabs(a.time_offset_s) <= 3600,
            "--time-offset must be within 1 h");
    camera.time_offset_ns = SecondsToNs(a.time_offset_s);
  }
  std::string scaled;
  const cv::Size size = source->frame_size();
  VideoOptions options;
  options.camera = CameraForImage(camera, size.width, size.height, &scaled);
  std::vector<std::string> warnings;
  if (!scaled.empty()) warnings.push_back(scaled);
  if (!a.gyro_bias.empty()) {
    Require(a.gyro_bias.size() == 3 && std::isfinite(a.gyro_bias[0]) &&
                std::isfinite(a.gyro_bias[1]) && std::isfinite(a.gyro_bias[2]) &&
                Eigen::Vector3d(a.gyro_bias.data()).norm() < 1,
            "--gyro-bias needs three finite numbers BX,BY,BZ below 1 rad/s");
    options.gyro_bias_rad_s = Eigen::Vector3d(a.gyro_bias[0], a.gyro_bias[1], a.gyro_bias[2]);
  }
  // Timing: --frame-times, else the container's frame times with --exposure (or half the frame
  // interval, a 180° shutter, with a warning).
  FrameTiming timing;
  std::string timing_source;
  if (!a.frame_times.empty()) {
    std::vector<FrameTime> times = ReadFrameTimes(a.frame_times);
    Require(static_cast<int>(times.size()) >= source->frame_count(),
            a.frame_times + ": " + std::to_string(times.size()) + " frame times for " +
                std::to_string(source->frame_count()) + " frames");
    // The flags override the file (DESIGN.md's order of timing sources).
    if (!a.exposure.empty()) {
      const int64_t exposure_ns = SecondsToNs(ParseSeconds(a.exposure, "--exposure"));
      for (FrameTime& t : times) t.exposure_ns = exposure_ns;
    }
    if (!std::isnan(a.readout_s)) {
      for (FrameTime& t : times) t.readout_ns = camera.readout_ns;
    }
    timing = TimingFromTable(std::move(times));
    timing_source = "frame-times file";
  } else {
    Require(!input_is_pattern,
            "an image sequence needs --frame-times (frame,exposure_start_s,exposure_s)");
    const double rate = source->frame_rate_hz();
    Require(rate > 0, "the video has no frame rate: give --frame-times");
    double exposure_s = 0.5 / rate;
    if (!a.exposure.empty()) {
      exposure_s = ParseSeconds(a.exposure, "--exposure");
      timing_source = "container frame times, --exposure";
    } else {
      timing_source = "container frame times, exposure half the frame interval (assumed)";
      warnings.push_back("no --exposure: assumed half the frame interval (" +
                         std::to_string(exposure_s) + " s)");
    }
    const int64_t exposure_ns = SecondsToNs(exposure_s);
    const int64_t interval_ns = SecondsToNs(1 / rate);
    timing = [exposure_ns, interval_ns](const VideoFrame& f) {
      return FrameTime{f.pts_ns >= 0 ? f.pts_ns : f.index * interval_ns, exposure_ns, -1};
    };
  }
  std::tie(options.first_frame, options.last_frame) = ParseFrameRange(a.frames);
  options.translation_from_flow = !a.no_translation;
  options.guard.enabled = !a.no_guard;
  if (!(a.noise < 0)) {  // NaN too: refused below
    Require(std::isfinite(a.noise) && a.noise < 0.5,
            "--noise must be a noise sigma in linear light, in [0, 0.5)");
    options.deconv.noise_sigma = a.noise;
  }
  options.progress = VideoProgress(source->frame_count());
  Require(output_is_pattern || !input_is_pattern,
          "a frame pattern's output must be a frame pattern too (such as out%03d.png)");
  // From here on a signal stops the job through the progress callback, and the sinks remove
  // what they wrote.
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  VideoFileSinkOptions encoding;
  encoding.crf = a.crf;
  std::unique_ptr<VideoFileSink> video_sink =
      output_is_pattern ? nullptr : CreateVideoFileSink(a.output, a.input, encoding);
  std::unique_ptr<FrameSink> pattern_sink =
      output_is_pattern ? CreatePatternSink(a.output, first) : nullptr;
  FrameSink* sink = video_sink ? static_cast<FrameSink*>(video_sink.get()) : pattern_sink.get();
  VideoResult result = DeblurVideo(*source, timing, log, options, *sink);
  EndProgress();
  if (video_sink)
    warnings.insert(warnings.end(), video_sink->notes().begin(), video_sink->notes().end());
  if (!a.report.empty()) {
    result.report["input"] = a.input;
    result.report["output"] = a.output;
    result.report["timing_source"] = timing_source;
    result.report["warnings"] = warnings;
  }
  // The report first: if the frames then cannot be moved into place, it goes again.
  if (!a.report.empty()) WriteJson(a.report, result.report);
  try {
    sink->Commit();
  } catch (...) {
    if (!a.report.empty()) std::filesystem::remove(a.report);
    throw;
  }
  const auto& s = result.report["summary"];
  std::fprintf(stderr, "unshake: %d frames (%d deblurred, %d passed through) at %.1f frames/s\n",
               result.frames, result.restored, result.skipped, s["frames_per_s"].get<double>());
  for (const auto& w : warnings) std::fprintf(stderr, "unshake: warning: %s\n", w.c_str());
}

}  // namespace

void AddVideoCommand(CLI::App& app) {
  auto args = std::make_shared<VideoArgs>();
  CLI::App* cmd =
      app.add_subcommand("video", "deblur a video or an image sequence (gyro + optical flow)");
  cmd->add_option("INPUT", args->input,
                  "a video file (MP4/MOV/MKV) or a frame pattern (frame%03d.png)")
      ->required();
  cmd->add_option("-o,--output", args->output, "the deblurred video file or frame pattern")
      ->required();
  cmd->add_option("--imu", args->imu, "IMU log (default: a GoPro video's own GPMF track)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--imu-format", args->imu_format, "auto, csv, android, tsv, lai, gcsv, gpmf");
  cmd->add_option("--camera", args->camera, "camera JSON")->required()->check(CLI::ExistingFile);
  cmd->add_option("--frame-times", args->frame_times,
                  "CSV frame,exposure_start_s,exposure_s (or Android movie_metadata.csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--exposure", args->exposure, "exposure time of every frame, s (0.02 or 1/50)");
  cmd->add_option("--readout", args->readout_s, "rolling-shutter readout, s (overrides the camera)")
      ->transform(SecondsOrFraction());
  cmd->add_option("--time-offset", args->time_offset_s,
                  "camera_time - imu_time, s (overrides the camera)");
  cmd->add_option("--gyro-bias", args->gyro_bias, "gyro bias BX,BY,BZ in rad/s, IMU axes")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--frames", args->frames,
                  "A:B: restore only frames A..B (counted from 0); the rest pass through");
  cmd->add_option("--report", args->report,
                  "write a JSON report (per frame: blur, translation, guard, time)");
  cmd->add_option("--crf", args->crf, "video output quality (x264 CRF; 18 is visually lossless)")
      ->check(CLI::Range(0, 51));
  cmd->add_option("--noise", args->noise,
                  "noise sigma in linear light for every frame (default: estimated per frame; "
                  "compressed frames read low)");
  cmd->add_flag("--no-translation", args->no_translation, "rotation only: no flow translation");
  cmd->add_flag("--no-guard", args->no_guard,
                "restore every frame, even where the kernels look wrong");
  AddProgressOption(*cmd);
  cmd->callback([args] { RunVideo(*args); });
}

}  // namespace unshake::cli
