// unshake kernels: draw the kernel field of an exposure.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/output_checks.h"
#include "unshake/image/image_io.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/kernel/kernel_draw.h"
#include "unshake/kernel/kernel_field_io.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/errors.h"
#include "unshake/util/staged_outputs.h"

namespace unshake::cli {

namespace {
struct KernelsArgs {
  std::string output, photo, report, field, field_grid = "restore";
  ExposureArgs exposure;
  TranslationArgs translation;
};

void RunKernels(const KernelsArgs& a) {
  const ExposureArgs& x = a.exposure;
  Require(!a.output.empty() || !a.field.empty(), "give -o PICTURE.png, --field FILE or both");
  if (!a.output.empty())
    CheckImageOutputPath(a.output,
                         {a.photo, x.imu, x.camera, x.frame_times, a.translation.depth_grid});
  for (const std::string& out : {a.field, a.report}) {
    if (!out.empty())
      CheckOutputPath(out, {a.photo, x.imu, x.camera, x.frame_times, a.translation.depth_grid});
  }
  RequireDistinctOutputs({a.output, a.field, a.report});
  PhotoOptions options;
  options.camera = a.exposure.LoadCamera();
  const ImuLog log = ReadImuLog(a.exposure.imu, ParseImuFormat(a.exposure.imu_format));
  // The photo's EXIF gives the exposure length where the flags and --frame-times do not.
  const std::optional<double> exif_s =
      a.photo.empty() ? std::nullopt : ReadPhotoMetadata(a.photo).exposure_s;
  const ExposureTiming timing = a.exposure.Resolve(options.camera, log, exif_s);
  options.exposure = timing.exposure;
  options.translation = a.translation.Make();
  cv::Mat background;
  if (!a.photo.empty()) {
    background = ReadImage(a.photo);
    options.camera = CameraForImage(options.camera, background.cols, background.rows);
  }
  // A drawing too large to make is refused before the field is built (which may take up to
  // its share of the memory budget).
  if (!a.output.empty()) RequireKernelDrawingFits(options.camera.width, options.camera.height);
  const CameraMotion motion = PhotoMotion(log, options);
  const KernelField field =
      BuildKernelField(motion, options.camera, options.exposure, options.kernels);
  // The file holds the field `photo` restores with unless asked for the drawn (finer) grid, so
  // that `deconvolve --kernel-field` repeats the photo pipeline's restore.
  const KernelField saved =
      a.field_grid == "restore" ? PhotoRestorationField(motion, field, options) : field;
  StagedOutputs outputs;  // all or none
  if (!a.field.empty()) {
    outputs.Stage(a.field,
                  [&](const std::filesystem::path& temp) { WriteKernelField(temp, saved); });
  }
  if (!a.output.empty()) {
    outputs.Stage(a.output, [&](const std::filesystem::path& temp) {
      WriteImage(temp, DrawKernelField(field, background));
    });
  }
  if (!a.report.empty()) {
    nlohmann::json report = DescribeKernelField(field);
    report["timing"] = timing.report;
    outputs.Stage(a.report, [&](const std::filesystem::path& temp) { WriteJson(temp, report); });
  }
  outputs.Commit();
}
}  // namespace

void AddKernelsCommand(CLI::App& app) {
  auto args = std::make_shared<KernelsArgs>();
  CLI::App* cmd = app.add_subcommand("kernels", "draw the kernel field of an exposure");
  args->exposure.Add(*cmd);
  args->translation.Add(*cmd);
  cmd->add_option("-o,--output", args->output, "the picture (PNG)");
  cmd->add_option("--field", args->field,
                  "write the kernel field: a JSON header line, then float32 kernels "
                  "(docs/kernel_field.md)");
  cmd->add_option("--field-grid", args->field_grid,
                  "the grid --field holds: restore (what photo restores with, default) or "
                  "kernels (the finer grid drawn)")
      ->check(CLI::IsMember({"restore", "kernels"}));
  cmd->add_option("--photo", args->photo, "draw over this photo (its EXIF gives the exposure)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--report", args->report, "write the kernel extents and the timing as JSON");
  cmd->callback([args] { RunKernels(*args); });
}

}  // namespace unshake::cli
