// Helpers the commands share: progress, JSON output, input/output checks, the exposure options.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "unshake/motion/translation_source.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/imu_log.h"
#include "unshake/util/progress.h"

namespace unshake::cli {

// How progress is shown (--progress): auto draws "stage 42%" on stderr when it is a terminal,
// always draws it anyway, never draws nothing, json writes one JSON object a line on stdout
// ({"stage":"restore","fraction":0.42}) for scripts.
enum class ProgressMode { kAuto, kAlways, kNever, kJson };
// Adds --progress to a command; the choice holds for the whole run.
void AddProgressOption(CLI::App& app);
// --memory-budget GB (util/memory_budget.h): what a run may allocate from its input.
void AddMemoryBudgetOption(CLI::App& app);
ProgressMode CurrentProgressMode();
// Draws or writes progress as --progress says.
ProgressCallback TerminalProgress();
// Ends a progress line, if one was drawn.
void EndProgress();

// A CLI11 transform for options read as seconds: a fraction such as 1/50 becomes its decimal.
CLI::Validator SecondsOrFraction();

// Writes JSON atomically.
void WriteJson(const std::filesystem::path& path, const nlohmann::json& json);

// Throws IoError unless `output` can be written without touching any of `inputs`.
void CheckOutput(const std::filesystem::path& output,
                 std::initializer_list<std::filesystem::path> inputs);

// An exposure and, for the report, where each of its values came from.
struct ExposureTiming {
  Exposure exposure;
  nlohmann::json report;  // exposure_start_s, exposure_s, readout_s, time_offset_s, each + _source
};

// The options every gyro-driven command shares (exe/exposure_timing.cc).
struct ExposureArgs {
  std::string imu, camera, imu_format = "auto";
  std::string start;        // --exposure-start: seconds on the camera clock
  std::string exposure;     // --exposure: seconds, or a fraction such as 1/50
  std::string frame_times;  // --frame-times FILE
  int frame = -1;           // --frame N, counted from 0
  double readout_s = NAN, time_offset_s = NAN;

  void Add(CLI::App& app);
  // The camera JSON with --time-offset applied.
  Camera LoadCamera() const;
  // The exposure from, value by value, the flags; then --frame-times FILE --frame N; then the
  // photo's EXIF (`exif_exposure_s`, the length only); the readout from the camera, else the
  // log's own (a .gcsv's frame_readout_time). Sets camera.readout_ns to the readout chosen.
  // Throws std::invalid_argument for a missing value, a value out of range, or an exposure the
  // log does not cover ("the log covers A–B s; did you mean ... (nanoseconds?)").
  ExposureTiming Resolve(Camera& camera, const ImuLog& log,
                         std::optional<double> exif_exposure_s = std::nullopt) const;
};

// The scene-depth and camera-translation options (docs/translation.md).
struct TranslationArgs {
  double depth_m = NAN;
  // Whether --depth was given (its value may be anything typed, NaN included).
  const CLI::Option* depth_flag = nullptr;
  std::string depth_grid, source;
  std::vector<double> rotation_centre;

  void Add(CLI::App& app);
  TranslationOptions Make() const;
};

}  // namespace unshake::cli
