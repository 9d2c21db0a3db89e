// unshake sequence: deblur a robot side-camera sequence (motion from adjacent frames, plain or
// flutter-shutter exposure, optional yaw relative to the wall).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/codecs.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/flutter_code.h"
#include "unshake/pipeline/sequence_pipeline.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/util/staged_outputs.h"

namespace unshake::cli {

namespace {
struct SequenceArgs {
  std::vector<std::string> frames;
  std::string output, report, code, yaw = "0";
  double interval_s = NAN, exposure_s = NAN, chop_s = NAN, focal_px = 0, noise = -1;
  int iterations = 80;
  int sparse_steps = 6, sparse_iterations = 1;  // total variation: docs/robot.md
  double sparse_weight = -1, sparse_alpha = 1;
  bool linear = false;
};

int64_t PositiveNs(double s, const std::string& what) {
  Require(std::isfinite(s) && s > 0, what + " must be a positive number of seconds");
  const int64_t ns = CheckedSecondsToNs(s, what);
  Require(ns > 0, what + " is shorter than a nanosecond");
  return ns;
}

void RunSequence(const SequenceArgs& a) {
  namespace fs = std::filesystem;
  Require(a.frames.size() >= 2, "sequence needs at least two frames");
  SequenceOptions options;
  Require(std::isfinite(a.interval_s) && a.interval_s > 0, "--frame-interval must be positive");
  options.frame_interval_s = a.interval_s;
  if (!a.code.empty()) {
    Require(std::isnan(a.exposure_s), "give --exposure or --code, not both");
    Require(!std::isnan(a.chop_s), "--code needs --chop (seconds per chop)");
    const FlutterCode code = a.code == "raskar" ? RaskarCode() : ParseFlutterCode(a.code, "cli");
    options.shutter = ShutterTimeline::Coded(code, PositiveNs(a.chop_s, "--chop"));
  } else {
    Require(!std::isnan(a.exposure_s),
            "give the shutter timing: --exposure T or --code BITS --chop S");
    Require(std::isnan(a.chop_s), "--chop goes with --code");
    options.shutter = ShutterTimeline::Plain(PositiveNs(a.exposure_s, "--exposure"));
  }
  if (a.yaw == "auto") {
    options.yaw_mode = YawMode::kAuto;
  } else {
    std::size_t used = 0;
    double deg = NAN;
    try {
      deg = std::stod(a.yaw, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(used == a.yaw.size() && std::isfinite(deg),
            "--yaw must be auto or degrees, got \"" + a.yaw + "\"");
    options.yaw_deg = deg;
  }
  options.focal_px = a.focal_px;
  options.deblur.noise_sigma = a.noise;
  options.deblur.iterations = a.iterations;
  options.deblur.sparse_steps = a.sparse_steps;
  options.deblur.sparse_iterations = a.sparse_iterations;
  options.deblur.sparse_weight = a.sparse_weight;
  options.deblur.sparse_alpha = a.sparse_alpha;
  options.Validate();

  // Outputs: DIR/<input file name>, never an input, never two frames onto one name.
  const fs::path dir = a.output;
  const fs::path report = a.report.empty() ? dir / "sequence_report.json" : fs::path(a.report);
  std::set<std::string> names;
  std::vector<fs::path> outputs;
  for (const auto& f : a.frames) {
    const fs::path out = dir / fs::path(f).filename();
    Require(names.insert(fs::path(f).filename().string()).second,
            "two frames have the same file name: " + fs::path(f).filename().string());
    for (const auto& g : a.frames) RequireDistinct(g, out);
    if (fs::is_directory(out)) throw IoError(out.string(), "is a folder, not a file");
    FormatFromExtension(out);  // an extension the frames can be written with, before the work
    outputs.push_back(out);
  }
  if (fs::is_directory(report)) throw IoError(report.string(), "is a folder, not a file");
  for (const auto& g : a.frames) RequireDistinct(g, report);
  for (const auto& out : outputs) {
    if (fs::exists(report) && fs::exists(out) && fs::equivalent(report, out)) {
      throw IoError(report.string(), "the report would overwrite an output frame");
    }
    if (report.lexically_normal() == out.lexically_normal()) {
      throw IoError(report.string(), "the report would overwrite an output frame");
    }
  }
  if (fs::exists(dir) && !fs::is_directory(dir)) throw IoError(dir.string(), "not a folder");
  const fs::path report_dir = report.has_parent_path() ? report.parent_path() : fs::path(".");
  if (report_dir != dir && !fs::is_directory(report_dir)) {
    throw IoError(report.string(), "folder does not exist");
  }

  std::vector<cv::Mat> frames;
  for (const auto& f : a.frames) frames.push_back(ReadImage(f, a.linear));
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].size() != frames[0].size() || frames[i].channels() != frames[0].channels()) {
      throw IoError(a.frames[i], "differs in size or channels from " + a.frames[0]);
    }
  }
  options.progress = TerminalProgress();
  SequenceResult result = DeblurSequence(frames, options);
  EndProgress();

  // Everything is computed: only now create the folder and write, all files or none.
  const bool made_dir = fs::create_directories(dir);
  try {
    StagedOutputs staged;
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      staged.Stage(outputs[i], [&](const fs::path& temp) {
        WriteImage(temp, result.deblurred[i], {.bit_depth = 8, .linear = a.linear});
      });
    }
    nlohmann::json j = result.report;
    nlohmann::json files = nlohmann::json::array();
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      files.push_back({{"input", a.frames[i]}, {"output", outputs[i].string()}});
    }
    j["files"] = files;
    staged.Stage(report, [&](const fs::path& temp) { WriteJson(temp, j); });
    staged.Commit();
  } catch (...) {
    std::error_code ignored;
    if (made_dir) fs::remove(dir, ignored);  // (only if still empty)
    throw;
  }
  // With --progress json stdout holds JSON lines only: the summary is one more.
  if (CurrentProgressMode() == ProgressMode::kJson) {
    std::printf("%s\n", nlohmann::json{{"summary", result.summary}}.dump().c_str());
  } else {
    std::printf("%s\n", result.summary.c_str());
  }
}
}  // namespace

void AddSequenceCommand(CLI::App& app) {
  auto args = std::make_shared<SequenceArgs>();
  CLI::App* cmd = app.add_subcommand("sequence",
                                     "deblur a robot side-camera sequence: velocity from adjacent "
                                     "frames, plain or coded exposure");
  cmd->add_option("FRAME", args->frames, "the frames, in time order (at least two)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output,
                  "folder for the deblurred frames (DIR/<input file name>)")
      ->required();
  cmd->add_option("--frame-interval", args->interval_s, "time between frames, seconds")->required();
  auto* exposure =
      cmd->add_option("--exposure", args->exposure_s, "plain exposure time, seconds (0.02 or 1/50)")
          ->transform(SecondsOrFraction());
  auto* code = cmd->add_option("--code", args->code,
                               "flutter code, 0/1 per chop, first chop first (or \"raskar\")");
  auto* chop = cmd->add_option("--chop", args->chop_s, "length of one chop of the code, seconds")
                   ->transform(SecondsOrFraction());
  exposure->excludes(code);
  code->excludes(exposure);
  chop->needs(code);
  cmd->add_option("--yaw", args->yaw, "camera yaw to the wall: auto, or degrees (default 0)");
  cmd->add_option("--focal", args->focal_px,
                  "focal length in pixels for --yaw (default: frame width)");
  cmd->add_option("--noise", args->noise, "noise sigma in linear light (default: estimated)");
  cmd->add_option("--iterations", args->iterations,
                  "conjugate-gradient refinements of the border-aware solve (0: direct only)");
  cmd->add_option(
      "--sparse-steps", args->sparse_steps,
      "sparse-prior refinement after the Gaussian solve: beta steps (default 6; 0: none)");
  cmd->add_option("--sparse-iterations", args->sparse_iterations,
                  "rounds per beta step of the sparse refinement (default 1)");
  cmd->add_option("--sparse-weight", args->sparse_weight,
                  "data weight of the sparse refinement (default: from the noise)");
  cmd->add_option("--sparse-alpha", args->sparse_alpha,
                  "exponent of the sparse prior |grad|^alpha (default 1: total variation)");
  cmd->add_option("--report", args->report, "report JSON (default DIR/sequence_report.json)");
  cmd->add_flag("--linear", args->linear, "the images hold linear values, not sRGB");
  AddProgressOption(*cmd);
  cmd->callback([args] { RunSequence(*args); });
}

}  // namespace unshake::cli
