// Reading and writing photos as linear-light float images (DESIGN.md, "Conventions").
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace unshake {

// Reads an 8/16-bit PNG, JPEG or TIFF (gray or colour; alpha is dropped) into CV_32FC1 or
// CV_32FC3 (OpenCV's BGR order) in [0, 1]. sRGB is converted to linear unless `linear` is set.
// Throws IoError if the file is missing or not an image.
cv::Mat ReadImage(const std::filesystem::path& path, bool linear = false);

struct WriteImageOptions {
  int bit_depth = 8;    // 8 or 16 (16 only for PNG and TIFF)
  bool linear = false;  // write linear values instead of sRGB
  int jpeg_quality = 95;
};

// Writes a linear CV_32F image, clamped to [0, 1]; the format comes from the extension.
// Writes to a temporary and renames, so a failure leaves nothing behind.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image,
                const WriteImageOptions& options = {});

// The 8- or 16-bit encoding of a linear image as WriteImage would store it (no file).
cv::Mat EncodeForWriting(const cv::Mat& image, const WriteImageOptions& options);

// What a linear image becomes after a round trip through an 8-bit sRGB file (simulations).
cv::Mat QuantizeLikeFile(const cv::Mat& image, const WriteImageOptions& options = {});

}  // namespace unshake
