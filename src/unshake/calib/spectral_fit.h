// The spectral blur measure's likelihood (blur_objective.h), the inner loop of calibration and
// of the guard's log check: a patch's gradient power p(ω) modelled as independent exponentials
// of mean d(ω) = s_b·k2(ω) + n(ω), with k2 the (window-smoothed) |K|² of the candidate kernel,
// n the noise's gradient power and s_b the sharp gradient level, flat within each radial band
// b and fitted by maximum likelihood.
#pragma once

#include <cstddef>
#include <vector>

namespace unshake {

// The frequencies the fit sums over, grouped by band so that each band's sums run over
// contiguous memory: the j-th is spectrum index order[j], and band b holds j in
// [start[b], start[b + 1]). The DC term is left out.
struct SpectralBands {
  std::vector<int> order;
  std::vector<std::size_t> start;
  std::vector<double> noise;  // n(ω), in that order

  // From the band of every spectrum index (`band[0]`, DC, is not used) and n(ω) per index.
  SpectralBands(const std::vector<int>& band, int bands, const std::vector<double>& noise_power);
  int bands() const { return static_cast<int>(start.size()) - 1; }
  std::size_t size() const { return order.size(); }
  // `values` (one per spectrum index) in this order.
  std::vector<double> Gather(const std::vector<double>& values) const;
};

// The negative log-likelihood per frequency, relative to the power's own scale, of `power`
// given `k2` (both in `bands`' order), with the levels s_b fitted (6 fixed-point steps, EM-like
// and monotone); `levels`, when given, receives them.
double SpectralNegLogLikelihood(const SpectralBands& bands, const std::vector<double>& power,
                                const std::vector<double>& k2, std::vector<double>* levels);

}  // namespace unshake
