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
  app.add_option("--exposure", exposure_s, "exposure time, seconds (photo: default the photo's EXIF)");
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
  Require(!std::isnan(exposure_s), "--exposure is needed (seconds)");
  Require(std::isfinite(exposure_s) && exposure_s > 0 && exposure_s <= 60, "--exposure must be in (0, 60] s");
  Exposure e;
  e.start_ns = SecondsToNs(start_s);
  e.duration_ns = SecondsToNs(exposure_s);
  e.readout_ns = camera.readout_ns;
  return e;
}

void TranslationArgs::Add(CLI::App& app) {
  app.add_option("--depth", depth_m,
                 "scene depth in metres (a wall facing the camera); with it the camera's "
                 "translation blurs too. Default: far, rotation only");
  app.add_option("--depth-grid", depth_grid,
                 "scene depths in metres per tile: CSV rows of a grid over the photo, "
                 "interpolated between tile centres")
      ->check(CLI::ExistingFile);
  app.add_option("--translation", source,
                 "where the translation comes from: rotation-centre (implied by "
                 "--rotation-centre), accel (the IMU log's accelerometer), none");
  app.add_option("--rotation-centre", rotation_centre,
                 "X,Y,Z: the point the camera turns about, camera axes (x right, y down, z "
                 "forward), metres; e.g. 0,0.05,-0.25 for a wrist behind and below the lens")
      ->delimiter(',')
      ->expected(3);
}

TranslationOptions TranslationArgs::Make() const {
  TranslationOptions o;
  const bool has_depth = !std::isnan(depth_m), has_grid = !depth_grid.empty();
  Require(!(has_depth && has_grid), "give --depth or --depth-grid, not both");
  if (has_depth) {
    Require(std::isfinite(depth_m) && depth_m > 0, "--depth must be positive (metres)");
    o.depth = SceneDepth::Constant(depth_m);
  }
  if (has_grid) o.depth = SceneDepth::ReadGrid(depth_grid);
  const bool has_centre = !rotation_centre.empty();
  if (has_centre) {
    Require(rotation_centre.size() == 3 && std::isfinite(rotation_centre[0]) &&
                std::isfinite(rotation_centre[1]) && std::isfinite(rotation_centre[2]),
            "--rotation-centre needs three finite numbers X,Y,Z (metres)");
    o.rotation_centre_cam_m =
        Eigen::Vector3d(rotation_centre[0], rotation_centre[1], rotation_centre[2]);
  }
  o.source = source.empty() ? (has_centre ? TranslationOptions::Source::kRotationCentre
                                          : TranslationOptions::Source::kNone)
                            : TranslationOptions::ParseSource(source);
  Require(!has_centre || o.source == TranslationOptions::Source::kRotationCentre,
          "--rotation-centre goes with --translation rotation-centre");
  Require(o.source != TranslationOptions::Source::kRotationCentre || has_centre,
          "--translation rotation-centre needs --rotation-centre X,Y,Z");
  const bool wants_translation = o.source != TranslationOptions::Source::kNone;
  Require(!wants_translation || !o.depth.is_far(),
          "camera translation needs the scene depth: --depth Z or --depth-grid FILE");
  Require(o.depth.is_far() || !source.empty() || has_centre,
          "a scene depth needs a source of translation: --rotation-centre X,Y,Z or "
          "--translation accel");
  return o;
}

}  // namespace unshake::cli
