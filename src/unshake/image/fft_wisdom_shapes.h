// The FFT sizes whose plans are measured at build time (tools/fft_wisdom.cc) instead of
// estimated at run time. Header-only: the build's wisdom tool uses it before the image stage
// exists.
//
// FFTW_ESTIMATE plans cost 1.2-2.7× the time of FFTW_MEASURE plans at the restoration's window
// sizes (96×96: 5.6 against 3.0 ns per pixel, 140×140: 5.5 against 3.5), but measuring takes
// 0.05-0.5 s per size, too long for a photo that uses 60 of them. So the build measures
//  - every pair of efficient sizes (EfficientFftSize) up to kWisdomSmallMaxFftSize whose sides
//    differ by at most kWisdomSmallMaxAspect: the windows of photos up to about 1 MP;
//  - every pair of kWisdomLargeFftSizes whose sides differ by at most kWisdomLargeMaxAspect:
//    above 256 EfficientFftSize rounds up to these (5-smooth, 4-12% apart), so that the
//    coarse tiles of 2-12 MP photos (350×500 windows at 6 MP) find measured plans too.
// docs/benchmarks.md, "FFT plans", has the measurements.
#pragma once

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

namespace unshake {

constexpr int kWisdomMinFftSize = 16;
constexpr int kWisdomSmallMaxFftSize = 256;
constexpr double kWisdomSmallMaxAspect = 1.35;
constexpr std::array<int, 15> kWisdomLargeFftSizes = {256, 270, 288, 300, 320, 360, 384, 400,
                                                      432, 480, 500, 540, 576, 600, 640};
constexpr double kWisdomLargeMaxAspect = 1.75;

// Even, with no prime factor above 7 and at most one 7 (fft.h's EfficientFftSize below 256).
inline bool IsSmoothEvenFftSize(int n) {
  if (n <= 0 || n % 2 != 0) return false;
  int sevens = 0;
  for (int p : {2, 3, 5, 7}) {
    while (n % p == 0) {
      n /= p;
      sevens += p == 7;
    }
  }
  return n == 1 && sevens <= 1;
}

inline bool IsLargeWisdomFftSize(int n) {
  return std::find(kWisdomLargeFftSizes.begin(), kWisdomLargeFftSizes.end(), n) !=
         kWisdomLargeFftSizes.end();
}

// Whether a rows × cols transform's plans are among the measured ones.
inline bool IsWisdomFftShape(int rows, int cols) {
  const int lo = std::min(rows, cols), hi = std::max(rows, cols);
  if (hi <= kWisdomSmallMaxFftSize) {
    return lo >= kWisdomMinFftSize && IsSmoothEvenFftSize(rows) && IsSmoothEvenFftSize(cols) &&
           hi <= kWisdomSmallMaxAspect * lo;
  }
  return IsLargeWisdomFftSize(rows) && IsLargeWisdomFftSize(cols) &&
         hi <= kWisdomLargeMaxAspect * lo;
}

// Every measured shape, {rows, cols}.
inline std::vector<std::pair<int, int>> WisdomFftShapes() {
  std::vector<std::pair<int, int>> shapes;
  const int largest = kWisdomLargeFftSizes.back();
  for (int rows = kWisdomMinFftSize; rows <= largest; rows += 2) {
    for (int cols = kWisdomMinFftSize; cols <= largest; cols += 2) {
      if (IsWisdomFftShape(rows, cols)) shapes.emplace_back(rows, cols);
    }
  }
  return shapes;
}

}  // namespace unshake
