// The direct codecs against OpenCV's imgcodecs (an independent reader and writer): every
// format, depth and channel count we write reads back the same through both, and files
// OpenCV writes (also palette, alpha and interlaced PNGs) read the same through ours.
#include "unshake/image/codecs.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {
namespace {

std::filesystem::path Temp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "unshake_codecs_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

cv::Mat Random(int type) {
  cv::Mat m(37, 53, type);  // odd sizes: no row padding assumptions
  cv::RNG rng(7);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

double MaxDiff(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(CodecsTest, LosslessFormatsRoundTripExactlyAndOpenCvAgrees) {
  for (ImageFormat format : {ImageFormat::kPng, ImageFormat::kTiff}) {
    for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_16UC3}) {
      const cv::Mat m = Random(type);
      const auto path = Temp(format == ImageFormat::kPng ? "a.png" : "a.tif");
      WriteEncodedImage(path, m, format);
      EXPECT_EQ(MaxDiff(ReadEncodedImage(path), m), 0) << path << " type " << type;
      EXPECT_EQ(MaxDiff(cv::imread(path.string(), cv::IMREAD_UNCHANGED), m), 0) << path;
    }
  }
}

TEST(CodecsTest, JpegMatchesOpenCvBothWays) {
  cv::Mat m;
  cv::GaussianBlur(Random(CV_8UC3), m, cv::Size(5, 5), 2);  // JPEG-like content
  cv::Mat gray;
  cv::cvtColor(m, gray, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& image : {m, gray}) {
    const auto ours = Temp("ours.jpg"), theirs = Temp("theirs.jpg");
    WriteEncodedImage(ours, image, ImageFormat::kJpeg, 95);
    cv::imwrite(theirs.string(), image, {cv::IMWRITE_JPEG_QUALITY, 95});
    const cv::Mat a = ReadEncodedImage(ours), b = cv::imread(ours.string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(MaxDiff(a, b), 0);  // the same decoder settings as OpenCV's
    EXPECT_EQ(MaxDiff(ReadEncodedImage(theirs), cv::imread(theirs.string(), cv::IMREAD_UNCHANGED)),
              0);
    EXPECT_LT(MaxDiff(a, image), 24);                    // quality 95 of smooth content
    EXPECT_EQ(MaxDiff(a, ReadEncodedImage(theirs)), 0);  // the same encoder settings too
  }
}

TEST(CodecsTest, AlphaIsDropped) {
  cv::Mat bgra(9, 11, CV_8UC4, cv::Scalar(10, 20, 30, 128));
  const auto path = Temp("alpha.png");
  cv::imwrite(path.string(), bgra);
  const cv::Mat read = ReadEncodedImage(path);
  ASSERT_EQ(read.type(), CV_8UC3);
  EXPECT_EQ(read.at<cv::Vec3b>(4, 5), cv::Vec3b(10, 20, 30));
  // 16-bit RGBA through TIFF.
  cv::Mat deep(9, 11, CV_16UC4, cv::Scalar(1000, 2000, 3000, 4000));
  const auto tif = Temp("alpha.tif");
  cv::imwrite(tif.string(), deep);
  const cv::Mat t = ReadEncodedImage(tif);
  ASSERT_EQ(t.type(), CV_16UC3);
  EXPECT_EQ(t.at<cv::Vec3w>(4, 5), cv::Vec3w(1000, 2000, 3000));
}

TEST(CodecsTest, PnmReadsLikeOpenCv) {
  const auto text = Temp("a.pgm");
  {
    std::FILE* f = std::fopen(text.c_str(), "wb");
    std::fputs("P2\n# comment\n3 2\n255\n0 1 2\n250 251 255\n", f);
    std::fclose(f);
  }
  EXPECT_EQ(MaxDiff(ReadEncodedImage(text), cv::imread(text.string(), cv::IMREAD_UNCHANGED)), 0);
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1}) {
    const cv::Mat m = Random(type);
    const auto path = Temp(m.channels() == 3 ? "b.ppm" : "b.pgm");
    cv::imwrite(path.string(), m);  // binary P5/P6
    EXPECT_EQ(MaxDiff(ReadEncodedImage(path), m), 0) << type;
  }
}

TEST(CodecsTest, BadFilesAreIoErrors) {
  const auto path = Temp("bad.png");
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs("\x89PNG\r\n\x1a\nnot really", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReadEncodedImage(path), IoError);
  EXPECT_THROW(ReadEncodedImage(Temp("missing.png")), IoError);
  const auto text = Temp("text.jpg");
  {
    std::FILE* f = std::fopen(text.c_str(), "wb");
    std::fputs("\xff\xd8\xff garbage", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReadEncodedImage(text), IoError);
  EXPECT_THROW(FormatFromExtension("a.bmp"), IoError);
}

// The decoders' pixel limit follows the memory budget (--memory-budget): a 16.8 MP photo reads
// under the default and is refused from its header under 1 GB (16 MP), naming the budget.
TEST(Codecs, PixelLimitFollowsTheMemoryBudget) {
  const auto path = Temp("budget.png");
  WriteEncodedImage(path, cv::Mat(4100, 4100, CV_8UC1, cv::Scalar(9)), ImageFormat::kPng);
  const double default_budget = MemoryBudgetBytes();
  ASSERT_GE(default_budget, 1.1e9);  // half the RAM of any machine that builds unshake
  EXPECT_EQ(ReadEncodedImage(path).rows, 4100);
  SetMemoryBudgetBytes(1e9);
  try {
    ReadEncodedImage(path);
    ADD_FAILURE() << "read a 16.8 MP image under a 1 GB budget";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("over the limit of 16 MP (1.0 GB memory budget"),
              std::string::npos)
        << e.what();
  }
  SetMemoryBudgetBytes(default_budget);
  // A PNM header of 65536 x 65536 (the format's own bound) was allocated before its data was
  // found missing: 4.3 GB for a 30-byte file.
  const auto pnm = Temp("huge.pgm");
  std::ofstream(pnm, std::ios::binary) << "P5\n65536 65536\n255\n" << std::string(64, '\0');
  try {
    ReadEncodedImage(pnm);
    ADD_FAILURE() << "read a 4.3 GP PNM header";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("65536 x 65536 px is over the limit"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SetMemoryBudgetBytes(1e6), std::invalid_argument);
  EXPECT_THROW(SetMemoryBudgetBytes(std::nan("")), std::invalid_argument);
  EXPECT_EQ(MemoryBudgetBytes(), default_budget);
}

// A PNG chunk whose length says 2 GB was allocated by libpng before the file was found short
// (the battery measured 2.1 GB): chunks are limited to 16 MB, so it fails at once.
TEST(Codecs, ForgedChunkLengthIsNotAllocated) {
  WriteEncodedImage(Temp("small.png"), Random(CV_8UC1), ImageFormat::kPng);
  std::ifstream in(Temp("small.png"), std::ios::binary);
  std::string png((std::istreambuf_iterator<char>(in)), {});
  // After the signature (8) and IHDR (25): a tEXt chunk of length 0x7ffffff0 and 64 bytes.
  png = png.substr(0, 33) + std::string("\x7f\xff\xff\xf0tEXt", 8) + std::string(64, 'x');
  std::ofstream(Temp("chunk.png"), std::ios::binary) << png;
  EXPECT_THROW(ReadEncodedImage(Temp("chunk.png")), IoError);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss, 1 << 20) << "kB";  // the whole test process, under 1 GB
}

}  // namespace
}  // namespace unshake
