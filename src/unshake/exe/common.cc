#include "unshake/exe/common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

static bool progress_drawn = false;

ProgressCallback TerminalProgress() {
  if (!::isatty(STDERR_FILENO)) return nullptr;
  return [](std::string_view stage, double fraction) {
    std::fprintf(stderr, "\r%-10.*s %3d%%", static_cast<int>(stage.size()), stage.data(),
                 static_cast<int>(std::lround(fraction * 100)));
    std::fflush(stderr);
    progress_drawn = true;
  };
}

void EndProgress() {
  if (progress_drawn) std::fprintf(stderr, "\r%-16s\r", "");
  progress_drawn = false;
}

void WriteJson(const std::filesystem::path& path, const nlohmann::json& json) {
  WriteAtomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp);
    out << json.dump(1) << "\n";
    if (!out) throw IoError(path.string(), "could not write");
  });
}

void CheckOutput(const std::filesystem::path& output,
                 std::initializer_list<std::filesystem::path> inputs) {
  for (const auto& input : inputs) {
    if (!input.empty()) RequireDistinct(input, output);
  }
  const auto parent = output.has_parent_path() ? output.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent))
    throw IoError(output.string(), "folder does not exist");
}

void ExposureArgs::Add(CLI::App& app) {
  app.add_option("--imu", imu, "IMU log (CSV, .gcsv, GoPro .mp4, Android imu.txt, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--imu-format", imu_format, "auto, csv, android, tsv, lai, gcsv, gpmf");
  app.add_option("--camera", camera, "camera JSON (intrinsics, imu_to_camera, time offset)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--exposure-start", start_s, "exposure start, seconds on the camera clock")
      ->required();
  app.add_option("--exposure", exposure_s, "exposure time, seconds")->required();
  app.add_option("--readout", readout_s, "rolling-shutter readout, seconds (overrides the camera)");
  app.add_option("--time-offset", time_offset_s,
                 "camera_time - imu_time, seconds (overrides the camera)");
}

Camera ExposureArgs::LoadCamera() const {
  Camera c = ReadCameraJson(camera);
  if (!std::isnan(readout_s)) {
    Require(readout_s >= 0 && std::isfinite(readout_s),
            "--readout must be finite and not negative");
    c.readout_ns = SecondsToNs(readout_s);
  }
  if (!std::isnan(time_offset_s)) {
    Require(std::isfinite(time_offset_s), "--time-offset must be finite");
    c.time_offset_ns = SecondsToNs(time_offset_s);
  }
  return c;
}

Exposure ExposureArgs::MakeExposure(const Camera& camera) const {
  Require(std::isfinite(start_s), "--exposure-start must be finite");
  Require(std::isfinite(exposure_s) && exposure_s > 0, "--exposure must be positive");
  Exposure e;
  e.start_ns = SecondsToNs(start_s);
  e.duration_ns = SecondsToNs(exposure_s);
  e.readout_ns = camera.readout_ns;
  return e;
}

}  // namespace unshake::cli
