// The frame-times readers: unshake's CSV, Android's movie_metadata.csv, DeepGyro's images.txt,
// and their errors.
#include "unshake/sensor/frame_times.h"

#include <gtest/gtest.h>

#include <fstream>

#include "unshake/testing/test_data.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("unshake_ft_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(FrameTimes, ReadsUnshakesCsv) {
  const auto p =
      Write("ours.csv", "frame,exposure_start_s,exposure_s\n0,1.5,0.02\n1,1.5333333,0.02\n");
  const std::vector<FrameTime> t = ReadFrameTimes(p);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].exposure_start_ns, 1533333300);
  EXPECT_EQ(t[0].exposure_ns, 20000000);
  EXPECT_LT(t[0].readout_ns, 0);  // the file does not say
}

TEST(FrameTimes, ReadsAndroidMetadataInNanoseconds) {
  const auto p = Write("movie_metadata.csv",
                       "Timestamp[nanosec],fx[px],fy[px],Frame No.,Exposure time[nanosec],Sensor "
                       "frame duration[nanosec],"
                       "Frame readout time[nanosec],ISO\n"
                       "1560201774322,2943.75,2943.75,170,240000000,240020087,5628402,100\n"
                       "1560441800624,2943.75,2943.75,171,240000000,240020087,5628402,100\n");
  const std::vector<FrameTime> t = ReadFrameTimes(p);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].exposure_start_ns, 1560201774322);
  EXPECT_EQ(t[1].exposure_ns, 240000000);
  EXPECT_EQ(t[1].readout_ns, 5628402);
}

TEST(FrameTimes, ReadsDeepGyroImagesTxtInNanoseconds) {
  const auto p = Write("images.txt", "767700989000 20000000\n767734321000 20000000\n");
  const std::vector<FrameTime> t = ReadFrameTimes(p);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].exposure_start_ns, 767734321000);
  EXPECT_EQ(t[1].exposure_ns, 20000000);
  EXPECT_LT(t[1].readout_ns, 0);
}

TEST(FrameTimes, ReadsTheRealDeepGyroImagesTxt) {
  UNSHAKE_REQUIRE_DATA(path, "deepgyro/raw_shield_tablet/images/images.txt");
  const std::vector<FrameTime> t = ReadFrameTimes(path);
  ASSERT_EQ(t.size(), 7u);                          // 0001.jpg .. 0007.jpg
  EXPECT_EQ(t[2].exposure_start_ns, 767767659000);  // 0003.jpg, the one docs/photo.md deblurs
  for (const FrameTime& f : t) EXPECT_EQ(f.exposure_ns, 20000000);
}

TEST(FrameTimes, RefusesWhatCannotBeAFrameTime) {
  for (const char* bad :
       {"frame,exposure_start_s,exposure_s\n1,0.0,0.02\n",              // frame 0 missing
        "frame,exposure_start_s,exposure_s\n0,767767659000,0.02\n",     // ns typed as s
        "frame,exposure_start_s,exposure_s\n0,1.0,0\n",                 // no exposure
        "frame,exposure_start_s,exposure_s\n0,1.0,0.02\n1,0.5,0.02\n",  // back in time
        "frame,exposure_start_s,exposure_s\n0,nan,0.02\n", "frame,exposure_start_s,exposure_s\n",
        "767700989000 0\n"}) {  // images.txt with no exposure
    EXPECT_THROW(ReadFrameTimes(Write("bad.csv", bad)), ParseError) << bad;
  }
  EXPECT_THROW(ReadFrameTimes("/nonexistent/times.csv"), IoError);
}

}  // namespace
}  // namespace unshake
