// unshake photo: deblur a photo with the gyro log of its exposure.
#include <cmath>
#include <cstdio>
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/output_checks.h"
#include "unshake/image/image_io.h"
#include "unshake/image/montage.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/kernel/kernel_draw.h"
#include "unshake/pipeline/photo_output.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/util/staged_outputs.h"

namespace unshake::cli {

namespace {
struct PhotoArgs {
  std::string input, output, report, kernels, compare, method = "auto";
  std::string forward_model = "auto";
  bool linear = false;
  double noise = -1;
  ExposureArgs exposure;
  TranslationArgs translation;
  std::vector<double> gyro_bias;  // --gyro-bias BX,BY,BZ (rad/s, IMU axes)
  bool calibrate = false;         // --calibrate given
  std::string calibrate_targets;  // its optional list
  bool refine = false;            // --refine
  bool no_guard = false;          // --no-guard
  bool no_faces = false;          // --no-faces
  bool fuse_gyro_bias = false;    // --fuse-gyro-bias
};

// A camera JSON without fx takes it from the photo's EXIF 35 mm equivalent focal length; the
// warning says so (a calibrated fx is better: the 35 mm figure is rounded to whole mm).
std::string FocalFromExif(Camera& camera, const PhotoMetadata& metadata) {
  if (camera.fx > 0) return "";
  Require(
      metadata.focal_length_35mm.has_value(),
      "the camera has no fx and the photo's EXIF no 35 mm focal length (FocalLengthIn35mmFilm)");
  camera.fx = camera.fy = FocalPxFrom35mm(*metadata.focal_length_35mm, camera.width, camera.height);
  char text[160];
  std::snprintf(text, sizeof text, "fx %.1f px from the photo's EXIF (%.0f mm, 35 mm equivalent)",
                camera.fx, *metadata.focal_length_35mm);
  return text;
}

// Every output against every input and every other output, before any work.
void CheckPhotoOutputs(const PhotoArgs& a) {
  const auto& x = a.exposure;
  const std::string& grid = a.translation.depth_grid;
  CheckImageOutputPath(a.output, {a.input, x.imu, x.camera, x.frame_times, grid});
  if (!a.report.empty()) CheckOutputPath(a.report, {a.input, x.imu, x.camera, x.frame_times, grid});
  if (!a.kernels.empty())
    CheckImageOutputPath(a.kernels, {a.input, x.imu, x.camera, x.frame_times, grid});
  if (!a.compare.empty())
    CheckImageOutputPath(a.compare, {a.input, x.imu, x.camera, x.frame_times, grid});
  RequireDistinctOutputs({a.output, a.report, a.kernels, a.compare});
}

void RunPhoto(PhotoArgs a) {
  CheckPhotoOutputs(a);
  PhotoOptions options;
  options.deconv.method = ParseDeconvMethod(a.method);
  options.deconv.noise_sigma = a.noise;
  options.deconv.forward_model = ParseForwardModel(a.forward_model);
  Camera camera = a.exposure.LoadCamera();
  const PhotoMetadata metadata = ReadPhotoMetadata(a.input);
  const std::string focal_warning = FocalFromExif(camera, metadata);
  const ImuLog log = ReadImuLog(a.exposure.imu, ParseImuFormat(a.exposure.imu_format));
  // The timing from the flags, the frame-times file, the photo's EXIF (exe/exposure_timing.cc).
  const ExposureTiming timing = a.exposure.Resolve(camera, log, metadata.exposure_s);
  options.exposure = timing.exposure;
  options.translation = a.translation.Make();
  const cv::Mat blurred = ReadImage(a.input, a.linear);
  std::string scaled;
  options.camera = CameraForImage(camera, blurred.cols, blurred.rows, &scaled);
  if (!a.gyro_bias.empty()) {
    Require(a.gyro_bias.size() == 3 && std::isfinite(a.gyro_bias[0]) &&
                std::isfinite(a.gyro_bias[1]) && std::isfinite(a.gyro_bias[2]),
            "--gyro-bias needs three finite numbers BX,BY,BZ");
    options.gyro_bias_rad_s = Eigen::Vector3d(a.gyro_bias[0], a.gyro_bias[1], a.gyro_bias[2]);
  }
  options.calibrate = a.calibrate;
  if (a.calibrate) options.calibration.targets = CalibrationTargets::Parse(a.calibrate_targets);
  options.refine = a.refine;
  options.guard.enabled = !a.no_guard;
  options.faces.enabled = !a.no_faces;
  Require(!(a.fuse_gyro_bias && !a.gyro_bias.empty()),
          "--fuse-gyro-bias and --gyro-bias are exclusive");
  options.fuse_gyro_bias = a.fuse_gyro_bias;
  options.progress = TerminalProgress();
  PhotoResult result = DeblurPhoto(blurred, log, options);
  EndProgress();
  if (!scaled.empty()) result.report["warnings"].push_back(scaled);
  if (!focal_warning.empty()) {
    result.warnings.push_back(focal_warning);
    result.report["warnings"].push_back(focal_warning);
  }
  // All outputs or none: each is staged, and renamed into place once all are written. The
  // photo keeps the input's metadata (pipeline/photo_output.h); metadata Exiv2 cannot write
  // is not a reason to lose the photo: it is written without, and the warning says so.
  StagedOutputs outputs;
  outputs.Stage(a.output, [&](const std::filesystem::path& temp) {
    const std::string warning = WritePhotoResult(a.input, temp, result, a.linear);
    if (warning.empty()) return;
    result.warnings.push_back(warning);
    result.report["warnings"].push_back(warning);
  });
  if (!a.kernels.empty() || !a.compare.empty()) {
    const cv::Mat drawn = DrawKernelField(result.field, blurred);
    if (!a.kernels.empty()) {
      outputs.Stage(a.kernels, [&](const std::filesystem::path& temp) { WriteImage(temp, drawn); });
    }
    if (!a.compare.empty()) {
      outputs.Stage(a.compare, [&](const std::filesystem::path& temp) {
        WriteImage(temp, SideBySide({blurred, result.latent, drawn}));
      });
    }
  }
  if (!a.report.empty()) {
    result.report["input"] = a.input;
    result.report["timing"] = timing.report;
    result.report["output"] = a.output;
    outputs.Stage(a.report,
                  [&](const std::filesystem::path& temp) { WriteJson(temp, result.report); });
  }
  outputs.Commit();
  for (const auto& w : result.warnings) std::fprintf(stderr, "unshake: warning: %s\n", w.c_str());
}
}  // namespace

void AddPhotoCommand(CLI::App& app) {
  auto args = std::make_shared<PhotoArgs>();
  CLI::App* cmd = app.add_subcommand("photo", "deblur a photo using the gyro log of its exposure");
  cmd->add_option("BLURRED", args->input, "the blurred photo (PNG, JPEG, TIFF)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "the deblurred photo")->required();
  args->exposure.Add(*cmd);
  args->translation.Add(*cmd);
  AddProgressOption(*cmd);
  cmd->add_option("--method", args->method, "auto, wiener, gauss, rl, hl");
  cmd->add_option("--noise", args->noise, "noise sigma in linear light (default: estimated)");
  cmd->add_option(
         "--forward-model", args->forward_model,
         "auto, tiles (per-tile windows blended) or eff (then the exact model across tiles)")
      ->check(CLI::IsMember({"auto", "tiles", "eff"}));
  cmd->add_flag("--linear", args->linear, "the photo holds linear values, not sRGB");
  cmd->add_flag("--refine", args->refine,
                "refine the gyro's kernels from the photo (Hu et al. 2016; report: refinement)");
  cmd->add_flag(
      "--no-guard", args->no_guard,
      "restore even where the blur is under 1.5 px or the log does not explain the photo, and "
      "keep every region deblurred");
  cmd->add_flag(
      "--no-faces", args->no_faces,
      "no face-adaptive choice between the full and a gentle restoration (report: faces)");
  cmd->add_flag("--fuse-gyro-bias", args->fuse_gyro_bias,
                "take the gyro bias from sensor fusion of the gyro with the accelerometer (and "
                "magnetometer) over the whole log");
  cmd->add_option("--report", args->report, "write a JSON report of what was done");
  cmd->add_option("--kernels", args->kernels, "draw the kernel field over the photo (PNG)");
  cmd->add_option("--compare", args->compare,
                  "write blurred | deblurred | kernel field side by side");
  cmd->add_option("--gyro-bias", args->gyro_bias,
                  "gyro bias BX,BY,BZ in rad/s, IMU axes (subtracted)")
      ->delimiter(',')
      ->expected(3);
  CLI::Option* calibrate =
      cmd->add_option(
             "--calibrate", args->calibrate_targets,
             "calibrate from the photo first: time-offset,gyro-bias,readout,rotation-centre "
             "(bare: time-offset,gyro-bias)")
          ->expected(0, 1);
  cmd->callback([args, calibrate] {
    args->calibrate = calibrate->count() > 0;
    RunPhoto(*args);
  });
}

}  // namespace unshake::cli
