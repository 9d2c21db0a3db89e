#include "unshake/image/fft.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "unshake/image/fft_wisdom_shapes.h"

namespace unshake {
namespace {

TEST(FftWisdom, ShapesAreEfficientNearSquareSizes) {
  const auto shapes = WisdomFftShapes();
  EXPECT_GT(shapes.size(), 500u);
  for (const auto& [rows, cols] : shapes) {
    EXPECT_EQ(EfficientFftSize(rows), rows);
    EXPECT_EQ(EfficientFftSize(cols), cols);
    EXPECT_LE(std::max(rows, cols), kWisdomLargeMaxAspect * std::min(rows, cols));
  }
  EXPECT_TRUE(IsWisdomFftShape(96, 96));
  EXPECT_TRUE(IsWisdomFftShape(108, 120));
  EXPECT_TRUE(IsWisdomFftShape(360, 540));   // a 6 MP photo's coarse tile
  EXPECT_FALSE(IsWisdomFftShape(98, 98));    // 7²
  EXPECT_FALSE(IsWisdomFftShape(97, 97));    // odd
  EXPECT_FALSE(IsWisdomFftShape(96, 160));   // too elongated
  EXPECT_FALSE(IsWisdomFftShape(336, 336));  // not one of the large sizes
  EXPECT_FALSE(IsWisdomFftShape(720, 720));  // above the largest measured
}

// Every window size comes out even, at least what was asked, and from 257 to 640 px one of
// the measured large sizes.
TEST(FftWisdom, EfficientSizesAreMeasuredOnesWhereTheyCanBe) {
  for (int n = 1; n <= 1000; ++n) {
    const int m = EfficientFftSize(n);
    EXPECT_GE(m, n);
    EXPECT_TRUE(IsSmoothEvenFftSize(m)) << n;
    if (n > kWisdomSmallMaxFftSize && n <= kWisdomLargeFftSizes.back()) {
      EXPECT_TRUE(IsLargeWisdomFftSize(m)) << n;
      EXPECT_LT(m, 1.13 * n) << n;  // the sizes are at most 12.5% apart
    }
  }
  EXPECT_EQ(EfficientFftSize(97), 100);  // 98 = 2·7²
  EXPECT_EQ(EfficientFftSize(337), 360);
}

TEST(FftWisdom, TheBuildsMeasuredPlansAreUsedWhereTheyExist) {
  if (!FftWisdomBuilt()) GTEST_SKIP() << "built with UNSHAKE_FFT_WISDOM=OFF";
  EXPECT_TRUE(RealFft2d::Get(96, 96).measured());
  EXPECT_TRUE(RealFft2d::Get(160, 144).measured());
  EXPECT_TRUE(RealFft2d::Get(360, 540).measured());
  EXPECT_FALSE(RealFft2d::Get(97, 97).measured());
  EXPECT_FALSE(RealFft2d::Get(96, 96, 2).measured());  // threaded plans are estimated
}

// The forward spectrum against OpenCV's DFT, and the round trip, for measured and estimated
// plans alike.
TEST(FftWisdom, MeasuredAndEstimatedPlansTransformAlike) {
  cv::RNG rng(7);
  for (const auto& [rows, cols] :
       {std::pair{96, 96}, {108, 120}, {97, 97}, {360, 540}, {720, 720}}) {
    const RealFft2d& fft = RealFft2d::Get(rows, cols);
    cv::Mat image(rows, cols, CV_32F);
    rng.fill(image, cv::RNG::UNIFORM, -1, 1);
    RealBuffer in(image.ptr<float>(), image.ptr<float>() + image.total());
    ComplexBuffer spectrum(fft.spectrum_size());
    fft.Forward(in.data(), spectrum.data());
    cv::Mat reference;
    cv::dft(image, reference, cv::DFT_COMPLEX_OUTPUT);
    double worst = 0, peak = 0;
    for (int v = 0; v < rows; ++v) {
      for (int u = 0; u < fft.spectrum_cols(); ++u) {
        const cv::Vec2f r = reference.at<cv::Vec2f>(v, u);
        const Complex c = spectrum[static_cast<std::size_t>(v) * fft.spectrum_cols() + u];
        worst = std::max(worst, static_cast<double>(std::abs(c - Complex(r[0], r[1]))));
        peak = std::max(peak, static_cast<double>(std::abs(c)));
      }
    }
    EXPECT_LT(worst, 1e-5 * peak) << rows << "x" << cols;
    RealBuffer back(in.size());
    fft.Inverse(spectrum.data(), back.data());
    double error = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      error = std::max(error, std::abs(back[i] / (rows * cols) - in[i]) * 1.0);
    }
    EXPECT_LT(error, 1e-5) << rows << "x" << cols;
  }
}

}  // namespace
}  // namespace unshake
