#include "unshake/image/channels.h"

#include <algorithm>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

// f(first, end) for bands of 64 rows, in parallel where the image holds over 4 MB (below, the
// parallel region costs more than it saves).
template <class BandFunction>
void ForEachBand(const cv::Size& size, std::size_t bytes_per_row, const BandFunction& f) {
  constexpr int kRows = 64;
  constexpr std::size_t kParallelBytes = 4 << 20;
  const int bands = (size.height + kRows - 1) / kRows;
  const bool parallel = bytes_per_row * size.height > kParallelBytes;
#pragma omp parallel for schedule(static) if (parallel)
  for (int b = 0; b < bands; ++b) f(b * kRows, std::min(size.height, (b + 1) * kRows));
}

}  // namespace

std::vector<cv::Mat> SplitChannels(const cv::Mat& image) {
  const int channels = image.channels();
  if (channels == 1) return {image.clone()};
  std::vector<cv::Mat> out(channels);
  for (cv::Mat& c : out) c.create(image.size(), image.depth());
  ForEachBand(image.size(), image.cols * image.elemSize(), [&](int first, int end) {
    std::vector<cv::Mat> bands(channels);
    for (int c = 0; c < channels; ++c) bands[c] = out[c].rowRange(first, end);
    cv::split(image.rowRange(first, end), bands.data());
  });
  return out;
}

cv::Mat MergeChannels(const std::vector<cv::Mat>& channels) {
  Require(!channels.empty(), "merging channels: none given");
  const cv::Mat& first = channels[0];
  for (const cv::Mat& c : channels) {
    Require(c.size() == first.size() && c.type() == first.type() && c.channels() == 1,
            "merging channels: they must be single-channel images of one size and depth");
  }
  const int count = static_cast<int>(channels.size());
  cv::Mat out(first.size(), CV_MAKETYPE(first.depth(), count));
  ForEachBand(first.size(), out.cols * out.elemSize(), [&](int begin, int end) {
    std::vector<cv::Mat> bands(count);
    for (int c = 0; c < count; ++c) bands[c] = channels[c].rowRange(begin, end);
    cv::Mat dst = out.rowRange(begin, end);
    cv::merge(bands.data(), bands.size(), dst);
  });
  return out;
}

cv::Mat ZerosOnAllCores(cv::Size size, int type) {
  cv::Mat out(size, type);
  ForEachBand(size, size.width * out.elemSize(),
              [&](int first, int end) { out.rowRange(first, end).setTo(cv::Scalar::all(0)); });
  return out;
}

}  // namespace unshake
