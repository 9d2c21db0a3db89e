// unshake eval: PSNR and SSIM of images against a reference, as JSON on stdout.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "unshake/exe/commands.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace {
struct EvalArgs {
  std::string reference;
  std::vector<std::string> images;
  int border = 0;
};

void RunEval(const EvalArgs& a) {
  const cv::Mat ref = ReadImage(a.reference, true);
  nlohmann::json out = {
      {"reference", a.reference}, {"border", a.border}, {"images", nlohmann::json::array()}};
  for (const auto& path : a.images) {
    const cv::Mat img = ReadImage(path, true);
    if (img.size() != ref.size() || img.channels() != ref.channels()) {
      throw std::invalid_argument(path + ": size or channels differ from the reference " +
                                  a.reference);
    }
    // Measured on the stored (sRGB) code values, as image-quality tools do.
    out["images"].push_back({{"image", path},
                             {"psnr_db", Psnr(ref, img, a.border)},
                             {"ssim", Ssim(ref, img, a.border)}});
  }
  std::cout << out.dump(1) << std::endl;
}
}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "PSNR/SSIM of images against a reference, as JSON");
  cmd->add_option("REFERENCE", args->reference, "the sharp reference")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("IMAGE", args->images, "images to measure")->required()->check(CLI::ExistingFile);
  cmd->add_option("--border", args->border, "ignore this many pixels at each edge");
  cmd->callback([args] { RunEval(*args); });
}

}  // namespace unshake::cli
