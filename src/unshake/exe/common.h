// Helpers the commands share: progress on a terminal, JSON output, input/output checks.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "unshake/motion/translation_source.h"
#include "unshake/sensor/camera.h"
#include "unshake/util/progress.h"

namespace unshake::cli {

// Draws "stage 42%" on stderr when it is a terminal; nothing otherwise.
ProgressCallback TerminalProgress();
// Ends a progress line, if one was drawn.
void EndProgress();

// Writes JSON atomically.
void WriteJson(const std::filesystem::path& path, const nlohmann::json& json);

// Throws IoError unless `output` can be written without touching any of `inputs`.
void CheckOutput(const std::filesystem::path& output,
                 std::initializer_list<std::filesystem::path> inputs);

// The options every gyro-driven command shares.
struct ExposureArgs {
  std::string imu, camera, imu_format = "auto";
  double start_s = NAN, exposure_s = NAN, readout_s = NAN, time_offset_s = NAN;

  void Add(CLI::App& app);
  // The camera JSON with command-line overrides, and the exposure.
  Camera LoadCamera() const;
  Exposure MakeExposure(const Camera& camera) const;
};

// The scene-depth and camera-translation options (docs/translation.md).
struct TranslationArgs {
  double depth_m = NAN;
  std::string depth_grid, source;
  std::vector<double> rotation_centre;

  void Add(CLI::App& app);
  TranslationOptions Make() const;
};

}  // namespace unshake::cli
