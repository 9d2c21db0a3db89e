#include "unshake/image/image_io.h"

#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unshake/image/codecs.h"
#include "unshake/image/color.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

// 8- and 16-bit decoding through a table: exact, and far cheaper than pow per pixel.
const std::vector<float>& DecodeTable(int levels) {
  static const auto make = [](int n) {
    std::vector<float> t(n);
    for (int i = 0; i < n; ++i) t[i] = SrgbToLinear(static_cast<float>(i) / (n - 1));
    return t;
  };
  static const std::vector<float> t8 = make(256);
  static const std::vector<float> t16 = make(65536);
  return levels == 256 ? t8 : t16;
}

template <typename T>
cv::Mat Decode(const cv::Mat& raw, bool linear) {
  const int levels = sizeof(T) == 1 ? 256 : 65536;
  const std::vector<float>& table = DecodeTable(levels);
  cv::Mat out(raw.size(), CV_MAKETYPE(CV_32F, raw.channels()));
  const int n = raw.cols * raw.channels();
  const float scale = 1.0f / (levels - 1);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < raw.rows; ++y) {
    const T* src = raw.ptr<T>(y);
    float* dst = out.ptr<float>(y);
    for (int i = 0; i < n; ++i) dst[i] = linear ? src[i] * scale : table[src[i]];
  }
  return out;
}

// Linear float -> sRGB code values through a fine table of the encoding curve.
template <typename T>
cv::Mat Encode(const cv::Mat& image, bool linear) {
  constexpr int kTable = 1 << 16;
  const double levels = sizeof(T) == 1 ? 255.0 : 65535.0;
  static const std::vector<float> curve = [] {
    std::vector<float> c(kTable + 1);
    for (int i = 0; i <= kTable; ++i) c[i] = LinearToSrgb(static_cast<float>(i) / kTable);
    return c;
  }();
  cv::Mat out(image.size(), CV_MAKETYPE(sizeof(T) == 1 ? CV_8U : CV_16U, image.channels()));
  const int n = image.cols * image.channels();
#pragma omp parallel for schedule(static)
  for (int y = 0; y < image.rows; ++y) {
    const float* src = image.ptr<float>(y);
    T* dst = out.ptr<T>(y);
    for (int i = 0; i < n; ++i) {
      float v = std::isfinite(src[i]) ? std::clamp(src[i], 0.0f, 1.0f) : 0.0f;
      if (!linear) {
        // Interpolate the curve: it is steep near 0, where a plain lookup would band.
        const float f = v * kTable;
        const int j = std::min(static_cast<int>(f), kTable - 1);
        const float a = f - j;
        v = curve[j] + a * (curve[j + 1] - curve[j]);
      }
      // v ≥ 0, so floor(x + 0.5) is lround(x) (exact in double), without lround's libm call.
      dst[i] = static_cast<T>(static_cast<int>(v * levels + 0.5));
    }
  }
  return out;
}

}  // namespace

cv::Mat ReadImage(const std::filesystem::path& path, bool linear) {
  const cv::Mat raw = ReadEncodedImage(path);  // 1 or 3 channels
  switch (raw.depth()) {
    case CV_8U:
      return Decode<uint8_t>(raw, linear);
    case CV_16U:
      return Decode<uint16_t>(raw, linear);
    case CV_32F: {
      cv::Mat f;
      raw.convertTo(f, CV_32F);
      return linear ? f : SrgbToLinear(f);
    }
    default:
      throw IoError(path.string(), "unsupported sample type (need 8 or 16 bit)");
  }
}

cv::Mat EncodeForWriting(const cv::Mat& image, const WriteImageOptions& options) {
  Require(image.depth() == CV_32F, "WriteImage needs a CV_32F image");
  Require(options.bit_depth == 8 || options.bit_depth == 16, "bit depth must be 8 or 16");
  return options.bit_depth == 8 ? Encode<uint8_t>(image, options.linear)
                                : Encode<uint16_t>(image, options.linear);
}

cv::Mat QuantizeLikeFile(const cv::Mat& image, const WriteImageOptions& options) {
  const cv::Mat encoded = EncodeForWriting(image, options);
  return options.bit_depth == 8 ? Decode<uint8_t>(encoded, options.linear)
                                : Decode<uint16_t>(encoded, options.linear);
}

void WriteImage(const std::filesystem::path& path, const cv::Mat& image,
                const WriteImageOptions& options) {
  const ImageFormat format = FormatFromExtension(path);
  Require(format != ImageFormat::kJpeg || options.bit_depth == 8,
          path.string() + ": JPEG holds only 8 bits");
  const cv::Mat encoded = EncodeForWriting(image, options);
  WriteAtomically(path, [&](const std::filesystem::path& temp) {
    WriteEncodedImage(temp, encoded, format, options.jpeg_quality);
  });
}

}  // namespace unshake
