#include "unshake/kernel/kernel_io.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <opencv2/imgproc.hpp>

#include "unshake/image/codecs.h"
#include "unshake/kernel/blur_limits.h"
#include "unshake/sensor/text_table.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

static cv::Mat Normalize(const std::filesystem::path& path, cv::Mat k) {
  // The longest blur unshake restores is kMaxBlurExtentPx from the centre: a 64 MP "kernel"
  // image would ask the deconvolution for windows of gigabytes.
  const int max_side = 2 * static_cast<int>(kMaxBlurExtentPx) + 1;
  if (k.rows > max_side || k.cols > max_side) {
    throw ParseError(path.string(), 0,
                     "kernel size " + std::to_string(k.cols) + "x" + std::to_string(k.rows) +
                         " is over " + std::to_string(max_side) + " px a side (a blur of " +
                         std::to_string(static_cast<int>(kMaxBlurExtentPx)) + " px)");
  }
  if (k.rows % 2 == 0 || k.cols % 2 == 0) {
    throw ParseError(path.string(), 0,
                     "kernel size " + std::to_string(k.cols) + "x" + std::to_string(k.rows) +
                         " must be odd in both directions");
  }
  double total = 0;
  for (int y = 0; y < k.rows; ++y) {
    for (int x = 0; x < k.cols; ++x) {
      const float v = k.at<float>(y, x);
      if (!std::isfinite(v) || v < 0) {
        throw ParseError(path.string(), 0, "kernel values must be finite and non-negative");
      }
      total += v;
    }
  }
  if (total <= 0) throw ParseError(path.string(), 0, "kernel sums to zero");
  return k / total;
}

cv::Mat ReadKernel(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "no such file");
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  if (ext == ".csv" || ext == ".txt") {
    const Table table = ReadTable(path);
    if (!table.header.empty())
      throw ParseError(path.string(), 1, "kernel CSV must hold only numbers");
    if (table.rows.empty()) throw ParseError(path.string(), 0, "kernel CSV is empty");
    const std::size_t cols = table.rows[0].values.size();
    cv::Mat k(static_cast<int>(table.rows.size()), static_cast<int>(cols), CV_32F);
    for (std::size_t y = 0; y < table.rows.size(); ++y) {
      const TableRow& row = table.rows[y];
      if (row.values.size() != cols) {
        throw ParseError(path.string(), row.line,
                         "row has " + std::to_string(row.values.size()) +
                             " values, the first has " + std::to_string(cols));
      }
      for (std::size_t x = 0; x < cols; ++x) {
        k.at<float>(static_cast<int>(y), static_cast<int>(x)) = static_cast<float>(row.values[x]);
      }
    }
    return Normalize(path, k);
  }
  cv::Mat raw;
  try {
    raw = ReadEncodedImage(path);
  } catch (const IoError&) {
    throw IoError(path.string(), "not a readable kernel image (CSV or PNG)");
  }
  if (raw.channels() == 3) cv::cvtColor(raw, raw, cv::COLOR_BGR2GRAY);
  cv::Mat k;
  raw.convertTo(k, CV_32F);
  return Normalize(path, k);
}

void WriteKernel(const std::filesystem::path& path, const cv::Mat& kernel) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  WriteAtomically(path, [&](const std::filesystem::path& temp) {
    if (ext == ".csv") {
      std::ofstream out(temp);
      out << std::setprecision(9);
      for (int y = 0; y < kernel.rows; ++y) {
        for (int x = 0; x < kernel.cols; ++x) out << (x ? "," : "") << kernel.at<float>(y, x);
        out << "\n";
      }
      if (!out) throw IoError(path.string(), "could not write");
    } else {
      double max_value;
      cv::minMaxLoc(kernel, nullptr, &max_value);
      cv::Mat png;
      kernel.convertTo(png, CV_8U, max_value > 0 ? 255.0 / max_value : 0.0);
      WriteEncodedImage(temp, png, FormatFromExtension(path));
    }
  });
}

}  // namespace unshake
