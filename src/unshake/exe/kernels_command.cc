// unshake kernels: draw the kernel field of an exposure.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/image_io.h"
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
  CheckOutput(a.output, {a.photo, a.exposure.imu, a.exposure.camera, a.translation.depth_grid});
  PhotoOptions options;
  options.camera = a.exposure.LoadCamera();
  options.exposure = a.exposure.MakeExposure(options.camera);
  options.translation = a.translation.Make();
  const ImuLog log = ReadImuLog(a.exposure.imu, ParseImuFormat(a.exposure.imu_format));
  cv::Mat background;
  if (!a.photo.empty()) {
    background = ReadImage(a.photo);
    options.camera = CameraForImage(options.camera, background.cols, background.rows);
  }
  const KernelField field = PhotoKernelField(log, options);
  WriteImage(a.output, DrawKernelField(field, background));
  if (!a.report.empty()) WriteJson(a.report, DescribeKernelField(field));
}
}  // namespace

void AddKernelsCommand(CLI::App& app) {
  auto args = std::make_shared<KernelsArgs>();
  CLI::App* cmd = app.add_subcommand("kernels", "draw the kernel field of an exposure");
  args->exposure.Add(*cmd);
  args->translation.Add(*cmd);
  cmd->add_option("-o,--output", args->output, "the picture (PNG)")->required();
  cmd->add_option("--photo", args->photo, "draw over this photo")->check(CLI::ExistingFile);
  cmd->add_option("--report", args->report, "write the kernel extents as JSON");
  cmd->callback([args] { RunKernels(*args); });
}

}  // namespace unshake::cli
