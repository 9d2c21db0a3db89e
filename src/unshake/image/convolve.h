// Convolution in the kernel convention of DESIGN.md: B = L ⊛ k, k odd-sized, centre at
// ((w-1)/2, (h-1)/2), so B(p) = Σ_d k(c + d) L(p - d).
#pragma once

#include <opencv2/core.hpp>

#include "unshake/image/fft.h"

namespace unshake {

// Direct convolution, per channel, with replicated borders (the reference implementation).
cv::Mat ConvolveDirect(const cv::Mat& image, const cv::Mat& kernel);

// The same by FFT, per channel, with the image padded by replication.
cv::Mat ConvolveFft(const cv::Mat& image, const cv::Mat& kernel);

// The transfer function of `kernel` on a rows x cols periodic grid (psf2otf): the kernel's
// centre pixel lands on (0, 0). `kernel` is CV_32FC1 and must fit in the grid.
ComplexBuffer KernelSpectrum(const cv::Mat& kernel, int rows, int cols);

// The spectrum of a CV_32FC1 image already of the transform's size.
void ForwardFft(const RealFft2d& fft, const cv::Mat& image, RealBuffer& scratch,
                ComplexBuffer& spectrum);

}  // namespace unshake
