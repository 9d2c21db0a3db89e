// Kernel files (DESIGN.md): CSV of rows or 8/16-bit grayscale PNG, odd width and height,
// centre pixel ((w-1)/2, (h-1)/2), normalized to sum 1 on reading.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace unshake {

// Throws IoError / ParseError naming the file (and line for CSV): even sizes, negative or
// non-finite values, ragged rows, or a zero sum.
cv::Mat ReadKernel(const std::filesystem::path& path);

// CSV (full float precision) or PNG (8-bit, scaled so the maximum is 255), by extension.
void WriteKernel(const std::filesystem::path& path, const cv::Mat& kernel);

}  // namespace unshake
