#include "unshake/motion/scene_depth.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "unshake/sensor/text_table.h"
#include "unshake/util/errors.h"

namespace unshake {

static_assert(kMaxSceneDepthM == 1e6, "the messages below name the range");

bool IsSceneDepth(double depth_m) { return depth_m > 0 && depth_m <= kMaxSceneDepthM; }

SceneDepth SceneDepth::Constant(double depth_m) { return Grid(1, 1, {depth_m}); }

SceneDepth SceneDepth::Grid(int cols, int rows, std::vector<double> depth_m) {
  Require(cols > 0 && rows > 0 && depth_m.size() == static_cast<std::size_t>(cols) * rows,
          "scene depth: a grid needs cols x rows values");
  SceneDepth d;
  d.cols_ = cols;
  d.rows_ = rows;
  for (double z : depth_m) {
    Require(IsSceneDepth(z), "scene depth must be in (0, 1e6] m");
    d.inverse_m_.push_back(1.0 / z);
  }
  return d;
}

SceneDepth SceneDepth::ReadGrid(const std::filesystem::path& path) {
  const Table table = ReadTable(path);
  if (!table.header.empty()) throw ParseError(path.string(), 1, "a depth grid has no header line");
  if (table.rows.empty()) throw ParseError(path.string(), 0, "no depths in the depth grid");
  const std::size_t cols = table.rows.front().values.size();
  std::vector<double> depth;
  for (const TableRow& row : table.rows) {
    if (row.values.size() != cols) {
      throw ParseError(path.string(), row.line,
                       "every row of a depth grid needs " + std::to_string(cols) + " values");
    }
    for (double z : row.values) {
      if (!IsSceneDepth(z))
        throw ParseError(path.string(), row.line, "depths must be in (0, 1e6] m");
      depth.push_back(z);
    }
  }
  return Grid(static_cast<int>(cols), static_cast<int>(table.rows.size()), std::move(depth));
}

double SceneDepth::InverseDepthAt(const Eigen::Vector2d& p, int width, int height) const {
  if (is_far()) return 0.0;
  if (inverse_m_.size() == 1) return inverse_m_[0];
  // Continuous grid coordinates: tile centre i at u = i.
  auto coordinate = [](double x, int extent, int n, int* i0, double* a) {
    const double u = std::clamp((x + 0.5) * n / extent - 0.5, 0.0, n - 1.0);
    *i0 = std::min(static_cast<int>(u), std::max(n - 2, 0));
    *a = n > 1 ? u - *i0 : 0.0;
  };
  int i0, j0;
  double ax, ay;
  coordinate(p.x(), width, cols_, &i0, &ax);
  coordinate(p.y(), height, rows_, &j0, &ay);
  const int i1 = std::min(i0 + 1, cols_ - 1), j1 = std::min(j0 + 1, rows_ - 1);
  auto at = [&](int i, int j) { return inverse_m_[static_cast<std::size_t>(j) * cols_ + i]; };
  return (1 - ay) * ((1 - ax) * at(i0, j0) + ax * at(i1, j0)) +
         ay * ((1 - ax) * at(i0, j1) + ax * at(i1, j1));
}

double SceneDepth::MaxInverseDepth() const {
  return is_far() ? 0.0 : *std::max_element(inverse_m_.begin(), inverse_m_.end());
}

std::string SceneDepth::Describe() const {
  if (is_far()) return "far";
  std::ostringstream s;
  const auto [lo, hi] = std::minmax_element(inverse_m_.begin(), inverse_m_.end());
  if (inverse_m_.size() == 1) {
    s << 1.0 / *lo << " m";
  } else {
    s << "grid " << cols_ << "x" << rows_ << ", " << 1.0 / *hi << "-" << 1.0 / *lo << " m";
  }
  return s.str();
}

}  // namespace unshake
