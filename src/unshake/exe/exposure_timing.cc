// Where a photo's exposure comes from (ExposureArgs, common.h): the flags first, then a
// frame-times file, then the photo's EXIF and the log's own readout; every value checked before
// it becomes nanoseconds, and the start checked against the log.
#include <cmath>
#include <cstdio>
#include <optional>

#include "unshake/exe/common.h"
#include "unshake/sensor/frame_times.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace {

constexpr double kMaxExposureS = 60;
constexpr double kMaxReadoutS = 1;

std::string Seconds(double s) {
  char text[48];
  std::snprintf(text, sizeof text, "%.9g", s);
  return text;
}

// A value and where it came from, as the report says it.
struct Sourced {
  double seconds = NAN;
  std::string source;
};

// Frame N of --frame-times, or nullopt without the option.
std::optional<FrameTime> FrameRow(const ExposureArgs& a) {
  if (a.frame_times.empty()) {
    Require(a.frame < 0, "--frame N goes with --frame-times FILE");
    return std::nullopt;
  }
  Require(a.frame >= 0, "--frame-times needs --frame N (frames counted from 0)");
  const std::vector<FrameTime> times = ReadFrameTimes(a.frame_times);
  Require(a.frame < static_cast<int>(times.size()), a.frame_times + " has frames 0.." +
                                                        std::to_string(times.size() - 1) +
                                                        ", not frame " + std::to_string(a.frame));
  return times[a.frame];
}

Sourced ExposureStart(const ExposureArgs& a, const std::optional<FrameTime>& row) {
  if (!a.start.empty()) {
    const double start_s = ParseDurationText(a.start);
    Require(std::isfinite(start_s),
            "--exposure-start must be a finite number of seconds (camera "
            "clock), got \"" +
                a.start + "\"");
    return {start_s, "--exposure-start"};
  }
  Require(row.has_value(),
          "--exposure-start is needed (seconds on the camera clock), or --frame-times FILE "
          "--frame N");
  return {row->exposure_start_ns * 1e-9, a.frame_times + " frame " + std::to_string(a.frame)};
}

Sourced ExposureLength(const ExposureArgs& a, const std::optional<FrameTime>& row,
                       std::optional<double> exif_s) {
  Sourced length;
  if (!a.exposure.empty()) {
    length = {ParseDurationText(a.exposure), "--exposure"};
    if (exif_s && std::fabs(*exif_s - length.seconds) > 1e-6) {
      length.source = "--exposure (EXIF says " + Seconds(*exif_s) + " s)";
    }
  } else if (row) {
    length = {row->exposure_ns * 1e-9, a.frame_times + " frame " + std::to_string(a.frame)};
  } else if (exif_s) {
    length = {*exif_s, "EXIF ExposureTime"};
  } else {
    throw std::invalid_argument(
        "--exposure is needed (seconds, or a fraction such as 1/50): no --frame-times and no "
        "EXIF ExposureTime");
  }
  Require(std::isfinite(length.seconds) && length.seconds > 0 && length.seconds <= kMaxExposureS,
          "the exposure (" + length.source + ") must be a time in (0, 60] s, such as 0.02 or 1/50");
  return length;
}

Sourced Readout(const ExposureArgs& a, const std::optional<FrameTime>& row, const Camera& camera,
                const ImuLog& log) {
  Sourced readout;
  if (!std::isnan(a.readout_s)) {
    readout = {a.readout_s, "--readout"};
  } else if (row && row->readout_ns >= 0) {
    readout = {row->readout_ns * 1e-9, a.frame_times + " frame " + std::to_string(a.frame)};
  } else if (camera.readout_ns > 0) {
    readout = {camera.readout_ns * 1e-9, "camera"};
  } else if (log.frame_readout_ns()) {
    readout = {*log.frame_readout_ns() * 1e-9, "IMU log frame_readout_time"};
  } else {
    readout = {0, "none given (global shutter)"};
  }
  Require(std::isfinite(readout.seconds) && readout.seconds >= 0 && readout.seconds <= kMaxReadoutS,
          "the readout (" + readout.source + ") must be in [0, 1] s");
  return readout;
}

}  // namespace

void ExposureArgs::Add(CLI::App& app) {
  app.add_option("--imu", imu, "IMU log (CSV, .gcsv, GoPro MP4/LRV, Android imu.txt, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--imu-format", imu_format, "auto, csv, android, tsv, lai, gcsv, gpmf");
  app.add_option("--camera", camera, "camera JSON (intrinsics, imu_to_camera, time offset)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--exposure-start", start,
                 "exposure start, seconds on the camera clock (default: --frame-times)");
  app.add_option("--exposure", exposure,
                 "exposure time, seconds or a fraction (0.02, 1/50); default: --frame-times, "
                 "else the photo's EXIF");
  app.add_option("--frame-times", frame_times,
                 "frame times: frame,exposure_start_s,exposure_s CSV, DeepGyro images.txt or "
                 "Android movie_metadata.csv (with --frame N)")
      ->check(CLI::ExistingFile);
  app.add_option("--frame", frame, "the row of --frame-times, counted from 0")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--readout", readout_s,
                 "rolling-shutter readout, seconds (overrides the camera and the log)")
      ->transform(SecondsOrFraction());
  app.add_option("--time-offset", time_offset_s,
                 "camera_time - imu_time, seconds (overrides the camera)");
}

Camera ExposureArgs::LoadCamera() const {
  Camera c = ReadCameraJson(camera);
  // Clocks may differ by years (boot time against the epoch): only int64 ns bound the offset.
  if (!std::isnan(time_offset_s))
    c.time_offset_ns = CheckedSecondsToNs(time_offset_s, "--time-offset");
  return c;
}

ExposureTiming ExposureArgs::Resolve(Camera& cam, const ImuLog& log,
                                     std::optional<double> exif_exposure_s) const {
  const std::optional<FrameTime> row = FrameRow(*this);
  const Sourced start = ExposureStart(*this, row);
  const Sourced length = ExposureLength(*this, row, exif_exposure_s);
  const Sourced readout = Readout(*this, row, cam, log);
  const double offset_s = cam.time_offset_ns * 1e-9;
  // Before any conversion: a start in nanoseconds has no int64-ns value in seconds.
  RequireExposureInLog(
      log, start.seconds, start.seconds + readout.seconds + length.seconds, offset_s,
      start.source == "--exposure-start" ? "--exposure-start"
                                         : "the exposure start (" + start.source + ")");
  ExposureTiming t;
  t.exposure.start_ns = row && this->start.empty()
                            ? row->exposure_start_ns
                            : CheckedSecondsToNs(start.seconds, start.source);
  t.exposure.duration_ns = CheckedSecondsToNs(length.seconds, length.source);
  t.exposure.readout_ns = CheckedSecondsToNs(readout.seconds, readout.source);
  cam.readout_ns = t.exposure.readout_ns;
  t.report = {{"exposure_start_s", start.seconds},
              {"exposure_start_source", start.source},
              {"exposure_s", length.seconds},
              {"exposure_source", length.source},
              {"readout_s", readout.seconds},
              {"readout_source", readout.source},
              {"time_offset_s", offset_s},
              {"time_offset_source", std::isnan(time_offset_s) ? "camera" : "--time-offset"}};
  return t;
}

}  // namespace unshake::cli
