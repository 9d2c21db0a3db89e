// unshake kernels: draw the kernel field of an exposure.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/image_io.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/kernel/kernel_draw.h"
#include "unshake/kernel/kernel_field_io.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/errors.h"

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
  for (const std::string& out : {a.output, a.field, a.report}) {
    if (!out.empty()) CheckOutput(out, {a.photo, x.imu, x.camera, x.frame_times, a.translation.depth_grid});
  }
  Require(a.output.empty() || a.output != a.field, "-o and --field must be different files");
  Require(a.report.empty() || (a.report != a.output && a.report != a.field),
          "--report must differ from -o and --field");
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
  const CameraMotion motion = PhotoMotion(log, options);
  const KernelField field =
      BuildKernelField(motion, options.camera, options.exposure, options.kernels);
  // The file holds the field `photo` restores with unless asked for the drawn (finer) grid, so
  // that `deconvolve --kernel-field` repeats the photo pipeline's restore.
  const KernelField saved =
      a.field_grid == "restore" ? PhotoRestorationField(motion, field, options) : field;
  if (!a.field.empty()) WriteKernelField(a.field, saved);
  if (!a.output.empty()) WriteImage(a.output, DrawKernelField(field, background));
  if (!a.report.empty()) {
    nlohmann::json report = DescribeKernelField(field);
    report["timing"] = timing.report;
    WriteJson(a.report, report);
  }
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
