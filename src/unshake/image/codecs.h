// PNG, JPEG and TIFF files as stored (8/16-bit integers, gray or BGR), through libpng,
// libjpeg(-turbo) and libtiff directly. OpenCV's imgcodecs links ~140 shared libraries (GDAL,
// GDCM, codecs we never read), which cost every CLI call ~0.15 s of start-up
// (docs/benchmarks.md, "Session 3 speed").
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>

namespace unshake {

enum class ImageFormat { kPng, kJpeg, kTiff };

// From the extension (.png, .jpg/.jpeg, .tif/.tiff); throws IoError for any other.
ImageFormat FormatFromExtension(const std::filesystem::path& path);

// The file's samples as stored, the format found from its first bytes (PNG, JPEG, TIFF, and
// PNM for reading, as OpenCV read it): CV_8U or CV_16U
// (CV_32F for float TIFF), 1 channel or 3 in OpenCV's BGR order; alpha is dropped, palettes
// and sub-byte gray are expanded. Throws IoError if it is missing or not such an image.
cv::Mat ReadEncodedImage(const std::filesystem::path& path);

// The format a file holds, from its first bytes; none for PNM, other files, or no file.
std::optional<ImageFormat> StoredImageFormat(const std::filesystem::path& path);

// Writes a CV_8U (any format) or CV_16U (PNG, TIFF) image of 1 or 3 (BGR) channels to
// `path` as `format`. PNG: fast compression (Sub filter, deflate level 1); TIFF: LZW.
void WriteEncodedImage(const std::filesystem::path& path, const cv::Mat& image, ImageFormat format,
                       int jpeg_quality = 95);

}  // namespace unshake
