#include "unshake/sensor/gpmf_reader.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "unshake/sensor/imu_readers.h"
#include "unshake/testing/test_data.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

double RateHz(const SensorSeries& s) {
  return (static_cast<double>(s.size()) - 1) / ((s.t_ns.back() - s.t_ns.front()) * 1e-9);
}

Eigen::Vector3d Mean(const SensorSeries& s) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& v : s.values) m += v;
  return m / static_cast<double>(s.size());
}

double MaxNorm(const SensorSeries& s) {
  double m = 0;
  for (const auto& v : s.values) m = std::max(m, v.norm());
  return m;
}

void ExpectStrictlyIncreasing(const SensorSeries& s) {
  for (std::size_t i = 1; i < s.size(); ++i) ASSERT_GT(s.t_ns[i], s.t_ns[i - 1]) << i;
}

std::vector<uint8_t> ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), {});
}

std::filesystem::path WriteBytes(const std::string& name, const std::vector<uint8_t>& bytes) {
  const auto dir = std::filesystem::temp_directory_path() / "unshake_gpmf_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return p;
}

TEST(GpmfReader, Hero5RawGyroScaleCountAndRate) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero5.raw");
  const ImuLog log = ReadGpmf(path);
  const SensorSeries& g = log.gyro_rad_s();
  ASSERT_EQ(g.size(), 399u);
  ExpectStrictlyIncreasing(g);
  // One payload spread over 1.001 s from t = 0: 399 / 1.001 s = 398.6 Hz.
  EXPECT_EQ(g.t_ns.front(), 0);
  EXPECT_NEAR(g.t_ns[1] - g.t_ns[0], 1.001e9 / 399, 2.0);
  // The first stored sample is (z, x, y) = (185, 153, 105) with SCAL 3755, so in camera axes
  // (x right, y down, z forward) = (X, -Z, Y) = (153, -185, 105) / 3755.
  EXPECT_NEAR(g.values[0].x(), 153.0 / 3755, 1e-12);
  EXPECT_NEAR(g.values[0].y(), -185.0 / 3755, 1e-12);
  EXPECT_NEAR(g.values[0].z(), 105.0 / 3755, 1e-12);
  EXPECT_LT(MaxNorm(g), 10.0);  // rad/s of a hand-held camera, not raw counts
}

TEST(GpmfReader, Hero5RawAccelSeesGravityDownInCameraAxes) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero5.raw");
  const ImuLog log = ReadGpmf(path);
  const SensorSeries& a = log.accel_m_s2();
  ASSERT_EQ(a.size(), 199u);
  // SCAL 418; first stored sample (z, x, y) = (4084, -76, 387).
  EXPECT_NEAR(a.values[0].y(), -4084.0 / 418, 1e-12);
  // A level camera measures the reaction to gravity pointing up, which is -y in camera axes.
  const Eigen::Vector3d m = Mean(a);
  EXPECT_NEAR(m.norm(), 9.8, 1.0);
  EXPECT_LT(m.y(), -8.0);
}

TEST(GpmfReader, KarmaRawMatchesHero5Layout) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/karma.raw");
  const ImuLog log = ReadGpmf(path);
  EXPECT_GT(log.gyro_rad_s().size(), 390u);
  EXPECT_LT(log.gyro_rad_s().size(), 410u);
  EXPECT_EQ(log.accel_m_s2().size(), 196u);
  EXPECT_LT(Mean(log.accel_m_s2()).y(), -8.0);
}

TEST(GpmfReader, Hero6RawUsesItsStreamNameOrder) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero6.raw");
  const ImuLog log = ReadGpmf(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 204u);
  // SCAL 1878: first stored (z, x, y) = (-1211, -345, -508).
  EXPECT_NEAR(log.gyro_rad_s().values[0].x(), -345.0 / 1878, 1e-12);
  EXPECT_NEAR(log.gyro_rad_s().values[0].y(), 1211.0 / 1878, 1e-12);
  EXPECT_LT(Mean(log.accel_m_s2()).y(), -8.0);
}

TEST(GpmfReader, Hero6BleUsesOrin) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero6+ble.raw");
  const ImuLog log = ReadGpmf(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 198u);
  // ORIN "YxZ": stored (Y, -X, Z). First stored gyro (30592, -22976, -30064) / 1878 is one of the
  // implausible start-up rows, which pins the mapping: X = 22976, Y = 30592, Z = -30064;
  // camera (X, -Z, Y).
  const Eigen::Vector3d g0 = log.gyro_rad_s().values[0];
  EXPECT_NEAR(g0.x(), 22976.0 / 1878, 1e-9);
  EXPECT_NEAR(g0.y(), 30064.0 / 1878, 1e-9);
  EXPECT_NEAR(g0.z(), 30592.0 / 1878, 1e-9);
  // Its accelerometer (stored third channel = Z = up, 4295/418) agrees with the other cameras.
  EXPECT_LT(Mean(log.accel_m_s2()).y(), -8.0);
}

TEST(GpmfReader, FusionRawHasStmpAndFloatAccel) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/Fusion.raw");
  const ImuLog log = ReadGpmf(path);
  const SensorSeries& g = log.gyro_rad_s();
  EXPECT_EQ(g.size(), 3300u);
  EXPECT_NEAR(RateHz(g), 3300 / 1.001, 5.0);
  // STMP of the first gyro sample: 82006526 us.
  EXPECT_EQ(g.t_ns.front(), 82006526000);
  EXPECT_EQ(log.accel_m_s2().size(), 197u);
  EXPECT_NEAR(Mean(log.accel_m_s2()).norm(), 9.8, 1.5);  // float32 ACCL, SCAL 1
  EXPECT_LT(MaxNorm(g), 35.0);
}

TEST(GpmfReader, KarmaMp4CountsRateAndMonotonicTime) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/karma.mp4");
  const ImuLog log = ReadImuLog(path);  // dispatch by extension
  const SensorSeries& g = log.gyro_rad_s();
  EXPECT_EQ(g.size(), 4795u);
  ExpectStrictlyIncreasing(g);
  // 4767 samples precede the 13th payload, which starts at 12 x 1.001 s: 396.9 Hz. (SOURCES.md's
  // 398.6 Hz is 399 / 1.001 s, the full payloads only; three payloads hold 392.)
  EXPECT_NEAR(RateHz(g), 4767 / 12.012, 1.0);
  EXPECT_NEAR(g.t_ns.front() * 1e-9, 0.0, 0.05);
  EXPECT_NEAR((g.t_ns.back() - g.t_ns.front()) * 1e-9, 12.0, 0.15);
  EXPECT_LT(MaxNorm(g), 10.0);
  const SensorSeries& a = log.accel_m_s2();
  ExpectStrictlyIncreasing(a);
  EXPECT_NEAR(RateHz(a), 2383 / 12.012, 1.0);
  EXPECT_NEAR(Mean(a).norm(), 9.8, 1.0);
  EXPECT_LT(Mean(a).y(), -8.0);
  // Estimated across payloads: no jump in spacing at payload boundaries.
  const int64_t d0 = g.t_ns[1] - g.t_ns[0];
  for (std::size_t i = 1; i < g.size(); ++i) ASSERT_NEAR(g.t_ns[i] - g.t_ns[i - 1], d0, 2) << i;
}

TEST(GpmfReader, MaxHeroModeMp4UsesOrin) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/max-heromode.mp4");
  const ImuLog log = ReadGpmf(path);
  EXPECT_EQ(log.gyro_rad_s().size(), 2082u);
  EXPECT_EQ(log.accel_m_s2().size(), 2082u);
  EXPECT_NEAR(RateHz(log.gyro_rad_s()), 197.5, 1.5);
  ExpectStrictlyIncreasing(log.gyro_rad_s());
  EXPECT_LT(MaxNorm(log.gyro_rad_s()), 10.0);
  EXPECT_NEAR(Mean(log.accel_m_s2()).norm(), 9.8, 1.0);
  // ORIN "XzY" (stored X, -Z, Y): the camera is held level, so gravity's reaction is -y.
  EXPECT_LT(Mean(log.accel_m_s2()).y(), -8.0);
}

TEST(GpmfReader, TruncatedAndCorruptFilesThrowParseError) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/karma.mp4");
  const std::vector<uint8_t> bytes = ReadBytes(path);
  // Cut in the middle of the file: the moov box (at the end) runs past the end.
  for (double frac : {0.999, 0.9, 0.5, 0.01}) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() * frac));
    EXPECT_THROW(ReadGpmf(WriteBytes("cut.mp4", cut)), ParseError) << frac;
  }
  // Every 4-byte field of the GPMF track's boxes overwritten with 0xFFFFFFFF in turn (sizes,
  // counts, offsets): always a clean ParseError or a log, never a crash or a huge allocation.
  std::size_t moov = 0;
  for (std::size_t i = 4; i + 4 <= bytes.size(); ++i) {
    if (std::memcmp(&bytes[i], "moov", 4) == 0) moov = i - 4;
  }
  ASSERT_GT(moov, 0u);
  // The GPMF track: the last 'trak' that starts before the moov's 'gpmd' sample description.
  std::size_t gpmd = 0, trak = 0;
  for (std::size_t i = moov; i + 4 <= bytes.size(); ++i) {
    if (std::memcmp(&bytes[i], "gpmd", 4) == 0) gpmd = i;
  }
  for (std::size_t i = moov; i + 4 <= gpmd; ++i) {
    if (std::memcmp(&bytes[i], "trak", 4) == 0) trak = i - 4;
  }
  ASSERT_GT(trak, moov);
  const std::size_t trak_end =
      trak + ((std::size_t(bytes[trak]) << 24) | (std::size_t(bytes[trak + 1]) << 16) |
              (std::size_t(bytes[trak + 2]) << 8) | bytes[trak + 3]);
  ASSERT_LE(trak_end, bytes.size());
  // Patched in place (and restored) so the test does not rewrite 4 MB per case.
  const auto bad = WriteBytes("bad.mp4", bytes);
  std::fstream patch(bad, std::ios::in | std::ios::out | std::ios::binary);
  int parse_errors = 0, logs = 0;
  for (std::size_t i = trak; i + 4 <= trak_end; i += 4) {
    patch.seekp(static_cast<std::streamoff>(i));
    patch.write("\xff\xff\xff\xff", 4);
    patch.flush();
    try {
      ReadGpmf(bad);
      ++logs;  // a field the reader does not use
    } catch (const ParseError&) {
      ++parse_errors;
    }
    patch.seekp(static_cast<std::streamoff>(i));
    patch.write(reinterpret_cast<const char*>(&bytes[i]), 4);
  }
  EXPECT_GT(parse_errors, 20);
  EXPECT_GT(logs, 0);
}

TEST(GpmfReader, CorruptRawPayloadThrowsParseError) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero5.raw");
  const std::vector<uint8_t> bytes = ReadBytes(path);
  std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + 1000);
  EXPECT_THROW(ReadGpmf(WriteBytes("cut.raw", cut)), ParseError);
  std::vector<uint8_t> big = bytes;
  big[6] = big[7] = 0xff;  // DEVC repeat count far beyond the file
  EXPECT_THROW(ReadGpmf(WriteBytes("big.raw", big)), ParseError);
  EXPECT_THROW(ReadGpmf(WriteBytes("junk.raw", {1, 2, 3, 4, 5, 6, 7, 8, 9})), ParseError);
  EXPECT_THROW(ReadGpmf(WriteBytes("none.raw", {})), ParseError);
  EXPECT_THROW(ReadGpmf("/nonexistent/x.mp4"), IoError);
  // Each 4-byte word of the payload set to 0xffffffff in turn: a ParseError or a log, nothing else.
  int parse_errors = 0;
  // The first 320 bytes hold the DEVC, STRM, SCAL, STNM, ... headers; later ones are sample data.
  for (std::size_t i = 0; i + 4 <= 320; i += 4) {
    std::vector<uint8_t> bad = bytes;
    for (int k = 0; k < 4; ++k) bad[i + k] = 0xff;
    try {
      ReadGpmf(WriteBytes("word.raw", bad));
    } catch (const ParseError&) {
      ++parse_errors;
    }
  }
  EXPECT_GT(parse_errors, 10);
}

// The GYRO stream's SCAL forged: 0 or negative is refused by the reader, 1 (raw counts read as
// rad/s, which used to make `simulate` hang) by the log's rate limit; both as a ParseError.
TEST(GpmfReader, ForgedGyroScaleIsRefused) {
  UNSHAKE_REQUIRE_DATA(path, "gopro_gpmf/hero5.raw");
  const std::vector<uint8_t> bytes = ReadBytes(path);
  std::size_t gyro = 0, scal = 0;
  for (std::size_t i = 0; i + 4 <= bytes.size() && gyro == 0; ++i) {
    if (std::memcmp(&bytes[i], "SCAL", 4) == 0) scal = i;
    if (std::memcmp(&bytes[i], "GYRO", 4) == 0) gyro = i;
  }
  ASSERT_GT(gyro, scal);
  ASSERT_EQ(bytes[scal + 4], 's');  // one int16 after the 8-byte key/type/size/repeat
  const auto with_scale = [&](int16_t value) {
    std::vector<uint8_t> forged = bytes;
    forged[scal + 8] = static_cast<uint8_t>(static_cast<uint16_t>(value) >> 8);
    forged[scal + 9] = static_cast<uint8_t>(value & 0xff);
    return WriteBytes("scal" + std::to_string(value) + ".raw", forged);
  };
  for (int16_t value : {0, -3755}) {
    try {
      ReadGpmf(with_scale(value));
      ADD_FAILURE() << "accepted SCAL " << value;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("must be positive"), std::string::npos) << e.what();
    }
  }
  try {
    ReadGpmf(with_scale(1));
    ADD_FAILURE() << "accepted SCAL 1";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("rad/s, outside [-100, 100] rad/s"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace unshake
