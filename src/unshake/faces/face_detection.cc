#include "unshake/faces/face_detection.h"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/image/color.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

// dlib's detector scans 80×80 windows over a pyramid that only shrinks.
constexpr int kDetectorWindowPx = 80;
// The scaled image's size cap: HOG scanning costs ~0.1 s per megapixel here, and a 12 MP photo
// scaled for 40 px faces would be 48 MP. Above the cap the smallest face found grows.
constexpr double kMaxScannedPixels = 4e6;

// The luminance in sRGB code values, as the detector was trained on ordinary photos.
cv::Mat GrayCodeValues(const cv::Mat& linear_image, double scale) {
  cv::Mat gray;
  if (linear_image.channels() == 3) {
    cv::cvtColor(linear_image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = linear_image;
  }
  cv::Mat srgb = LinearToSrgb(gray), resized, bytes;
  cv::resize(srgb, resized, cv::Size(), scale, scale,
             scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  resized.convertTo(bytes, CV_8U, 255.0);
  return bytes;
}

}  // namespace

void FaceDetectionOptions::Validate() const {
  Require(min_face_px >= 8 && min_face_px <= 4096,
          "face detection: min_face_px must be in [8, 4096]");
  Require(std::isfinite(min_score), "face detection: min_score must be finite");
}

std::vector<Face> DetectFaces(const cv::Mat& linear_image, const FaceDetectionOptions& options) {
  options.Validate();
  Require(linear_image.depth() == CV_32F &&
              (linear_image.channels() == 1 || linear_image.channels() == 3),
          "face detection needs a float image of 1 or 3 channels");
  const double pixels = static_cast<double>(linear_image.cols) * linear_image.rows;
  const double scale = std::min(static_cast<double>(kDetectorWindowPx) / options.min_face_px,
                                std::sqrt(kMaxScannedPixels / pixels));
  const cv::Mat gray = GrayCodeValues(linear_image, scale);
  dlib::cv_image<unsigned char> image(gray);
  // One detector per call: dlib's scanner keeps per-call state and is not thread-safe.
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  std::vector<dlib::rect_detection> detections;
  detector(image, detections, options.min_score);
  std::vector<Face> faces;
  const cv::Rect bounds(0, 0, linear_image.cols, linear_image.rows);
  for (const dlib::rect_detection& d : detections) {
    const dlib::rectangle& r = d.rect;
    cv::Rect box(cvRound(r.left() / scale), cvRound(r.top() / scale), cvRound(r.width() / scale),
                 cvRound(r.height() / scale));
    box &= bounds;
    if (box.area() > 0) faces.push_back({box, d.detection_confidence});
  }
  std::sort(faces.begin(), faces.end(),
            [](const Face& a, const Face& b) { return a.box_px.area() > b.box_px.area(); });
  return faces;
}

}  // namespace unshake
