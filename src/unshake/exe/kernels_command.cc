// unshake kernels: draw the kernel field of an exposure.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/image_io.h"
#include "unshake/image/photo_metadata.h"
#include "unshake/kernel/kernel_draw.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"

namespace unshake::cli {

namespace {
struct KernelsArgs {
  std::string output, photo, report;
  ExposureArgs exposure;
  TranslationArgs translation;
};

void RunKernels(const KernelsArgs& a) {
  const ExposureArgs& x = a.exposure;
  CheckOutput(a.output, {a.photo, x.imu, x.camera, x.frame_times, a.translation.depth_grid});
  if (!a.report.empty()) CheckOutput(a.report, {a.photo, x.imu, x.camera, x.frame_times, a.output});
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
  const KernelField field = PhotoKernelField(log, options);
  WriteImage(a.output, DrawKernelField(field, background));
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
  cmd->add_option("-o,--output", args->output, "the picture (PNG)")->required();
  cmd->add_option("--photo", args->photo, "draw over this photo (its EXIF gives the exposure)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--report", args->report, "write the kernel extents and the timing as JSON");
  cmd->callback([args] { RunKernels(*args); });
}

}  // namespace unshake::cli
