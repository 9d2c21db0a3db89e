// The FFT sizes whose plans are measured at build time (tools/fft_wisdom.cc) instead of
// estimated at run time. Header-only: the build's wisdom tool uses it before the image stage
// exists.
//
// FFTW_ESTIMATE plans cost 1.2-2.7× the time of FFTW_MEASURE plans at the restoration's window
// sizes (96×96: 5.6 against 3.0 ns per pixel, 140×140: 5.5 against 3.5), but measuring takes
// 0.05-0.5 s per size, too long for a photo that uses 60 of them. So the build measures every
// pair of efficient sizes (EfficientFftSize) from kWisdomMinFftSize to kWisdomMaxFftSize whose
// sides differ by at most kWisdomMaxFftAspect — the windows of photos up to about 1 MP — and
// the library plans those from the result (docs/benchmarks.md, "FFT plans").
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

namespace unshake {

constexpr int kWisdomMinFftSize = 16;
constexpr int kWisdomMaxFftSize = 256;
constexpr double kWisdomMaxFftAspect = 1.35;

// Even, with no prime factor above 7 and at most one 7 (fft.h's EfficientFftSize).
inline bool IsEfficientFftSize(int n) {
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

// Whether a rows × cols transform's plans are among the measured ones.
inline bool IsWisdomFftShape(int rows, int cols) {
  const int lo = std::min(rows, cols), hi = std::max(rows, cols);
  return lo >= kWisdomMinFftSize && hi <= kWisdomMaxFftSize && IsEfficientFftSize(rows) &&
         IsEfficientFftSize(cols) && hi <= kWisdomMaxFftAspect * lo;
}

// Every measured shape, {rows, cols}.
inline std::vector<std::pair<int, int>> WisdomFftShapes() {
  std::vector<std::pair<int, int>> shapes;
  for (int rows = kWisdomMinFftSize; rows <= kWisdomMaxFftSize; ++rows) {
    for (int cols = kWisdomMinFftSize; cols <= kWisdomMaxFftSize; ++cols) {
      if (IsWisdomFftShape(rows, cols)) shapes.emplace_back(rows, cols);
    }
  }
  return shapes;
}

}  // namespace unshake
