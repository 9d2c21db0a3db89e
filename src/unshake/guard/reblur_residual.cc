#include "unshake/guard/reblur_residual.h"

#include <algorithm>
#include <cmath>

#include "unshake/restore/blur_field.h"
#include "unshake/util/errors.h"

namespace unshake {

ReblurResidual MeasureReblurResidual(const cv::Mat& blurred, const cv::Mat& latent,
                                     const KernelField& field, double noise_sigma, int block_px) {
  Require(blurred.size() == latent.size() && blurred.type() == latent.type(),
          "reblur residual: the latent must match the input");
  Require(block_px >= 8, "reblur residual: blocks must be at least 8 px");
  cv::Mat difference = ApplyKernelField(latent, field) - blurred;
  ReblurResidual r;
  r.block_px = block_px;
  const int bx = (blurred.cols + block_px - 1) / block_px, by = (blurred.rows + block_px - 1) / block_px;
  r.ratio = cv::Mat(by, bx, CV_32FC1, cv::Scalar(0));
  r.valid = cv::Mat(by, bx, CV_8UC1, cv::Scalar(0));
  const int margin_x = field.MaxRadiusX(), margin_y = field.MaxRadiusY();
  const double sigma = std::max(noise_sigma, 1e-4);
  for (int y = 0; y < by; ++y) {
    for (int x = 0; x < bx; ++x) {
      const cv::Rect block = cv::Rect(x * block_px, y * block_px, block_px, block_px) &
                             cv::Rect(0, 0, blurred.cols, blurred.rows);
      const cv::Scalar mean_square = cv::mean(difference(block).mul(difference(block)));
      double sum = 0;
      for (int c = 0; c < blurred.channels(); ++c) sum += mean_square[c];
      r.ratio.at<float>(y, x) = static_cast<float>(std::sqrt(sum / blurred.channels()) / sigma);
      r.valid.at<uchar>(y, x) = block.x >= margin_x && block.y >= margin_y &&
                                block.br().x <= blurred.cols - margin_x &&
                                block.br().y <= blurred.rows - margin_y;
    }
  }
  return r;
}

}  // namespace unshake
