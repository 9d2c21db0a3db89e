#include "unshake/pipeline/photo_output.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>

#include "unshake/image/codecs.h"
#include "unshake/image/image_io.h"

namespace unshake {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path Folder() {
  const fs::path dir = fs::temp_directory_path() / "unshake_photo_output";
  fs::create_directories(dir);
  return dir;
}

cv::Mat Noise(int seed) {
  cv::Mat image(48, 64, CV_32FC3);
  cv::RNG(seed).fill(image, cv::RNG::UNIFORM, 0.0, 1.0);
  return image;
}

// A photo the guard kept comes back as the input file, byte for byte: a JPEG is not encoded a
// second time (which would lose to the input, by ~0.1-0.5 dB at quality 95), a 16-bit PNG keeps
// its 16 bits.
TEST(PhotoOutput, KeptInputIsTheInputFile) {
  const fs::path dir = Folder();
  for (const auto& [name, depth] : {std::pair<std::string, int>{"in.jpg", 8}, {"in16.png", 16}}) {
    const fs::path input = dir / name, output = dir / ("out_" + name);
    WriteImage(input, Noise(1), {.bit_depth = depth});
    PhotoResult kept;
    kept.latent = ReadImage(input);
    kept.restored = false;
    EXPECT_EQ(WritePhotoResult(input, output, kept, false), "");
    EXPECT_EQ(Bytes(output), Bytes(input)) << name;
  }
}

// A restored photo, or a kept one asked for in another format, is encoded from the latent.
TEST(PhotoOutput, RestoredOrOtherFormatIsEncoded) {
  const fs::path dir = Folder();
  const fs::path input = dir / "a.jpg";
  WriteImage(input, Noise(2));
  PhotoResult result;
  result.latent = Noise(3);
  WritePhotoResult(input, dir / "restored.jpg", result, false);
  EXPECT_NE(Bytes(dir / "restored.jpg"), Bytes(input));
  EXPECT_GT(cv::norm(ReadImage(dir / "restored.jpg"), ReadImage(input), cv::NORM_INF), 0.1);
  result.latent = ReadImage(input);
  result.restored = false;
  WritePhotoResult(input, dir / "kept.png", result, false);
  EXPECT_EQ(StoredImageFormat(dir / "kept.png"), ImageFormat::kPng);
  EXPECT_EQ(cv::norm(ReadEncodedImage(dir / "kept.png"), ReadEncodedImage(input), cv::NORM_INF), 0);
}

}  // namespace
}  // namespace unshake
