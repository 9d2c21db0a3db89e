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
  cv::Mat out(latent.size(), latent.type(), cv::Scalar::all(0));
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

static cv::Mat TileWeights(const Partition& partition, int tx, int ty, cv::Size size,
                           int channels) {
  cv::Mat w(size, CV_32FC(channels));
  for (int y = 0; y < size.height; ++y) {
    float* row = w.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const float v = partition.Weight(tx, ty, x, y);
      for (int c = 0; c < channels; ++c) row[x * channels + c] = v;
    }
  }
  return w;
}

cv::Mat ApplyEff(const cv::Mat& latent, const KernelField& field) {
  Require(latent.depth() == CV_32F, "ApplyEff needs a CV_32F image");
  Require(latent.cols == field.width() && latent.rows == field.height(),
          "kernel field size differs from the image size");
  const Partition partition(field);
  cv::Mat out = cv::Mat::zeros(latent.size(), latent.type());
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const cv::Mat weighted =
          latent.mul(TileWeights(partition, tx, ty, latent.size(), latent.channels()));
      cv::Mat flipped, blurred;
      cv::flip(field.kernel(tx, ty), flipped, -1);  // filter2D correlates
      cv::filter2D(weighted, blurred, CV_32F, flipped, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
      out += blurred;
    }
  }
  return out;
}

cv::Mat ApplyEffAdjoint(const cv::Mat& blurred, const KernelField& field) {
  Require(blurred.depth() == CV_32F, "ApplyEffAdjoint needs a CV_32F image");
  Require(blurred.cols == field.width() && blurred.rows == field.height(),
          "kernel field size differs from the image size");
  const Partition partition(field);
  cv::Mat out = cv::Mat::zeros(blurred.size(), blurred.type());
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      cv::Mat correlated;
      cv::filter2D(blurred, correlated, CV_32F, field.kernel(tx, ty), cv::Point(-1, -1), 0,
                   cv::BORDER_CONSTANT);
      out += correlated.mul(TileWeights(partition, tx, ty, blurred.size(), blurred.channels()));
    }
  }
  return out;
}

}  // namespace unshake
