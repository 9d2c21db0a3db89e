#include "unshake/exe/common.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "unshake/motion/scene_depth.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake::cli {

static bool progress_drawn = false;
static ProgressMode progress_mode = ProgressMode::kAuto;

void AddProgressOption(CLI::App& app) {
  app.add_option_function<std::string>(
         "--progress",
         [](const std::string& mode) {
           progress_mode = mode == "always"  ? ProgressMode::kAlways
                           : mode == "never" ? ProgressMode::kNever
                           : mode == "json"  ? ProgressMode::kJson
                                             : ProgressMode::kAuto;
         },
         "auto (on a terminal), always, never, json (JSON lines on stdout, for scripts)")
      ->check(CLI::IsMember({"auto", "always", "never", "json"}));
}

ProgressMode CurrentProgressMode() { return progress_mode; }

void AddMemoryBudgetOption(CLI::App& app) {
  app.add_option_function<double>(
      "--memory-budget", [](double gb) { SetMemoryBudgetBytes(gb * 1e9); },
      "GB the input may make this run allocate (decoded images, kernels), refused above it "
      "before any work (default: half the RAM, at most 4)");
}

// One JSON object a line, flushed, written only when the whole percent changes (a script reads
// a few hundred lines, not one per tile).
static ProgressCallback JsonProgress() {
  auto last = std::make_shared<std::pair<std::string, int>>("", -1);
  return [last](std::string_view stage, double fraction) {
    const int percent = static_cast<int>(std::floor(std::clamp(fraction, 0.0, 1.0) * 100));
    if (last->first == stage && last->second == percent) return;
    *last = {std::string(stage), percent};
    const nlohmann::json line = {{"stage", stage}, {"fraction", percent / 100.0}};
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
  };
}

ProgressCallback TerminalProgress() {
  if (progress_mode == ProgressMode::kJson) return JsonProgress();
  if (progress_mode == ProgressMode::kNever) return nullptr;
  if (progress_mode == ProgressMode::kAuto && !::isatty(STDERR_FILENO)) return nullptr;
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

CLI::Validator SecondsOrFraction() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.find('/') == std::string::npos) return "";
        const double seconds = ParseDurationText(text);
        if (!std::isfinite(seconds)) return "not seconds or a fraction such as 1/50: " + text;
        char decimal[32];
        std::snprintf(decimal, sizeof decimal, "%.17g", seconds);
        text = decimal;
        return "";
      },
      "SECONDS");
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

void TranslationArgs::Add(CLI::App& app) {
  depth_flag =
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
  const bool has_depth = depth_flag != nullptr && depth_flag->count() > 0;
  const bool has_grid = !depth_grid.empty();
  Require(!(has_depth && has_grid), "give --depth or --depth-grid, not both");
  if (has_depth) {
    char what[96];
    std::snprintf(what, sizeof what,
                  "--depth %.3g m is outside (0, %.0e] m (omit --depth for a far scene)", depth_m,
                  kMaxSceneDepthM);
    Require(IsSceneDepth(depth_m), what);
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
