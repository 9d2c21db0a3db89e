// unshake deconvolve: restore an image blurred by one known kernel.
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/kernel_io.h"
#include "unshake/restore/deconvolve.h"

namespace unshake::cli {

namespace {
struct DeconvolveArgs {
  std::string input, kernel, output, method = "auto";
  double noise = -1;
  int iterations = 0;
  bool linear = false;
};

void RunDeconvolve(const DeconvolveArgs& a) {
  CheckOutput(a.output, {a.input, a.kernel});
  DeconvOptions options;
  options.method = ParseDeconvMethod(a.method);
  options.noise_sigma = a.noise;
  options.iterations = a.iterations;
  options.progress = TerminalProgress();
  const cv::Mat kernel = ReadKernel(a.kernel);
  const cv::Mat blurred = ReadImage(a.input, a.linear);
  const DeconvResult result = Deconvolve(blurred, kernel, options);
  EndProgress();
  WriteImage(a.output, result.latent, {.bit_depth = 8, .linear = a.linear});
}
}  // namespace

void AddDeconvolveCommand(CLI::App& app) {
  auto args = std::make_shared<DeconvolveArgs>();
  CLI::App* cmd = app.add_subcommand("deconvolve", "restore an image blurred by one known kernel");
  cmd->add_option("BLURRED", args->input, "the blurred image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--kernel", args->kernel, "the kernel: CSV of rows or grayscale PNG, odd sizes")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "the restored image")->required();
  cmd->add_option("--method", args->method, "auto, wiener, gauss, rl, hl");
  cmd->add_option("--noise", args->noise, "noise sigma in linear light (default: estimated)");
  cmd->add_option("--iterations", args->iterations, "iterations for rl and hl (default: the method's)");
  cmd->add_flag("--linear", args->linear, "the images hold linear values, not sRGB");
  cmd->callback([args] { RunDeconvolve(*args); });
}

}  // namespace unshake::cli
