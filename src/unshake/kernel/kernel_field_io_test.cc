#include "unshake/kernel/kernel_field_io.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "unshake/kernel/kernel_io.h"
#include "unshake/testing/test_files.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

const std::filesystem::path kDir =
    std::filesystem::temp_directory_path() / "unshake_kernel_field_io";

// A 3x2 grid over 100x60 whose kernels differ in size and shape.
KernelField TestField() {
  std::vector<cv::Mat> kernels;
  for (int i = 0; i < 6; ++i) {
    cv::Mat k = cv::Mat::zeros(2 * (i % 3) + 1, 2 * i + 1, CV_32F);
    k.at<float>(k.rows / 2, 0) = 1.0f + i;
    k.at<float>(0, k.cols - 1) = 2.0f;
    kernels.push_back(k / cv::sum(k)[0]);
  }
  return KernelField(100, 60, 3, 2, std::move(kernels));
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::filesystem::path WriteBytes(const std::string& name, const std::string& bytes) {
  std::filesystem::create_directories(kDir);
  std::ofstream(kDir / name, std::ios::binary) << bytes;
  return kDir / name;
}

TEST(KernelFieldIo, RoundTripKeepsEveryKernelExactly) {
  std::filesystem::create_directories(kDir);
  const KernelField field = TestField();
  WriteKernelField(kDir / "f.ukf", field);
  const KernelField back = ReadKernelField(kDir / "f.ukf");
  ASSERT_EQ(back.width(), 100);
  ASSERT_EQ(back.height(), 60);
  ASSERT_EQ(back.tiles_x(), 3);
  ASSERT_EQ(back.tiles_y(), 2);
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(back.kernels()[i].size(), field.kernels()[i].size()) << i;
    EXPECT_LT(cv::norm(back.kernels()[i], field.kernels()[i], cv::NORM_INF), 1e-7) << i;
  }
}

// The layout docs/kernel_field.md promises numpy readers: one header line, then float32
// [tiles_y, tiles_x, kernel_height, kernel_width] with each kernel centred in its slot.
TEST(KernelFieldIo, LayoutIsHeaderLineThenCentredFloat32Slots) {
  std::filesystem::create_directories(kDir);
  const KernelField field = TestField();
  WriteKernelField(kDir / "layout.ukf", field);
  const std::string bytes = Slurp(kDir / "layout.ukf");
  const std::size_t eol = bytes.find('\n');
  const nlohmann::json header = nlohmann::json::parse(bytes.substr(0, eol));
  EXPECT_EQ(header["shape"], nlohmann::json({2, 3, 5, 11}));
  EXPECT_EQ(header["tile_centres_px"][4], nlohmann::json({49.0, 44.5}));
  ASSERT_EQ(bytes.size() - eol - 1, 6u * 5 * 11 * sizeof(float));
  // Tile (tx=1, ty=1) is kernel 4: 3 rows x 9 columns, centred in the 5x11 slot.
  const cv::Mat& k = field.kernel(1, 1);
  const std::size_t index = ((1 * 3 + 1) * 5 + (1 + 1)) * 11 + (1 + 0);
  float v;
  std::memcpy(&v, bytes.data() + eol + 1 + index * sizeof(float), sizeof v);
  EXPECT_EQ(v, k.at<float>(1, 0));
  EXPECT_GT(v, 0.0f);
}

TEST(KernelFieldIo, ReadsAFileWithOnlyTheRequiredKeys) {
  const std::string header =
      R"({"format":"unshake-kernel-field","version":1,"width":8,"height":8,"tiles_x":1,)"
      R"("tiles_y":1,"kernel_width":3,"kernel_height":1})";
  const float k[3] = {1, 2, 1};
  const auto path = WriteBytes(
      "minimal.ukf", header + "\n" + std::string(reinterpret_cast<const char*>(k), sizeof k));
  const KernelField field = ReadKernelField(path);
  ASSERT_EQ(field.kernel(0, 0).size(), cv::Size(3, 1));
  EXPECT_FLOAT_EQ(field.kernel(0, 0).at<float>(0, 1), 0.5f);  // normalized on reading
}

TEST(KernelFieldIo, RefusesBadFiles) {
  std::filesystem::create_directories(kDir);
  WriteKernelField(kDir / "good.ukf", TestField());
  const std::string good = Slurp(kDir / "good.ukf");
  const std::size_t eol = good.find('\n');
  nlohmann::json header = nlohmann::json::parse(good.substr(0, eol));
  const std::string data = good.substr(eol + 1);
  const auto read = [](const std::filesystem::path& p) { ReadKernelField(p); };
  using testing::ExpectParseError;
  ExpectParseError(read, WriteBytes("text.ukf", "not json\n" + data), 1, "JSON object");
  ExpectParseError(read, WriteBytes("short.ukf", good.substr(0, good.size() - 4)), 0, "bytes");
  nlohmann::json h = header;
  h["format"] = "npy";
  ExpectParseError(read, WriteBytes("format.ukf", h.dump() + "\n" + data), 1, "format");
  h = header;
  h["kernel_width"] = 12;
  ExpectParseError(read, WriteBytes("even.ukf", h.dump() + "\n" + data), 1, "odd");
  h = header;
  h["tile_centres_px"][0] = {10, 10};
  ExpectParseError(read, WriteBytes("centres.ukf", h.dump() + "\n" + data), 1, "centre");
  h = header;
  h["kernel_sizes"][5] = {1, 1};  // its weight lies outside a 1x1 kernel
  ExpectParseError(read, WriteBytes("outside.ukf", h.dump() + "\n" + data), 0, "outside");
  std::string negative = data;
  const float minus = -1;
  std::memcpy(negative.data(), &minus, sizeof minus);
  ExpectParseError(read, WriteBytes("negative.ukf", header.dump() + "\n" + negative), 0,
                   "negative");
  EXPECT_THROW(ReadKernelField(kDir / "missing.ukf"), IoError);
}

// A forged header's shape (2^24 x 2^24 tiles of 16777215 px kernels: 2^96 floats) overflowed
// int and was allocated before the data were counted; it is checked against the memory budget
// first. A header line with no end is refused at 16 MB, not read whole.
TEST(KernelFieldIo, ForgedShapesAreRefusedBeforeAllocating) {
  std::filesystem::create_directories(kDir);
  nlohmann::json h = {{"format", "unshake-kernel-field"},
                      {"version", 1},
                      {"width", 16777216},
                      {"height", 16777216},
                      {"tiles_x", 16777216},
                      {"tiles_y", 16777216},
                      {"kernel_width", 16777215},
                      {"kernel_height", 16777215}};
  const auto read = [](const std::filesystem::path& p) { ReadKernelField(p); };
  testing::ExpectParseError(read, WriteBytes("huge.ukf", h.dump() + "\n" + std::string(36, '\0')),
                            1, "over the kernel field's share of the");
  testing::ExpectParseError(read, WriteBytes("endless.ukf", "{" + std::string(17 << 20, ' ')), 1,
                            "longer than");
}

// A kernel file wider than the longest blur unshake restores (1000 px from the centre) would ask
// the deconvolution for windows of gigabytes: refused when it is read.
TEST(KernelIo, KernelsOverTheLongestBlurAreRefused) {
  std::string row = "1";
  for (int i = 1; i < 2003; ++i) row += ",1";
  testing::ExpectParseError([](const std::filesystem::path& p) { ReadKernel(p); },
                            WriteBytes("wide.csv", row + "\n"), 0, "is over 2001 px a side");
}

}  // namespace
}  // namespace unshake
