#include "unshake/pipeline/face_adaptive.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/guard/guard.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

// The kernel of the tile holding the face's centre.
const cv::Mat& KernelAt(const KernelField& field, cv::Point p) {
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      if (field.TileRect(tx, ty).contains(p)) return field.kernel(tx, ty);
    }
  }
  return field.kernel(0, 0);
}

cv::Mat UnsharpMask(const cv::Mat& image, double amount, double sigma_px) {
  cv::Mat smooth;
  cv::GaussianBlur(image, smooth, cv::Size(), sigma_px);
  return image + amount * (image - smooth);
}

}  // namespace

void FaceAdaptiveOptions::Validate() const {
  detection.Validate();
  Require(gentle_noise_scale >= 1 && gentle_noise_scale <= 100,
          "faces: gentle_noise_scale must be in [1, 100]");
  Require(sharpen_amount >= 0 && sharpen_amount <= 4, "faces: sharpen_amount must be in [0, 4]");
  Require(sharpen_sigma_px > 0 && sharpen_sigma_px <= 10,
          "faces: sharpen_sigma_px must be in (0, 10]");
  Require(gentle_above_probability >= 0 && gentle_above_probability <= 1,
          "faces: gentle_above_probability must be in [0, 1]");
  Require(feather_fraction >= 0 && feather_fraction <= 1,
          "faces: feather_fraction must be in [0, 1]");
}

cv::Mat GentleRestoration(const cv::Mat& blurred, const KernelField& field, double noise_sigma,
                          const FaceAdaptiveOptions& options) {
  DeconvOptions gentle;
  gentle.method = DeconvMethod::kGauss;
  gentle.noise_sigma = std::max(noise_sigma, 1e-4) * options.gentle_noise_scale;
  const cv::Mat restored = DeconvolveField(blurred, field, gentle).latent;
  return UnsharpMask(restored, options.sharpen_amount, options.sharpen_sigma_px);
}

cv::Mat FeatheredMask(cv::Size size, const cv::Rect& box, double feather_px) {
  cv::Mat mask(size, CV_32F, cv::Scalar(0));
  mask(box & cv::Rect(0, 0, size.width, size.height)).setTo(1);
  if (feather_px < 0.5) return mask;
  // A box filter of reach r applied twice falls smoothly from 1 to 0 over 4r; the box is first
  // grown by 2r, so the face itself stays at 1 and the fall spans the feather outside it.
  const int reach = static_cast<int>(std::ceil(feather_px / 4));
  cv::Mat grown;
  cv::dilate(mask, grown,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(4 * reach + 1, 4 * reach + 1)));
  const cv::Size window(2 * reach + 1, 2 * reach + 1);
  cv::blur(grown, mask, window, {-1, -1}, cv::BORDER_CONSTANT);
  cv::blur(mask, mask, window, {-1, -1}, cv::BORDER_CONSTANT);
  return mask;
}

bool FacesNeeded(const FaceAdaptiveOptions& options, const FaceClassifier& classifier) {
  return options.enabled && classifier.CanChooseGentle(options.gentle_above_probability);
}

std::vector<Face> MergeFaces(std::vector<Face> faces, const std::vector<Face>& more) {
  for (const Face& f : more) {
    const bool known = std::any_of(faces.begin(), faces.end(), [&](const Face& g) {
      return (f.box_px & g.box_px).area() > 0.3 * std::min(f.box_px.area(), g.box_px.area());
    });
    if (!known) faces.push_back(f);
  }
  return faces;
}

FaceAdaptiveResult AdaptFaces(const cv::Mat& blurred, const cv::Mat& deblurred,
                              const std::vector<Face>& faces_in_blurred, const KernelField& field,
                              double noise_sigma, const FaceAdaptiveOptions& options,
                              const FaceClassifier& classifier) {
  options.Validate();
  FaceAdaptiveResult result;
  result.latent = deblurred;
  if (!FacesNeeded(options, classifier)) return result;
  result.searched = true;
  for (const Face& face : MergeFaces(DetectFaces(deblurred, options.detection), faces_in_blurred)) {
    FaceOutcome o;
    o.face = face;
    const cv::Point centre = (face.box_px.tl() + face.box_px.br()) / 2;
    o.features = MeasureFace(blurred, deblurred, face.box_px, KernelBlurPx(KernelAt(field, centre)),
                             noise_sigma);
    o.gentle_probability = classifier.GentleProbability(o.features);
    o.gentle = o.gentle_probability > options.gentle_above_probability;
    result.faces.push_back(o);
  }
  const bool any_gentle = std::any_of(result.faces.begin(), result.faces.end(),
                                      [](const FaceOutcome& o) { return o.gentle; });
  if (!any_gentle) return result;
  const cv::Mat gentle = GentleRestoration(blurred, field, noise_sigma, options);
  cv::Mat blended = deblurred.clone();
  for (const FaceOutcome& o : result.faces) {
    if (!o.gentle) continue;
    const cv::Mat mask = FeatheredMask(blurred.size(), o.face.box_px,
                                       options.feather_fraction * o.face.box_px.width);
    cv::Mat mask_n;
    cv::merge(std::vector<cv::Mat>(blurred.channels(), mask), mask_n);
    // Scalar::all: a bare 1.0 would be (1, 0, 0, 0) and leave the other channels unweighted.
    blended = blended.mul(cv::Scalar::all(1.0) - mask_n) + gentle.mul(mask_n);
  }
  result.latent = blended;
  return result;
}

nlohmann::json FaceAdaptiveResult::Report() const {
  if (!searched) {
    return {{"searched", false},
            {"reason",
             "the face classifier chooses the full restoration for every face "
             "(docs/faces.md), so no face was looked for"}};
  }
  nlohmann::json list = nlohmann::json::array();
  for (const FaceOutcome& o : faces) {
    const cv::Rect& b = o.face.box_px;
    const FaceFeatures& f = o.features;
    list.push_back({{"box_px", {b.x, b.y, b.width, b.height}},
                    {"score", o.face.score},
                    {"restoration", o.gentle ? "gentle" : "full"},
                    {"gentle_probability", o.gentle_probability},
                    {"features",
                     {{"sharpness_gain", f.sharpness_gain},
                      {"contrast", f.contrast},
                      {"brightness", f.brightness},
                      {"brightness_spread", f.brightness_spread},
                      {"relative_size", f.relative_size},
                      {"blur_px", f.blur_px},
                      {"noise_sigma", f.noise_sigma}}}});
  }
  return {{"searched", true}, {"faces", list}};
}

}  // namespace unshake
