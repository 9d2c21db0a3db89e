// Where the faces are: dlib's HOG frontal-face detector (Dalal–Triggs features with a linear
// classifier, trained by dlib on labelled faces; no model file needed).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace unshake {

struct FaceDetectionOptions {
  // The detector finds faces of about 80 px and up; the image is scaled so that faces of
  // `min_face_px` reach that size (and no larger than needed, so large photos run fast).
  int min_face_px = 40;
  // Above this detector score a window is a face (dlib's own threshold is 0).
  double min_score = 0.0;

  void Validate() const;
};

struct Face {
  cv::Rect box_px;  // in the image's pixels, clipped to the image
  double score = 0;
};

// The faces in `linear_image` (linear light, 1 or 3 channels), largest first.
std::vector<Face> DetectFaces(const cv::Mat& linear_image,
                              const FaceDetectionOptions& options = {});

}  // namespace unshake
