#include "unshake/calib/coarse_scan.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "unshake/util/errors.h"

namespace unshake {

void CoarseScanOptions::Validate() const {
  Require(starts >= 1, "refine_starts must be at least 1");
  Require(measure_starts >= 0, "the coarse scan's measure_starts must not be negative");
}

CurveNormalizer CurveNormalizer::Of(const std::vector<double>& c) {
  std::vector<double> finite;
  for (double v : c)
    if (std::isfinite(v)) finite.push_back(v);
  CurveNormalizer n;
  if (finite.empty()) return n;
  std::sort(finite.begin(), finite.end());
  n.median = finite[finite.size() / 2];
  n.spread = std::max(1e-12, n.median - finite.front());
  return n;
}

double CoarseScan::Combine(double c1, double c2) const {
  double v = (c1 - first_scale.median) / first_scale.spread;
  if (has_second) v += (c2 - second_scale.median) / second_scale.spread;
  return v;
}

double CoarseScan::Score(const CalibrationObjectives& objectives, const MotionParameters& p) const {
  return Combine(objectives.coarse().Cost(p),
                 objectives.second() ? objectives.second()->Cost(p) : 0.0);
}

bool CoarseScan::Covered() const {
  return !offsets_ns.empty() && std::isfinite(*std::min_element(combined.begin(), combined.end()));
}

std::vector<std::size_t> CoarseScan::Basins(const std::vector<double>& c) const {
  std::vector<std::size_t> minima;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i])) continue;
    const bool left = i == 0 || c[i] <= c[i - 1];
    const bool right = i + 1 == c.size() || c[i] <= c[i + 1];
    if (left && right) minima.push_back(i);
  }
  std::sort(minima.begin(), minima.end(), [&](auto a, auto b) { return c[a] < c[b]; });
  std::vector<std::size_t> out;
  for (std::size_t i : minima) {
    bool near = false;
    for (std::size_t j : out) near |= std::llabs(offsets_ns[i] - offsets_ns[j]) < separation_ns;
    if (!near) out.push_back(i);
  }
  return out;
}

CoarseScan ScanCoarse(const CalibrationObjectives& objectives, const SearchSpace& space,
                      int64_t exposure_duration_ns) {
  CoarseScan scan;
  const CountedObjective& coarse = objectives.coarse();
  const CountedObjective* second = objectives.second();
  scan.has_second = second != nullptr;
  const int64_t given = space.given.time_offset_ns;
  const int64_t lo = std::max(given - space.offset_range_ns, coarse.objective().MinOffsetNs());
  const int64_t hi = std::min(given + space.offset_range_ns, coarse.objective().MaxOffsetNs());
  for (int64_t d = lo; d <= hi; d += space.step_ns) {
    MotionParameters p = space.given;
    p.time_offset_ns = d;
    scan.offsets_ns.push_back(d);
    scan.first.push_back(coarse.Cost(p));
    if (second) scan.second.push_back(second->Cost(p));
  }
  scan.first_scale = CurveNormalizer::Of(scan.first);
  scan.second_scale = CurveNormalizer::Of(scan.second);
  for (std::size_t i = 0; i < scan.offsets_ns.size(); ++i)
    scan.combined.push_back(scan.Combine(scan.first[i], second ? scan.second[i] : 0.0));
  scan.separation_ns = std::max<int64_t>(3 * space.step_ns, exposure_duration_ns / 2);
  return scan;
}

CoarseStarts ChooseCoarseStarts(const CoarseScan& scan, const CoarseScanOptions& options) {
  CoarseStarts out;
  out.starts = scan.Basins(scan.combined);
  // The runner-up basin relative to the curve's spread.
  std::vector<double> finite;
  for (double c : scan.combined)
    if (std::isfinite(c)) finite.push_back(c);
  std::sort(finite.begin(), finite.end());
  const double median = finite[finite.size() / 2];
  const double best = scan.combined[out.starts[0]];
  const double runner = out.starts.size() > 1 ? scan.combined[out.starts[1]] : median;
  out.margin_runner_up = runner - best;
  const double spread = std::max(1e-12, median - best);
  out.confidence = std::clamp((runner - best) / spread, 0.0, 1.0);
  if (static_cast<int>(out.starts.size()) > options.starts) out.starts.resize(options.starts);
  // Each measure's own best basins compete too: each fails on different photos.
  for (const std::vector<double>* c : {&scan.first, &scan.second}) {
    if (c->empty()) continue;
    const std::vector<std::size_t> own = scan.Basins(*c);
    for (std::size_t k = 0; k < own.size() && static_cast<int>(k) < options.measure_starts; ++k) {
      bool near = false;
      for (std::size_t j : out.starts)
        near |= std::llabs(scan.offsets_ns[own[k]] - scan.offsets_ns[j]) < scan.separation_ns;
      if (!near) out.starts.push_back(own[k]);
    }
  }
  return out;
}

std::vector<std::size_t> BasinsAtBias(const CoarseScan& scan,
                                      const CalibrationObjectives& objectives,
                                      const SearchSpace& space, const Eigen::Vector3d& bias_rad_s,
                                      int count) {
  std::vector<double> costs(scan.offsets_ns.size());
  for (std::size_t i = 0; i < scan.offsets_ns.size(); ++i) {
    MotionParameters p = space.given;
    p.time_offset_ns = scan.offsets_ns[i];
    p.gyro_bias_rad_s = bias_rad_s;
    costs[i] = scan.Score(objectives, p);
  }
  std::vector<std::size_t> basins = scan.Basins(costs);
  if (static_cast<int>(basins.size()) > count) basins.resize(count);
  return basins;
}

}  // namespace unshake
