#include "unshake/restore/noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

// |r| of a non-negative float as its bit pattern: for values ≥ 0 the order of the patterns is
// the order of the values, so the top bits bin them in order.
uint32_t Bits(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
constexpr int kBinShift = 16;  // 65536 bins of the top 16 bits
// Below this many values one thread does it: a parallel region and a histogram per thread cost
// more than they save.
constexpr std::size_t kParallelValues = 1 << 18;

// The sum of the `keep` smallest |response| values, selected exactly: a histogram of their top bits
// finds the bin that holds the keep-th, every value below it is summed, and that bin's values are
// selected one by one. Rows run in parallel; sums are per row and then in row order, so the result
// does not depend on the thread count.
double SumOfSmallest(const cv::Mat& response, std::size_t keep) {
  const int rows = response.rows, cols = response.cols;
  const bool parallel = static_cast<std::size_t>(rows) * cols > kParallelValues;
  std::vector<std::size_t> histogram(std::size_t{1} << (32 - kBinShift), 0);
#pragma omp parallel if (parallel)
  {
    std::vector<std::size_t> mine(histogram.size(), 0);
#pragma omp for schedule(static) nowait
    for (int y = 0; y < rows; ++y) {
      const float* r = response.ptr<float>(y);
      for (int x = 0; x < cols; ++x) ++mine[Bits(std::fabs(r[x])) >> kBinShift];
    }
#pragma omp critical(unshake_noise_histogram)
    for (std::size_t b = 0; b < mine.size(); ++b) histogram[b] += mine[b];
  }
  std::size_t below = 0, bin = 0;
  while (bin < histogram.size() && below + histogram[bin] <= keep) below += histogram[bin++];
  std::vector<double> row_sums(rows, 0.0);
  std::vector<std::vector<float>> in_bin(rows);
#pragma omp parallel for schedule(static) if (parallel)
  for (int y = 0; y < rows; ++y) {
    const float* r = response.ptr<float>(y);
    double s = 0;
    for (int x = 0; x < cols; ++x) {
      const float v = std::fabs(r[x]);
      const std::size_t b = Bits(v) >> kBinShift;
      if (b < bin) s += v;
      if (b == bin) in_bin[y].push_back(v);
    }
    row_sums[y] = s;
  }
  double sum = 0;
  for (double s : row_sums) sum += s;
  std::vector<float> last;
  for (const std::vector<float>& v : in_bin) last.insert(last.end(), v.begin(), v.end());
  const std::size_t rest = std::min(keep - below, last.size());
  std::nth_element(last.begin(), last.begin() + rest, last.end());
  for (std::size_t i = 0; i < rest; ++i) sum += last[i];
  return sum;
}

// The mask [1 −2 1; −2 4 −2; 1 −2 1] (the outer product of [1 −2 1] with itself) on the
// interior (rows and columns 1 .. size − 2), where it needs no border: an image 2 px smaller.
// Rows in parallel (filter2D runs on one core).
cv::Mat InteriorResponse(const cv::Mat& grey) {
  cv::Mat response(grey.rows - 2, grey.cols - 2, CV_32F);
  const bool parallel = grey.total() > kParallelValues;
#pragma omp parallel for schedule(static) if (parallel)
  for (int y = 1; y < grey.rows - 1; ++y) {
    const float* up = grey.ptr<float>(y - 1);
    const float* row = grey.ptr<float>(y);
    const float* down = grey.ptr<float>(y + 1);
    float* r = response.ptr<float>(y - 1);
    for (int x = 1; x < grey.cols - 1; ++x) {
      const float a = up[x - 1] - 2 * up[x] + up[x + 1];
      const float b = row[x - 1] - 2 * row[x] + row[x + 1];
      const float c = down[x - 1] - 2 * down[x] + down[x + 1];
      r[x - 1] = a - 2 * b + c;
    }
  }
  return response;
}

}  // namespace

double EstimateNoiseSigma(const cv::Mat& image) {
  Require(image.depth() == CV_32F && (image.channels() == 1 || image.channels() == 3) &&
              image.rows >= 3 && image.cols >= 3,
          "noise estimate needs a CV_32F grey or BGR image of at least 3x3");
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = image;
  const cv::Mat response = InteriorResponse(gray);
  // Mean of |response| over the quietest 90%: for Gaussian noise the mask's response has
  // std 6σ, so E|r| = 6σ·sqrt(2/π); trimming the top 10% scales that by a known factor.
  const std::size_t values = static_cast<std::size_t>(gray.rows - 2) * (gray.cols - 2);
  const std::size_t keep = values * 9 / 10;
  const double trimmed_mean = SumOfSmallest(response, keep) / std::max<std::size_t>(keep, 1);
  // For |N(0, s²)| the mean below its 90% quantile is 0.6573·s (vs 0.7979·s untrimmed).
  return trimmed_mean / (6.0 * 0.6573);
}

}  // namespace unshake
