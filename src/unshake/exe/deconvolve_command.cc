// unshake deconvolve: restore an image blurred by one known kernel.
#include <cstdio>
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/exe/output_checks.h"
#include "unshake/image/image_io.h"
#include "unshake/kernel/kernel_field_io.h"
#include "unshake/kernel/kernel_io.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace {
struct DeconvolveArgs {
  std::string input, kernel, output, method = "auto", colour = "auto", forward_model = "auto";
  std::string kernel_field;  // --kernel-field, instead of --kernel
  double noise = -1, regularization = -1, alpha = 2.0 / 3.0;
  int iterations = 0, cg_iterations = -1, polish = 1;
  bool no_boundary = false, summary = false, no_refill = false;
  bool linear = false;
};

// The kernel field of --kernel-field, which must be made for the image's size.
KernelField FieldFor(const DeconvolveArgs& a, const cv::Mat& blurred) {
  KernelField field = ReadKernelField(a.kernel_field);
  if (field.width() != blurred.cols || field.height() != blurred.rows) {
    throw ParseError(a.kernel_field, 1,
                     "the kernel field is for " + std::to_string(field.width()) + "x" +
                         std::to_string(field.height()) + ", the image " + a.input + " is " +
                         std::to_string(blurred.cols) + "x" + std::to_string(blurred.rows));
  }
  return field;
}

void RunDeconvolve(const DeconvolveArgs& a) {
  Require(a.kernel.empty() != a.kernel_field.empty(), "give --kernel or --kernel-field (one)");
  CheckImageOutputPath(a.output, {a.input, a.kernel, a.kernel_field});
  DeconvOptions options;
  options.method = ParseDeconvMethod(a.method);
  options.noise_sigma = a.noise;
  options.iterations = a.iterations;
  options.regularization = a.regularization;
  options.hl_alpha = a.alpha;
  options.cg_iterations = a.cg_iterations;
  options.unknown_boundary = !a.no_boundary;
  options.forward_model = ParseForwardModel(a.forward_model);
  if (a.no_refill) options.hl_refill = 0;
  options.hl_polish = a.polish;
  options.colour = a.colour == "rgb"           ? DeconvColour::kPerChannel
                   : a.colour == "luma-chroma" ? DeconvColour::kLumaChroma
                                               : DeconvColour::kAuto;
  options.progress = TerminalProgress();
  const cv::Mat blurred = ReadImage(a.input, a.linear);
  const DeconvResult result = a.kernel_field.empty()
                                  ? Deconvolve(blurred, ReadKernel(a.kernel), options)
                                  : DeconvolveField(blurred, FieldFor(a, blurred), options);
  EndProgress();
  WriteImage(a.output, result.latent, {.bit_depth = 8, .linear = a.linear});
  if (a.summary) {
    const DeconvSummary& s = result.summary;
    std::printf(
        "{\"method\": \"%s\", \"noise_sigma\": %.6g, \"regularization\": %.6g, "
        "\"windows\": %d, \"masked_windows\": %d, \"cg_iterations\": %d, "
        "\"cg_residual\": %.3g, \"clipped_pixels\": %d, \"forward_model\": \"%s\"}\n",
        MethodName(s.method).c_str(), s.noise_sigma, s.regularization, s.windows, s.masked_windows,
        s.cg_iterations, s.cg_residual, s.clipped_pixels,
        ForwardModelName(s.forward_model).c_str());
  }
}
}  // namespace

void AddDeconvolveCommand(CLI::App& app) {
  auto args = std::make_shared<DeconvolveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "deconvolve", "restore an image blurred by one known kernel or kernel field");
  cmd->add_option("BLURRED", args->input, "the blurred image")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--kernel", args->kernel, "the kernel: CSV of rows or grayscale PNG, odd sizes")
      ->check(CLI::ExistingFile);
  cmd->add_option("--kernel-field", args->kernel_field,
                  "a spatially varying field instead (unshake kernels --field; "
                  "docs/kernel_field.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "the restored image")->required();
  cmd->add_option("--method", args->method, "auto, wiener, gauss, rl, hl");
  cmd->add_option("--colour", args->colour,
                  "auto, rgb (per channel) or luma-chroma (hl on luminance, gauss on chroma)")
      ->check(CLI::IsMember({"auto", "rgb", "luma-chroma"}));
  cmd->add_option("--noise", args->noise, "noise sigma in linear light (default: estimated)");
  cmd->add_option("--iterations", args->iterations,
                  "iterations for rl and hl (default: the method's)");
  cmd->add_option("--regularization", args->regularization,
                  "prior weight λ (hl: 1/data weight); default: chosen from the noise and kernel");
  cmd->add_option("--alpha", args->alpha,
                  "hl: exponent of the hyper-Laplacian prior (default 2/3)");
  cmd->add_option("--cg-iterations", args->cg_iterations,
                  "CG iterations of the masked border solve (default: automatic)");
  cmd->add_flag("--no-boundary", args->no_boundary,
                "reflect and taper at the frame instead of the masked unknown-boundary model");
  cmd->add_flag("--no-refill", args->no_refill, "hl: keep the border data of the first solve");
  cmd->add_option("--polish", args->polish,
                  "hl: Richardson-Lucy iterations from its result (default 1; 0: none)");
  cmd->add_option("--forward-model", args->forward_model,
                  "auto, tiles or eff (refine on the exact model across tiles)")
      ->check(CLI::IsMember({"auto", "tiles", "eff"}));
  cmd->add_flag("--summary", args->summary, "print what the restore did as JSON");
  cmd->add_flag("--linear", args->linear, "the images hold linear values, not sRGB");
  AddProgressOption(*cmd);
  cmd->callback([args] { RunDeconvolve(*args); });
}

}  // namespace unshake::cli
