#include "unshake/calib/spectral_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace unshake {
namespace {

// The fit as the measure defines it, one running sum per band in the spectrum's order.
double ReferenceFit(const std::vector<int>& band, int bands, const std::vector<double>& noise,
                    const std::vector<double>& power, const std::vector<double>& k2,
                    std::vector<double>& s2) {
  const std::size_t size = band.size();
  std::vector<double> sum_p(bands, 0.0), sum_k2(bands, 0.0), sum_n(bands, 0.0);
  for (std::size_t i = 1; i < size; ++i) {
    sum_p[band[i]] += power[i];
    sum_k2[band[i]] += k2[i];
    sum_n[band[i]] += noise[i];
  }
  s2.assign(bands, 0.0);
  for (int b = 0; b < bands; ++b)
    s2[b] = std::max(1e-12, (sum_p[b] - sum_n[b]) / std::max(1e-12, sum_k2[b]));
  for (int iteration = 0; iteration < 6; ++iteration) {
    std::vector<double> num(bands, 0.0), den(bands, 0.0);
    for (std::size_t i = 1; i < size; ++i) {
      const double d = s2[band[i]] * k2[i] + noise[i];
      num[band[i]] += k2[i] * power[i] / (d * d);
      den[band[i]] += k2[i] / d;
    }
    for (int b = 0; b < bands; ++b)
      s2[b] = std::max(1e-12, s2[b] * num[b] / std::max(1e-300, den[b]));
  }
  double nll = 0, total = 0;
  for (std::size_t i = 1; i < size; ++i) {
    const double d = s2[band[i]] * k2[i] + noise[i];
    nll += power[i] / d + std::log(d);
    total += power[i];
  }
  return nll / (size - 1) - std::log(total / (size - 1));
}

struct Spectrum {
  std::vector<int> band;
  std::vector<double> noise, power, k2;
};

// Random spectra of `size` frequencies over `bands` bands, powers spanning decades.
Spectrum RandomSpectrum(std::size_t size, int bands, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, bands - 1);
  std::uniform_real_distribution<double> unit(0, 1);
  Spectrum s;
  for (std::size_t i = 0; i < size; ++i) {
    s.band.push_back(pick(rng));
    s.noise.push_back(1e-6 * (0.1 + unit(rng)));
    s.k2.push_back(std::pow(10.0, -6 * unit(rng)));
    s.power.push_back(std::pow(10.0, -4 * unit(rng)) * -std::log(1 - unit(rng)));
  }
  return s;
}

TEST(SpectralFit, MatchesTheMeasuresDefinitionWithAnyBandsAndOddSizes) {
  for (const auto& [size, bands] :
       {std::pair<std::size_t, int>{8321, 1}, {33025, 1}, {999, 4}, {4, 1}, {131, 8}}) {
    const Spectrum s = RandomSpectrum(size, bands, static_cast<unsigned>(size + bands));
    std::vector<double> expected_levels;
    const double expected = ReferenceFit(s.band, bands, s.noise, s.power, s.k2, expected_levels);
    const SpectralBands grouped(s.band, bands, s.noise);
    std::vector<double> levels;
    const double got =
        SpectralNegLogLikelihood(grouped, grouped.Gather(s.power), grouped.Gather(s.k2), &levels);
    EXPECT_NEAR(got, expected, 1e-12 * std::fabs(expected)) << size << " frequencies";
    ASSERT_EQ(levels.size(), expected_levels.size());
    for (int b = 0; b < bands; ++b) EXPECT_NEAR(levels[b], expected_levels[b], 1e-10 * levels[b]);
  }
}

TEST(SpectralFit, PowerEqualToItsModelGivesTheTrueLevelAndTheAnalyticLikelihood) {
  // p = s·k2 + n exactly: the starting estimate and every fixed-point step are s, and the
  // likelihood is Σ (1 + log d) / F − log(Σ p / F).
  const double level = 0.37;
  const Spectrum s = RandomSpectrum(2049, 1, 7);
  std::vector<double> power(s.k2.size());
  double logs = 0, total = 0;
  for (std::size_t i = 0; i < power.size(); ++i) {
    power[i] = level * s.k2[i] + s.noise[i];
    if (i > 0) logs += std::log(power[i]), total += power[i];
  }
  const double frequencies = power.size() - 1;
  const SpectralBands grouped(s.band, 1, s.noise);
  std::vector<double> levels;
  const double got =
      SpectralNegLogLikelihood(grouped, grouped.Gather(power), grouped.Gather(s.k2), &levels);
  EXPECT_NEAR(levels.at(0), level, 1e-12);
  EXPECT_NEAR(got, 1 + logs / frequencies - std::log(total / frequencies), 1e-12);
}

TEST(SpectralFit, GroupsFrequenciesByBandAndLeavesOutDc) {
  const SpectralBands grouped({1, 0, 1, 0, 2}, 3, {9, 1, 2, 3, 4});
  EXPECT_EQ(grouped.order, (std::vector<int>{1, 3, 2, 4}));
  EXPECT_EQ(grouped.start, (std::vector<std::size_t>{0, 2, 3, 4}));
  EXPECT_EQ(grouped.noise, (std::vector<double>{1, 3, 2, 4}));
  EXPECT_THROW(SpectralBands({0, 3}, 3, {1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
