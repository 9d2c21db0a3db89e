#include "unshake/kernel/kernel_field_io.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "unshake/kernel/blur_limits.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

// The data are written and read as the machine holds them; the format says little-endian.
static_assert(std::endian::native == std::endian::little, "kernel-field files are little-endian");

namespace {

constexpr const char* kFormat = "unshake-kernel-field";
constexpr int kVersion = 1;

nlohmann::json Conventions() {
  return {{"image",
           "linear light; per tile B = L * k (convolution), blended between tiles by a "
           "partition of unity"},
          {"kernel_centre",
           "pixel ((w-1)/2, (h-1)/2) of a kernel is zero displacement; kernels are "
           "not re-centred"},
          {"axes", "x right, y down; kernel rows are y; pixel centres at integers, (0,0) top-left"},
          {"normalization", "each kernel sums to 1"},
          {"tiles",
           "tile (tx, ty) covers x in [floor(tx*width/tiles_x), floor((tx+1)*width/tiles_x)) "
           "and likewise y; row-major, ty outer"},
          {"data",
           "float32 little-endian, C order, shape [tiles_y, tiles_x, kernel_height, "
           "kernel_width], right after the header line; a tile's kernel of kernel_sizes "
           "[w, h] sits centred in its slot, zeros around it"}};
}

// The slot every kernel is centred in: the largest width and height, both odd.
cv::Size SlotSize(const KernelField& field) {
  return {2 * field.MaxRadiusX() + 1, 2 * field.MaxRadiusY() + 1};
}

int RequireInt(const std::string& path, const nlohmann::json& header, const char* key, int min) {
  if (!header.contains(key) || !header[key].is_number_integer() ||
      header[key].get<int64_t>() < min || header[key].get<int64_t>() > (1 << 24)) {
    throw ParseError(
        path, 1,
        std::string("header needs \"") + key + "\", an integer of at least " + std::to_string(min));
  }
  return header[key].get<int>();
}

nlohmann::json ReadHeader(const std::string& path, std::ifstream& in) {
  std::string line;
  // The header lists every tile (~100 bytes each): 16 MB holds 160 000 tiles.
  if (!ReadBoundedLine(in, line, path, 1, 16 << 20))
    throw ParseError(path, 1, "empty file, no JSON header line");
  nlohmann::json header = nlohmann::json::parse(line, nullptr, false);
  if (header.is_discarded() || !header.is_object())
    throw ParseError(path, 1, "line 1 must be a JSON object (the header)");
  if (header.value("format", "") != kFormat)
    throw ParseError(path, 1, std::string("header \"format\" must be \"") + kFormat + "\"");
  if (header.value("version", 0) != kVersion)
    throw ParseError(path, 1, "header \"version\" must be " + std::to_string(kVersion));
  if (header.contains("dtype") && header["dtype"] != "<f4")
    throw ParseError(path, 1, "header \"dtype\" must be \"<f4\" (little-endian float32)");
  return header;
}

// Each tile's own kernel size: kernel_sizes when given, else the whole slot.
std::vector<cv::Size> KernelSizes(const std::string& path, const nlohmann::json& header, int tiles,
                                  cv::Size slot) {
  std::vector<cv::Size> sizes(tiles, slot);
  if (!header.contains("kernel_sizes")) return sizes;
  const nlohmann::json& s = header["kernel_sizes"];
  if (!s.is_array() || static_cast<int>(s.size()) != tiles)
    throw ParseError(path, 1, "\"kernel_sizes\" must hold one [w, h] per tile");
  for (int i = 0; i < tiles; ++i) {
    if (!s[i].is_array() || s[i].size() != 2 || !s[i][0].is_number_integer() ||
        !s[i][1].is_number_integer())
      throw ParseError(path, 1, "\"kernel_sizes\" entries must be [w, h] integers");
    sizes[i] = {s[i][0].get<int>(), s[i][1].get<int>()};
    if (sizes[i].width % 2 == 0 || sizes[i].height % 2 == 0 || sizes[i].width < 1 ||
        sizes[i].height < 1 || sizes[i].width > slot.width || sizes[i].height > slot.height) {
      throw ParseError(path, 1,
                       "kernel " + std::to_string(i) + " size must be odd and fit the slot " +
                           std::to_string(slot.width) + "x" + std::to_string(slot.height));
    }
  }
  return sizes;
}

// The header's shape is checked against the memory budget and the bytes the file holds after
// the header before anything is allocated (a 200-byte header may claim 2^96 floats).
std::vector<float> ReadData(const std::string& path, std::ifstream& in, double tiles,
                            cv::Size slot) {
  const double need = tiles * slot.width * slot.height * sizeof(float);
  const double budget = kKernelFieldBudgetShare * MemoryBudgetBytes();
  if (need > budget) {
    throw ParseError(path, 1,
                     "the header's shape needs " + std::to_string(need / 1e6) +
                         " MB, over the kernel field's share of the " + MemoryBudgetText());
  }
  std::error_code error;
  const auto header_end = static_cast<double>(in.tellg());
  const auto file_bytes = static_cast<double>(std::filesystem::file_size(path, error));
  if (error || header_end < 0 || file_bytes - header_end != need) {
    throw ParseError(path, 0,
                     "data hold " + std::to_string(static_cast<int64_t>(file_bytes - header_end)) +
                         " bytes after the header, the header's shape needs " +
                         std::to_string(static_cast<int64_t>(need)));
  }
  std::vector<float> data(static_cast<std::size_t>(need) / sizeof(float));
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(need));
  if (!in) throw ParseError(path, 0, "could not read the kernels after the header");
  return data;
}

// The kernel of one tile: its own size cut from the centre of its slot, normalized.
cv::Mat TileKernel(const std::string& path, const float* slot_data, cv::Size slot, cv::Size size,
                   int tile) {
  const cv::Mat whole(slot, CV_32F, const_cast<float*>(slot_data));
  const cv::Rect own((slot.width - size.width) / 2, (slot.height - size.height) / 2, size.width,
                     size.height);
  double total = 0;
  for (int y = 0; y < slot.height; ++y) {
    for (int x = 0; x < slot.width; ++x) {
      const float v = whole.at<float>(y, x);
      if (!std::isfinite(v) || v < 0)
        throw ParseError(path, 0,
                         "kernel " + std::to_string(tile) + " has a negative or non-finite value");
      if (v != 0 && !own.contains({x, y}))
        throw ParseError(path, 0,
                         "kernel " + std::to_string(tile) + " has weight outside its kernel_sizes");
      total += v;
    }
  }
  if (total <= 0) throw ParseError(path, 0, "kernel " + std::to_string(tile) + " sums to zero");
  cv::Mat k = whole(own).clone();
  return k / total;
}

// Tile centres, when the header lists them, must be the grid's (a file made elsewhere with
// another tiling would otherwise be restored with the wrong kernels in the wrong places).
void CheckCentres(const std::string& path, const nlohmann::json& header, const KernelField& field) {
  if (!header.contains("tile_centres_px")) return;
  const nlohmann::json& c = header["tile_centres_px"];
  if (!c.is_array() || static_cast<int>(c.size()) != field.size())
    throw ParseError(path, 1, "\"tile_centres_px\" must hold one [x, y] per tile");
  for (int ty = 0, i = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx, ++i) {
      const Eigen::Vector2d want = field.TileCentre(tx, ty);
      if (!c[i].is_array() || c[i].size() != 2 || !c[i][0].is_number() || !c[i][1].is_number() ||
          std::fabs(c[i][0].get<double>() - want.x()) > 1e-3 ||
          std::fabs(c[i][1].get<double>() - want.y()) > 1e-3) {
        throw ParseError(path, 1,
                         "tile " + std::to_string(i) + "'s centre is not the regular grid's (" +
                             std::to_string(want.x()) + ", " + std::to_string(want.y()) + ")");
      }
    }
  }
}

}  // namespace

nlohmann::json KernelFieldHeader(const KernelField& field) {
  const cv::Size slot = SlotSize(field);
  nlohmann::json rects = nlohmann::json::array(), centres = nlohmann::json::array(),
                 sizes = nlohmann::json::array();
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      const cv::Rect r = field.TileRect(tx, ty);
      const Eigen::Vector2d c = field.TileCentre(tx, ty);
      rects.push_back({r.x, r.y, r.width, r.height});
      centres.push_back({c.x(), c.y()});
      sizes.push_back({field.kernel(tx, ty).cols, field.kernel(tx, ty).rows});
    }
  }
  return {{"format", kFormat},
          {"version", kVersion},
          {"width", field.width()},
          {"height", field.height()},
          {"tiles_x", field.tiles_x()},
          {"tiles_y", field.tiles_y()},
          {"kernel_width", slot.width},
          {"kernel_height", slot.height},
          {"dtype", "<f4"},
          {"shape", {field.tiles_y(), field.tiles_x(), slot.height, slot.width}},
          {"tile_rects", rects},
          {"tile_centres_px", centres},
          {"kernel_sizes", sizes},
          {"conventions", Conventions()}};
}

void WriteKernelField(const std::filesystem::path& path, const KernelField& field) {
  const cv::Size slot = SlotSize(field);
  WriteAtomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    out << KernelFieldHeader(field).dump() << '\n';
    for (const cv::Mat& k : field.kernels()) {
      cv::Mat padded = cv::Mat::zeros(slot, CV_32F);
      k.copyTo(
          padded(cv::Rect((slot.width - k.cols) / 2, (slot.height - k.rows) / 2, k.cols, k.rows)));
      out.write(reinterpret_cast<const char*>(padded.ptr<float>()),
                static_cast<std::streamsize>(padded.total() * sizeof(float)));
    }
    if (!out) throw IoError(path.string(), "could not write");
  });
}

KernelField ReadKernelField(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(name, "cannot open");
  const nlohmann::json header = ReadHeader(name, in);
  const int width = RequireInt(name, header, "width", 1),
            height = RequireInt(name, header, "height", 1);
  const int tiles_x = RequireInt(name, header, "tiles_x", 1),
            tiles_y = RequireInt(name, header, "tiles_y", 1);
  const cv::Size slot(RequireInt(name, header, "kernel_width", 1),
                      RequireInt(name, header, "kernel_height", 1));
  if (slot.width % 2 == 0 || slot.height % 2 == 0)
    throw ParseError(name, 1, "kernel_width and kernel_height must be odd");
  if (tiles_x > width || tiles_y > height) throw ParseError(name, 1, "more tiles than pixels");
  const std::vector<float> data = ReadData(name, in, static_cast<double>(tiles_x) * tiles_y, slot);
  const std::vector<cv::Size> sizes = KernelSizes(name, header, tiles_x * tiles_y, slot);
  const std::size_t per_kernel = static_cast<std::size_t>(slot.width) * slot.height;
  std::vector<cv::Mat> kernels;
  for (int i = 0; i < tiles_x * tiles_y; ++i)
    kernels.push_back(TileKernel(name, data.data() + i * per_kernel, slot, sizes[i], i));
  KernelField field(width, height, tiles_x, tiles_y, std::move(kernels));
  CheckCentres(name, header, field);
  return field;
}

}  // namespace unshake
