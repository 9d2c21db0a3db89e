// The guard in the photo pipeline, end to end on real photos blurred by real phone-gyro windows:
// a still camera's photo comes back untouched, a photo given another moment's log keeps its
// input, and the right log still deblurs (docs/guard.md has the table these come from).
#include <gtest/gtest.h>

#include "gyro_cases.h"
#include "unshake/image/codecs.h"
#include "unshake/image/metrics.h"
#include "unshake/pipeline/photo_pipeline.h"

namespace unshake {
namespace {

// The log's rate scaled by `scale` (a stiller hand).
ImuLog ScaledLog(const ImuLog& log, double scale) {
  SensorSeries g = log.gyro_rad_s();
  for (auto& w : g.values) w *= scale;
  return ImuLog(g, {}, {}, "scaled");
}

PhotoOptions OptionsFor(const testing::GyroCase& g) {
  PhotoOptions o;
  o.camera = g.camera;
  o.exposure = g.exposure;
  return o;
}

TEST(PhotoGuard, StillPhotoComesBackUntouched) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim08.png");
  const ImuLog still = ScaledLog(ReadImuLog(gyro), 0.02);
  const int64_t at = still.begin_ns() + SecondsToNs(67.4);
  const testing::GyroCase g = testing::MakeGyroCase("kodim08 still", ReadImage(photo), still, at,
                                                    0.03, 600, 0.02, 0.003, 1);
  const PhotoResult r = DeblurPhoto(g.blurred, still, OptionsFor(g));
  EXPECT_EQ(r.report["guard"]["decision"], "skipped");
  EXPECT_LT(r.report["guard"]["predicted_blur_px"].get<double>(), 1.5);
  EXPECT_EQ(cv::norm(r.latent, g.blurred, cv::NORM_INF), 0);
  // And through an 8-bit file, as `photo` writes it: the sRGB round trip is exact.
  const std::filesystem::path png =
      std::filesystem::temp_directory_path() / "unshake_guard_still.png";
  WriteImage(png, g.blurred);
  const cv::Mat stored = ReadEncodedImage(png);
  EXPECT_EQ(cv::norm(EncodeForWriting(ReadImage(png), {}), stored, cv::NORM_INF), 0);
  std::filesystem::remove(png);
}

TEST(PhotoGuard, AnotherMomentsLogKeepsTheInput) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim11.png");
  const ImuLog log = ReadImuLog(gyro);
  const int64_t at = log.begin_ns() + SecondsToNs(91.1);
  const testing::GyroCase g =
      testing::MakeGyroCase("kodim11", ReadImage(photo), log, at, 0.06, 600, 0.02, 0.003, 3);
  PhotoOptions wrong = OptionsFor(g);
  wrong.exposure.start_ns += SecondsToNs(7.3);
  const PhotoResult kept = DeblurPhoto(g.blurred, log, wrong);
  EXPECT_EQ(kept.report["guard"]["decision"], "kept-input") << kept.report["guard"].dump();
  EXPECT_EQ(cv::norm(kept.latent, g.blurred, cv::NORM_INF), 0);
  // The same photo with its own log: deblurred, and much sharper (+7.96 dB measured).
  const PhotoResult right = DeblurPhoto(g.blurred, log, OptionsFor(g));
  EXPECT_EQ(right.report["guard"]["decision"], "deblurred") << right.report["guard"].dump();
  EXPECT_GT(Psnr(g.sharp, right.latent), Psnr(g.sharp, g.blurred) + 5);
}

// The right log with the exposure given 20 ms late: no other moment explains the blur better,
// but the log with its offset 20 ms larger does, and deblurring as given would lose 1.6 dB
// (log_check_bench --restore 1 --wrong-shifts 0.02 on this case): the input is kept, and the
// report says where the log fits.
TEST(PhotoGuard, ALateOffsetKeepsTheInputAndSaysWhereTheLogFits) {
  UNSHAKE_REQUIRE_DATA(gyro, "phone_gyro/gyro_train.txt");
  UNSHAKE_REQUIRE_DATA(photo, "kodak24/kodim02.png");
  const ImuLog log = ReadImuLog(gyro);
  const int64_t at = log.begin_ns() + SecondsToNs(105.0);
  const testing::GyroCase g =
      testing::MakeGyroCase("kodim02", ReadImage(photo), log, at, 0.06, 600, 0.02, 0.003, 8);
  PhotoOptions late = OptionsFor(g);
  late.exposure.start_ns += SecondsToNs(0.02);
  const PhotoResult kept = DeblurPhoto(g.blurred, log, late);
  const nlohmann::json& guard = kept.report["guard"];
  EXPECT_EQ(guard["decision"], "kept-input") << guard.dump();
  EXPECT_EQ(cv::norm(kept.latent, g.blurred, cv::NORM_INF), 0);
  // A start given 20 ms late needs an offset 20 ms larger (camera time = IMU time + offset).
  EXPECT_EQ(guard["log_consistency"]["best_shift_ms"].get<double>(), 20) << guard.dump();
  EXPECT_NE(guard["reason"].get<std::string>().find("wrong time offset"), std::string::npos);
  // On time, the same photo deblurs.
  const PhotoResult right = DeblurPhoto(g.blurred, log, OptionsFor(g));
  EXPECT_EQ(right.report["guard"]["decision"], "deblurred") << right.report["guard"].dump();
  EXPECT_GT(Psnr(g.sharp, right.latent), Psnr(g.sharp, g.blurred) + 3);
}

}  // namespace
}  // namespace unshake
