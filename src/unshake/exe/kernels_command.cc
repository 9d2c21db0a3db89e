// unshake kernels: draw the kernel field of an exposure.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/output_checks.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/kernel_draw.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/util/staged_outputs.h"

namespace unshake::cli {

namespace {
struct KernelsArgs {
  std::string output, photo, report;
  ExposureArgs exposure;
  TranslationArgs translation;
};

void RunKernels(const KernelsArgs& a) {
  const auto& x = a.exposure;
  CheckImageOutputPath(a.output, {a.photo, x.imu, x.camera, a.translation.depth_grid});
  if (!a.report.empty()) CheckOutputPath(a.report, {a.photo, x.imu, x.camera, a.translation.depth_grid});
  RequireDistinctOutputs({a.output, a.report});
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
  StagedOutputs outputs;  // both or neither
  outputs.Stage(a.output, [&](const std::filesystem::path& temp) {
    WriteImage(temp, DrawKernelField(field, background));
  });
  if (!a.report.empty()) {
    outputs.Stage(a.report,
                  [&](const std::filesystem::path& temp) { WriteJson(temp, DescribeKernelField(field)); });
  }
  outputs.Commit();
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
