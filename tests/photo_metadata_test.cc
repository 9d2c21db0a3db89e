// A JPEG's own metadata through `unshake photo`: the exposure time comes from its EXIF when
// --exposure is left out, and the deblurred JPEG keeps the EXIF (Make) it came with.
#include "unshake/image/photo_metadata.h"

#include <gtest/gtest.h>

#include <exiv2/exiv2.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gyro_cases.h"
#include "tool_run.h"
#include "unshake/image/metrics.h"

namespace unshake::e2e {
namespace {

namespace fs = std::filesystem;

TEST(PhotoMetadata, ExposureFromExifAndMakeKept) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim05.png");
  const ImuLog log = ReadImuLog(gyro);
  const int64_t start = log.begin_ns() + SecondsToNs(44.6);
  const testing::GyroCase g =
      testing::MakeGyroCase("kodim05", ReadImage(photo), log, start, 0.06, 600, 0.02, 0.003, 5);
  const fs::path dir = fs::temp_directory_path() / ("unshake_exif_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path in = dir / "in.jpg", out = dir / "out.jpg";
  WriteImage(in, g.blurred, {.jpeg_quality = 97});
  {
    auto image = Exiv2::ImageFactory::open(in.string());
    image->readMetadata();
    Exiv2::ExifData exif;
    exif["Exif.Image.Make"] = "UnshakeTestCam";
    exif["Exif.Photo.ExposureTime"] = Exiv2::URational(3, 50);  // 60 ms, as simulated
    image->setExifData(exif);
    image->writeMetadata();
  }
  EXPECT_EQ(ReadPhotoMetadata(in).make, "UnshakeTestCam");
  std::ofstream(dir / "camera.json")
      << R"({"width": 500, "height": 500, "fx": 600, "readout_s": 0.02})";
  char start_s[64];
  std::snprintf(start_s, sizeof start_s, "%.9f", start * 1e-9);
  const ToolRun r =
      RunTool("photo " + in.string() + " -o " + out.string() + " --imu " + gyro.string() +
              " --camera " + (dir / "camera.json").string() + " --exposure-start " + start_s +
              " --report " + (dir / "report.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(dir / "report.json"));
  EXPECT_EQ(report["timing"]["exposure_source"], "EXIF ExposureTime");
  EXPECT_NEAR(report["timing"]["exposure_s"].get<double>(), 0.06, 1e-9);
  const PhotoMetadata kept = ReadPhotoMetadata(out);
  EXPECT_EQ(kept.make, "UnshakeTestCam");
  ASSERT_TRUE(kept.exposure_s.has_value());
  EXPECT_NEAR(*kept.exposure_s, 0.06, 1e-9);
  EXPECT_GT(Psnr(g.sharp, ReadImage(out)), Psnr(g.sharp, ReadImage(in)) + 3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace unshake::e2e
