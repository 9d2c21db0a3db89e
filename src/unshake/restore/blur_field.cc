#include "unshake/restore/blur_field.h"

#include <opencv2/imgproc.hpp>

#include "unshake/image/convolve.h"
#include "unshake/restore/partition.h"
#include "unshake/util/errors.h"

namespace unshake {

cv::Mat ApplyKernelField(const cv::Mat& latent, const KernelField& field) {
  Require(latent.depth() == CV_32F, "ApplyKernelField needs a CV_32F image");
  Require(latent.cols == field.width() && latent.rows == field.height(),
          "kernel field size differs from the image size");
  const Partition partition(field);
  cv::Mat out = cv::Mat::zeros(latent.size(), latent.type());
  cv::Mat padded;
  const int pad_x = field.MaxRadiusX() + 1, pad_y = field.MaxRadiusY() + 1;
  cv::copyMakeBorder(latent, padded, pad_y, pad_y, pad_x, pad_x, cv::BORDER_REPLICATE);
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const cv::Mat& k = field.kernel(tx, ty);
      const cv::Rect s = partition.Window(tx, ty, k).support;
      const int rx = k.cols / 2, ry = k.rows / 2;
      const cv::Rect src(s.x - rx + pad_x, s.y - ry + pad_y, s.width + 2 * rx, s.height + 2 * ry);
      const cv::Mat blurred = ConvolveFft(padded(src), k)(cv::Rect(rx, ry, s.width, s.height));
      for (int y = 0; y < s.height; ++y) {
        const float* b = blurred.ptr<float>(y);
        float* o = out.ptr<float>(s.y + y) + static_cast<std::size_t>(s.x) * latent.channels();
        for (int x = 0; x < s.width; ++x) {
          const float w = partition.Weight(tx, ty, s.x + x, s.y + y);
          for (int c = 0; c < latent.channels(); ++c) {
            o[x * latent.channels() + c] += w * b[x * latent.channels() + c];
          }
        }
      }
    }
  }
  return out;
}

}  // namespace unshake
