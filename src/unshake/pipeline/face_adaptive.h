// Face-adaptive deblurring: faces are where a viewer looks first, and where ringing or a wrong
// kernel's ghost is least forgiven. Each face found in the deblurred photo is given the full
// restoration or a gentle one (a Gaussian-prior deconvolution with a stronger prior, then an
// unsharp mask), as the face classifier decides from the face's features, and blended back
// with a feathered mask.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "unshake/faces/face_classifier.h"
#include "unshake/faces/face_detection.h"
#include "unshake/kernel/kernel_field.h"
#include "unshake/restore/deconvolve.h"

namespace unshake {

struct FaceAdaptiveOptions {
  bool enabled = true;
  FaceDetectionOptions detection;
  // The gentle restoration: the Gaussian prior at this multiple of the photo's noise...
  double gentle_noise_scale = 2.0;
  // ...then an unsharp mask: amount and Gaussian σ in px.
  double sharpen_amount = 0.6;
  double sharpen_sigma_px = 1.2;
  double gentle_above_probability = 0.5;
  // The blend mask's feathering, as a fraction of the face's width.
  double feather_fraction = 0.2;

  void Validate() const;
};

struct FaceOutcome {
  Face face;
  FaceFeatures features;
  double gentle_probability = 0;
  bool gentle = false;
};

// The gentle restoration of the whole photo (used where a face chooses it).
cv::Mat GentleRestoration(const cv::Mat& blurred, const KernelField& field, double noise_sigma,
                          const FaceAdaptiveOptions& options);

// A mask in [0, 1]: 1 over `box`, falling smoothly to 0 over `feather_px` outside it.
cv::Mat FeatheredMask(cv::Size size, const cv::Rect& box, double feather_px);

// Whether the photo's faces need finding: only where the classifier could choose gentle.
bool FacesNeeded(const FaceAdaptiveOptions& options,
                 const FaceClassifier& classifier = FaceClassifier::Trained());

struct FaceAdaptiveResult {
  cv::Mat latent;         // the deblurred photo with the faces that chose gentle blended in
  bool searched = false;  // false: FacesNeeded said no (the report says why)
  std::vector<FaceOutcome> faces;
  nlohmann::json Report() const;
};

// `faces`, and those of `more` that overlap none of them (by 30% of the smaller box).
std::vector<Face> MergeFaces(std::vector<Face> faces, const std::vector<Face>& more);

// Decides and blends each face of `deblurred` (the full restoration of `blurred` with
// `field`): the faces found in it, and those of `faces_in_blurred` it lost (a face the
// restoration damaged is the one that most needs the gentle choice). The pipeline finds the
// blurred photo's faces while it restores, on the core the restoration leaves idle at times.
FaceAdaptiveResult AdaptFaces(const cv::Mat& blurred, const cv::Mat& deblurred,
                              const std::vector<Face>& faces_in_blurred, const KernelField& field,
                              double noise_sigma, const FaceAdaptiveOptions& options,
                              const FaceClassifier& classifier = FaceClassifier::Trained());

}  // namespace unshake
