#include "unshake/restore/deconvolve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "unshake/image/color.h"
#include "unshake/image/convolve.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/kernel/kernel_io.h"
#include "unshake/restore/blur_field.h"
#include "unshake/restore/window_solvers.h"
#include "unshake/testing/kernels.h"
#include "unshake/testing/test_data.h"

namespace unshake {
namespace {

using testing::LineKernel;
using testing::RandomImage;

double Dot(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a64, b64;
  a.convertTo(a64, CV_64F);
  b.convertTo(b64, CV_64F);
  return a64.dot(b64);
}

// The spatially-variant (EFF) operator and its adjoint: ⟨Ax, y⟩ = ⟨x, Aᵀy⟩.
TEST(BlurFieldTest, EffAdjointMatchesForward) {
  const int w = 97, h = 83;
  std::vector<cv::Mat> kernels;
  for (int i = 0; i < 6; ++i) kernels.push_back(LineKernel(5 + 2 * i, 0.4 * i));
  const KernelField field(w, h, 3, 2, kernels);
  for (int type : {CV_32FC1, CV_32FC3}) {
    const cv::Mat x = RandomImage({w, h}, type, 1), y = RandomImage({w, h}, type, 2);
    const double lhs = Dot(ApplyEff(x, field), y), rhs = Dot(x, ApplyEffAdjoint(y, field));
    EXPECT_NEAR(lhs, rhs, 1e-5 * std::fabs(lhs));
  }
}

// On one tile and away from the border the EFF operator is plain convolution.
TEST(BlurFieldTest, EffOfUniformFieldIsConvolution) {
  const cv::Mat x = RandomImage({64, 48}, CV_32FC1, 3);
  const cv::Mat k = LineKernel(9, 0.7);
  const cv::Mat a = ApplyEff(x, KernelField::Uniform(64, 48, k));
  const cv::Mat b = ConvolveDirect(x, k);
  const cv::Rect inner(8, 8, 48, 32);
  EXPECT_LT(cv::norm(a(inner), b(inner), cv::NORM_INF), 1e-5);
}

// Periodic test windows for the solvers.
struct Window {
  const RealFft2d* fft;
  ComplexBuffer otf;
  RealBuffer gradient, curvature;
  WindowSetup setup;
  WindowScratch scratch;
  RealBuffer sharp, blurred;
};

void MakeWindow(Window& w, int rows, int cols, const cv::Mat& kernel, DeconvMethod method,
                double noise) {
  w.fft = &RealFft2d::Get(rows, cols);
  w.otf = KernelSpectrum(kernel, rows, cols);
  w.gradient = GradientPower(rows, cols);
  w.curvature = CurvaturePower(rows, cols);
  w.setup.fft = w.fft;
  w.setup.otf = &w.otf;
  w.setup.gradient_power = &w.gradient;
  w.setup.curvature_power = &w.curvature;
  w.setup.method = method;
  w.setup.regularization = 2e-3;
  w.setup.hl_weight = 3000;
  w.scratch.Reserve(static_cast<std::size_t>(rows) * cols, w.fft->spectrum_size());
  // A piecewise-smooth positive latent, blurred periodically, plus noise.
  cv::Mat sharp(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      sharp.at<float>(y, x) = 0.2f + 0.5f * (((x / 16) + (y / 12)) % 2) + 0.2f * std::sin(0.1f * x);
    }
  }
  w.sharp.assign(sharp.begin<float>(), sharp.end<float>());
  RealBuffer buf = w.sharp;
  ComplexBuffer S(w.fft->spectrum_size());
  w.fft->Forward(buf.data(), S.data());
  for (std::size_t i = 0; i < S.size(); ++i) S[i] *= w.otf[i] / static_cast<float>(rows * cols);
  w.fft->Inverse(S.data(), buf.data());
  cv::RNG rng(7);
  for (float& v : buf) v += static_cast<float>(rng.gaussian(noise));
  w.blurred = buf;
}

// The four-lane shrink gives operator()'s bits, in place and not, past the table's range
// (exact there) and in a tail shorter than four; a NaN comes out 0, without reading outside
// the table.
TEST(WindowSolverTest, ShrinkApplyMatchesTheScalarShrinkBitForBit) {
  const ShrinkTable& shrink = ShrinkTable::Get(2.0 / 3.0, 181.0);
  cv::RNG rng(3);
  std::vector<float> in(1027), out(in.size());
  for (float& v : in) v = static_cast<float>(rng.uniform(-1.5, 1.5));
  in[5] = 0.0f, in[6] = -0.0f, in[7] = 1.0f, in[8] = -2.5f, in[1026] = 3.0f;
  shrink.Apply(in.data(), out.data(), static_cast<int>(in.size()));
  std::vector<float> in_place = in;
  shrink.Apply(in_place.data(), in_place.data(), static_cast<int>(in_place.size()));
  for (std::size_t i = 0; i < in.size(); ++i) {
    const float expected = shrink(in[i]);
    EXPECT_EQ(std::memcmp(&out[i], &expected, sizeof(float)), 0) << i << ": " << in[i];
    EXPECT_EQ(std::memcmp(&in_place[i], &expected, sizeof(float)), 0) << i;
  }
  EXPECT_NEAR(out[8], -HyperLaplacianShrink(2.5, 2.0 / 3.0, 181.0), 1e-6);
  const float nan = std::nanf("");
  float result = 1;
  shrink.Apply(&nan, &result, 1);  // the scalar tail
  EXPECT_EQ(result, 0.0f);
  std::vector<float> nans(4, nan);
  shrink.Apply(nans.data(), nans.data(), 4);  // the four lanes
  for (float v : nans) EXPECT_EQ(v, 0.0f);
}

TEST(WindowSolverTest, RichardsonLucyKeepsFluxAndIsNonNegative) {
  Window w;
  MakeWindow(w, 96, 120, LineKernel(11, 0.3), DeconvMethod::kRl, 0.01);
  for (float& v : w.blurred) v = std::max(v, 0.0f);
  RealBuffer x = w.blurred;
  double flux_in = 0, flux_out = 0;
  for (float v : w.blurred) flux_in += v;
  w.setup.iterations = 15;
  SolveWindow(w.setup, x.data(), w.scratch);
  float lowest = 1;
  for (float v : x) {
    flux_out += v;
    lowest = std::min(lowest, v);
  }
  EXPECT_GE(lowest, 0.0f);
  EXPECT_NEAR(flux_out, flux_in, 1e-4 * flux_in);
}

double Rmse(const RealBuffer& a, const RealBuffer& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * static_cast<double>(a[i] - b[i]);
  return std::sqrt(s / a.size());
}

TEST(WindowSolverTest, HyperLaplacianLowersItsEnergy) {
  Window w;
  MakeWindow(w, 96, 128, LineKernel(13, 1.1), DeconvMethod::kHl, 0.005);
  const double weight = w.setup.hl_weight, alpha = w.setup.hl_alpha;
  const double e_blurred =
      HyperLaplacianEnergy(*w.fft, w.otf, w.blurred.data(), w.blurred.data(), weight, alpha);
  RealBuffer gauss = w.blurred;
  WindowSetup g = w.setup;
  g.method = DeconvMethod::kGauss;
  SolveWindow(g, gauss.data(), w.scratch);
  const double e_gauss =
      HyperLaplacianEnergy(*w.fft, w.otf, gauss.data(), w.blurred.data(), weight, alpha);
  RealBuffer hl = w.blurred;
  SolveWindow(w.setup, hl.data(), w.scratch);
  const double e_hl =
      HyperLaplacianEnergy(*w.fft, w.otf, hl.data(), w.blurred.data(), weight, alpha);
  EXPECT_LT(e_hl, e_gauss);
  EXPECT_LT(e_hl, e_blurred);
  // And it restores: closer to the sharp latent than the Gaussian prior.
  EXPECT_LT(Rmse(hl, w.sharp), Rmse(gauss, w.sharp));
}

TEST(WindowSolverTest, ShrinkIsTheMinimizer) {
  for (double alpha : {0.5, 2.0 / 3.0, 1.0}) {
    for (double beta : {1.0, 8.0, 256.0}) {
      for (double v : {-1.3, -0.2, -0.01, 0.0, 0.03, 0.4, 1.1}) {
        auto f = [&](double w) {
          return std::pow(std::fabs(w), alpha) + beta / 2 * (w - v) * (w - v);
        };
        const double w = HyperLaplacianShrink(v, alpha, beta);
        double best = f(0);
        for (int i = -4000; i <= 4000; ++i)
          best = std::min(best, f(i * 2e-3 * std::max(std::fabs(v), 1e-3)));
        EXPECT_LE(f(w), best + 1e-7) << alpha << " " << beta << " " << v;
      }
    }
  }
}

TEST(WindowSolverTest, ShrinkIsAStationaryPointOfTheObjective) {
  // Where the shrink is not 0 it is the root of f'(w) = α w^{α−1} + β (w − |v|) (to rounding),
  // and it lies in (0, |v|).
  int nonzero = 0;
  for (double alpha : {0.5, 2.0 / 3.0, 0.8}) {
    for (int step = 0; step < 8; ++step) {
      const double beta = HlBeta(step, 8);
      for (double v = 1e-4; v < 3; v *= 1.37) {
        const double w = HyperLaplacianShrink(v, alpha, beta);
        if (w == 0) continue;
        ++nonzero;
        EXPECT_GT(w, 0);
        EXPECT_LT(w, v);
        const double df = alpha * std::pow(w, alpha - 1) + beta * (w - v);
        EXPECT_NEAR(df, 0, 1e-10 * beta * v) << alpha << " " << beta << " " << v;
        EXPECT_EQ(HyperLaplacianShrink(-v, alpha, beta), -w);
      }
    }
  }
  EXPECT_GT(nonzero, 200);  // 255 of the 24 × 33 are not shrunk to 0
}

// The masked (unknown-boundary) solve against reflect-and-taper on a crop whose blur came
// from outside the frame: the border band must be much better.
TEST(DeconvolveTest, UnknownBoundaryBeatsTaperAtTheBorder) {
  UNSHAKE_REQUIRE_DATA(path, "kodak24/kodim05.png");
  const cv::Mat full = ReadImage(path);
  const cv::Mat k = LineKernel(41, 0.5);
  const int r = 21;
  const cv::Rect crop(100, 100, 240, 200);
  const cv::Mat blurred = ConvolveDirect(full, k)(crop).clone();
  const cv::Mat sharp = full(crop);
  DeconvOptions options;
  options.method = DeconvMethod::kGauss;
  options.noise_sigma = 0.002;
  const cv::Mat masked = Deconvolve(blurred, k, options).latent;
  options.unknown_boundary = false;
  const cv::Mat tapered = Deconvolve(blurred, k, options).latent;
  // PSNR over everything and over the outer band of width r.
  cv::Mat band = cv::Mat::ones(sharp.size(), CV_8U);
  band(cv::Rect(r, r, sharp.cols - 2 * r, sharp.rows - 2 * r)).setTo(0);
  auto band_psnr = [&](const cv::Mat& img) {
    cv::Mat d;
    cv::absdiff(LinearToSrgb(img), LinearToSrgb(sharp), d);
    d = d.mul(d);
    const double mse = cv::mean(d, band)[0];  // mean over channel 0 is enough here
    return 10 * std::log10(1 / mse);
  };
  const double all_masked = Psnr(LinearToSrgb(sharp), LinearToSrgb(cv::min(cv::max(masked, 0), 1)));
  const double all_tapered =
      Psnr(LinearToSrgb(sharp), LinearToSrgb(cv::min(cv::max(tapered, 0), 1)));
  // Measured: masked 17.60 dB (band 18.30), tapered 8.84 dB (band 9.61): +8.76 (+8.69 in the
  // band); asserted 0.5 dB below.
  EXPECT_GT(band_psnr(masked), band_psnr(tapered) + 8.2);
  EXPECT_GT(all_masked, all_tapered + 8.2);
}

// Issue 3's protocol on Levin's 4 images x 8 measured kernels: blurred in linear light with the
// border the kernel reaches past cut off, 0.5% noise, 8-bit sRGB. PSNR in sRGB.
struct Case {
  cv::Mat sharp, blurred, kernel;
};

cv::Mat Quantize8(const cv::Mat& linear) {
  cv::Mat s = LinearToSrgb(cv::min(cv::max(linear, 0), 1));
  s.convertTo(s, CV_8U, 255.0);
  s.convertTo(s, CV_32F, 1 / 255.0);
  return SrgbToLinear(s);
}

std::vector<Case> LevinCases() {
  std::vector<Case> cases;
  cv::RNG rng(11);
  for (int i = 1; i <= 4; ++i) {
    const auto sharp_path = testing::DataPath("levin2009/sharp/im" + std::to_string(i) + ".png");
    const cv::Mat sharp = ReadImage(sharp_path);
    for (int j = 1; j <= 8; ++j) {
      const cv::Mat k = ReadKernel(
          testing::DataPath("levin2009/kernels/levin_k" + std::to_string(j) + "_conv.csv"));
      const int r = k.rows / 2 + 1;
      const cv::Rect crop(r, r, sharp.cols - 2 * r, sharp.rows - 2 * r);
      cv::Mat blurred = ConvolveDirect(sharp, k)(crop).clone();
      cv::Mat noise(blurred.size(), blurred.type());
      rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.005);
      cases.push_back({sharp(crop).clone(), Quantize8(blurred + noise), k});
    }
  }
  return cases;
}

double SrgbPsnr(const cv::Mat& reference, const cv::Mat& image) {
  return Psnr(LinearToSrgb(reference), LinearToSrgb(cv::min(cv::max(image, 0), 1)));
}

// Floors: measured (docs/restore.md) minus about 0.9 dB.
TEST(DeconvolveTest, LevinPsnrFloors) {
  UNSHAKE_REQUIRE_DATA(path, "levin2009/sharp/im1.png");
  const std::vector<Case> cases = LevinCases();
  // Measured 25.10, 25.89, 28.80, 22.85 dB (blurred 20.49).
  const std::vector<std::pair<DeconvMethod, double>> floors = {{DeconvMethod::kWiener, 24.3},
                                                               {DeconvMethod::kGauss, 25.0},
                                                               {DeconvMethod::kHl, 27.8},
                                                               {DeconvMethod::kRl, 22.0}};
  double blurred_mean = 0;
  for (const Case& c : cases) blurred_mean += SrgbPsnr(c.sharp, c.blurred) / cases.size();
  for (const auto& [method, floor] : floors) {
    DeconvOptions options;
    options.method = method;
    double mean = 0, worst_gain = 1e9;
    for (const Case& c : cases) {
      const double p = SrgbPsnr(c.sharp, Deconvolve(c.blurred, c.kernel, options).latent);
      mean += p / cases.size();
      worst_gain = std::min(worst_gain, p - SrgbPsnr(c.sharp, c.blurred));
    }
    EXPECT_GT(mean, floor) << MethodName(method);
    // Unregularized RL amplifies noise on Levin's flat images; the priors must always gain:
    // measured worst gains wiener 1.94, gauss 2.84, hl 5.69 dB, asserted 0.5 dB below.
    const double worst_floor = method == DeconvMethod::kWiener  ? 1.4
                               : method == DeconvMethod::kGauss ? 2.3
                               : method == DeconvMethod::kHl    ? 5.2
                                                                : -1e9;
    EXPECT_GT(worst_gain, worst_floor) << MethodName(method);
  }
}

// One Richardson–Lucy iteration after hl (DeconvOptions::hl_polish) must pay on the issue-3
// protocol: measured +0.137 dB mean, worst case −0.002 dB, on Levin's 32 cases (docs/restore.md).
TEST(DeconvolveTest, RichardsonLucyPolishRaisesHyperLaplacianPsnr) {
  UNSHAKE_REQUIRE_DATA(path, "levin2009/sharp/im1.png");
  double gain = 0, worst = 1e9;
  const std::vector<Case> cases = LevinCases();
  for (const Case& c : cases) {
    DeconvOptions options;
    options.method = DeconvMethod::kHl;
    options.hl_polish = 0;
    const double plain = SrgbPsnr(c.sharp, Deconvolve(c.blurred, c.kernel, options).latent);
    options.hl_polish = 1;
    const double polished = SrgbPsnr(c.sharp, Deconvolve(c.blurred, c.kernel, options).latent);
    gain += (polished - plain) / cases.size();
    worst = std::min(worst, polished - plain);
  }
  EXPECT_GT(gain, 0.11);    // measured 0.137
  EXPECT_GT(worst, -0.03);  // measured -0.002
}

// Lai et al.'s text images: exact fftconvolve 'same' (zero outside the frame, no flip) of the
// 8-bit values, noise-free; restored treating the values as linear.
TEST(DeconvolveTest, LaiTextPsnrFloors) {
  UNSHAKE_REQUIRE_DATA(path, "lai2016/blurred_text/text_01_kernel_01.png");
  // Measured 22.21, 22.00, 23.98, 19.91 dB (blurred 13.15).
  const std::vector<std::pair<DeconvMethod, double>> floors = {{DeconvMethod::kWiener, 21.2},
                                                               {DeconvMethod::kGauss, 21.0},
                                                               {DeconvMethod::kHl, 23.0},
                                                               {DeconvMethod::kRl, 19.0}};
  for (const auto& [method, floor] : floors) {
    double mean = 0, blurred_mean = 0;
    int n = 0;
    for (int t = 1; t <= 3; ++t) {
      for (int k = 1; k <= 2; ++k) {
        const std::string name = "text_0" + std::to_string(t) + "_kernel_0" + std::to_string(k);
        const cv::Mat sharp = ReadImage(
            testing::DataPath("lai2016/sharp_text/text_0" + std::to_string(t) + ".png"), true);
        const cv::Mat blurred =
            ReadImage(testing::DataPath("lai2016/blurred_text/" + name + ".png"), true);
        const cv::Mat kernel =
            ReadKernel(testing::DataPath("lai2016/kernels/kernel_0" + std::to_string(k) + ".csv"));
        DeconvOptions options;
        options.method = method;
        const cv::Mat out = Deconvolve(blurred, kernel, options).latent;
        mean += Psnr(sharp, cv::min(cv::max(out, 0), 1));
        blurred_mean += Psnr(sharp, blurred);
        ++n;
      }
    }
    mean /= n;
    blurred_mean /= n;
    EXPECT_GT(mean, floor) << MethodName(method);
    // Blurred 13.15 dB: gains measured +9.08, +8.88, +10.88, +6.80 (wiener, gauss, hl, rl).
    EXPECT_GT(mean, blurred_mean + 6.3) << MethodName(method);
  }
}

TEST(DeconvolveTest, ClippedPixelsLeaveTheDataTerm) {
  cv::Mat sharp = cv::Mat::zeros(96, 96, CV_32F) + 0.1;
  cv::circle(sharp, {48, 48}, 4, cv::Scalar(8.0), -1);  // a light far above white
  const cv::Mat k = LineKernel(15, 0.2);
  cv::Mat blurred = ConvolveDirect(sharp, k);
  cv::Mat clipped = cv::min(blurred, 1.0);
  DeconvOptions options;
  options.method = DeconvMethod::kGauss;
  options.noise_sigma = 0.001;
  const DeconvResult aware = Deconvolve(clipped, k, options);
  options.saturation_level = 2;  // off
  const DeconvResult naive = Deconvolve(clipped, k, options);
  EXPECT_GT(aware.summary.clipped_pixels, 0);
  // Away from the light, ringing from the clipped pixels is what differs.
  cv::Mat ring = cv::Mat::ones(sharp.size(), CV_8U);
  cv::circle(ring, {48, 48}, 16, cv::Scalar(0), -1);
  const double err_aware = cv::norm(aware.latent, sharp, cv::NORM_L2, ring);
  const double err_naive = cv::norm(naive.latent, sharp, cv::NORM_L2, ring);
  EXPECT_LT(err_aware, 0.7 * err_naive);
}

// Tiles of one kernel blend seamlessly: a 2×1 split (what Deconvolve does on large images to
// share the windows among threads) restores what the single window restores, in any schedule.
TEST(DeconvolveTest, SplitUniformFieldMatchesOneWindow) {
  const int w = 480, h = 320;
  cv::Mat sharp;
  cv::GaussianBlur(RandomImage({w, h}, CV_32FC3, 7), sharp, {0, 0}, 2.0);
  const cv::Mat k = LineKernel(15, 0.5);
  const cv::Mat blurred = ConvolveDirect(sharp, k);
  DeconvOptions options;
  options.method = DeconvMethod::kGauss;
  options.noise_sigma = 0.001;
  const cv::Mat one = DeconvolveField(blurred, KernelField::Uniform(w, h, k), options).latent;
  const KernelField split(w, h, 2, 1, {k, k});
  const cv::Mat two = DeconvolveField(blurred, split, options).latent;
  EXPECT_GT(Psnr(one, two), 45.0);
  EXPECT_EQ(cv::norm(two, DeconvolveField(blurred, split, options).latent, cv::NORM_INF), 0.0);
}

TEST(DeconvolveTest, OptionsValidate) {
  DeconvOptions o;
  o.hl_alpha = 1.5;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.noise_sigma = std::nan("");
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = {};
  o.model_error_sigma = std::nan("");
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.model_error_sigma = 1e308;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  EXPECT_EQ(ParseDeconvMethod("hl"), DeconvMethod::kHl);
  EXPECT_THROW(ParseDeconvMethod("nope"), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
