// How far away the scene is: camera translation moves the image in proportion to the inverse
// depth, so it only matters for near scenes (docs/translation.md). Far is the default.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace unshake {

// The farthest scene depth a flag or a grid may give, metres: at 1000 km, a hand-held camera's
// centimetres of translation move the image by under 1e-3 px even at a 10^4 px focal length. A
// farther scene is the far default (no depth given).
constexpr double kMaxSceneDepthM = 1e6;

// True where depth_m is in (0, kMaxSceneDepthM] m.
bool IsSceneDepth(double depth_m);

class SceneDepth {
 public:
  SceneDepth() = default;  // far: inverse depth 0 everywhere, translation has no effect
  // A fronto-parallel plane `depth_m` in front of the reference camera. Depths outside
  // (0, kMaxSceneDepthM] m throw std::invalid_argument, here and in Grid.
  static SceneDepth Constant(double depth_m);
  // A cols x rows grid of depths (row-major, metres) over the image: each holds at the centre of
  // its tile, ((i + 1/2) W/cols - 1/2, (j + 1/2) H/rows - 1/2); the inverse depth is bilinear
  // between centres (so any plane sampled at the centres is reproduced) and held beyond them.
  static SceneDepth Grid(int cols, int rows, std::vector<double> depth_m);
  // The grid from a CSV of rows of depths in metres (ParseError naming file and line).
  static SceneDepth ReadGrid(const std::filesystem::path& path);

  bool is_far() const { return inverse_m_.empty(); }
  // 1/Z at pixel p of a width x height image, 1/m (0 when far).
  double InverseDepthAt(const Eigen::Vector2d& p, int width, int height) const;
  // The largest inverse depth anywhere, 1/m.
  double MaxInverseDepth() const;
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  // "far", "2.5 m", or "grid 4x3, 0.8-3 m" (reports).
  std::string Describe() const;

 private:
  int cols_ = 0, rows_ = 0;
  std::vector<double> inverse_m_;  // row-major
};

}  // namespace unshake
