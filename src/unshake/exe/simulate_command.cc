// unshake simulate: blur a sharp photo with the motion of a gyro log (DESIGN.md's physics).
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/output_checks.h"
#include "unshake/image/image_io.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake::cli {

namespace {
struct SimulateArgs {
  std::string input, output;
  double noise = 0;
  uint64_t seed = 0;
  bool linear = false;
  ExposureArgs exposure;
  TranslationArgs translation;
};

void RunSimulate(const SimulateArgs& a) {
  const ExposureArgs& x = a.exposure;
  CheckImageOutputPath(a.output,
                       {a.input, x.imu, x.camera, x.frame_times, a.translation.depth_grid});
  Camera camera = a.exposure.LoadCamera();
  const ImuLog log = ReadImuLog(a.exposure.imu, ParseImuFormat(a.exposure.imu_format));
  PhotoOptions photo;  // the motion is the photo pipeline's, so kernels match the simulation
  photo.exposure = a.exposure.Resolve(camera, log).exposure;  // the sharp photo's EXIF is not it
  photo.translation = a.translation.Make();
  const cv::Mat sharp = ReadImage(a.input, a.linear);
  photo.camera = CameraForImage(camera, sharp.cols, sharp.rows);
  const CameraMotion motion = PhotoMotion(log, photo);
  SimulateOptions options;
  options.noise_sigma = a.noise;
  options.seed = a.seed;
  const cv::Mat blurred = SimulateBlur(sharp, motion, photo.camera, photo.exposure, options);
  WriteImage(a.output, blurred, {.bit_depth = 8, .linear = a.linear});
}
}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "blur a sharp photo with the motion of a gyro log");
  cmd->add_option("SHARP", args->input, "the sharp photo")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "the blurred photo")->required();
  args->exposure.Add(*cmd);
  args->translation.Add(*cmd);
  cmd->add_option("--noise", args->noise, "Gaussian noise sigma in linear light");
  cmd->add_option("--seed", args->seed, "noise seed");
  cmd->add_flag("--linear", args->linear, "the images hold linear values, not sRGB");
  cmd->callback([args] { RunSimulate(*args); });
}

}  // namespace unshake::cli
