#include "unshake/image/convolve.h"

#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"

namespace unshake {

static void CheckKernel(const cv::Mat& kernel) {
  Require(kernel.type() == CV_32FC1, "kernel must be CV_32FC1");
  Require(kernel.rows % 2 == 1 && kernel.cols % 2 == 1, "kernel sizes must be odd");
}

cv::Mat ConvolveDirect(const cv::Mat& image, const cv::Mat& kernel) {
  CheckKernel(kernel);
  cv::Mat flipped, out;
  cv::flip(kernel, flipped, -1);  // filter2D correlates
  cv::filter2D(image, out, CV_32F, flipped, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  return out;
}

ComplexBuffer KernelSpectrum(const cv::Mat& kernel, int rows, int cols) {
  CheckKernel(kernel);
  Require(kernel.rows <= rows && kernel.cols <= cols, "kernel larger than the FFT grid");
  const RealFft2d& fft = RealFft2d::Get(rows, cols);
  RealBuffer grid(static_cast<std::size_t>(rows) * cols, 0.0f);
  const int cy = kernel.rows / 2, cx = kernel.cols / 2;
  for (int y = 0; y < kernel.rows; ++y) {
    const int gy = ((y - cy) % rows + rows) % rows;
    for (int x = 0; x < kernel.cols; ++x) {
      const int gx = ((x - cx) % cols + cols) % cols;
      grid[static_cast<std::size_t>(gy) * cols + gx] += kernel.at<float>(y, x);
    }
  }
  ComplexBuffer spectrum(fft.spectrum_size());
  fft.Forward(grid.data(), spectrum.data());
  return spectrum;
}

void ForwardFft(const RealFft2d& fft, const cv::Mat& image, RealBuffer& scratch,
                ComplexBuffer& spectrum) {
  Require(image.type() == CV_32FC1 && image.rows == fft.rows() && image.cols == fft.cols(),
          "image does not match the FFT size");
  scratch.resize(static_cast<std::size_t>(fft.rows()) * fft.cols());
  spectrum.resize(fft.spectrum_size());
  for (int y = 0; y < image.rows; ++y) {
    const float* src = image.ptr<float>(y);
    std::copy(src, src + image.cols, scratch.data() + static_cast<std::size_t>(y) * image.cols);
  }
  fft.Forward(scratch.data(), spectrum.data());
}

cv::Mat ConvolveFft(const cv::Mat& image, const cv::Mat& kernel) {
  CheckKernel(kernel);
  const int ry = kernel.rows / 2, rx = kernel.cols / 2;
  const int rows = FastFftSize(image.rows + 2 * ry), cols = FastFftSize(image.cols + 2 * rx);
  const RealFft2d& fft = RealFft2d::Get(rows, cols);
  const ComplexBuffer otf = KernelSpectrum(kernel, rows, cols);
  std::vector<cv::Mat> channels;
  cv::split(image, channels);
  RealBuffer scratch;
  ComplexBuffer spectrum;
  for (cv::Mat& channel : channels) {
    cv::Mat padded;
    cv::copyMakeBorder(channel, padded, ry, rows - image.rows - ry, rx, cols - image.cols - rx,
                       cv::BORDER_REPLICATE);
    ForwardFft(fft, padded, scratch, spectrum);
    const float scale = 1.0f / (static_cast<float>(rows) * cols);
    for (std::size_t i = 0; i < spectrum.size(); ++i) spectrum[i] *= otf[i] * scale;
    fft.Inverse(spectrum.data(), scratch.data());
    cv::Mat full(rows, cols, CV_32F, scratch.data());
    channel = full(cv::Rect(rx, ry, image.cols, image.rows)).clone();
  }
  cv::Mat out;
  cv::merge(channels, out);
  return out;
}

}  // namespace unshake
