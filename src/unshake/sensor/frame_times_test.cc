// The frame-times readers: unshake's CSV, Android's movie_metadata.csv, and their errors.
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
  const auto p = Write("ours.csv", "frame,exposure_start_s,exposure_s\n0,1.5,0.02\n1,1.5333333,0.02\n");
  const std::vector<FrameTime> t = ReadFrameTimes(p);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].exposure_start_ns, 1533333300);
  EXPECT_EQ(t[0].exposure_ns, 20000000);
  EXPECT_LT(t[0].readout_ns, 0);  // the file does not say
}

TEST(FrameTimes, ReadsAndroidMetadataInNanoseconds) {
  const auto p = Write("movie_metadata.csv",
                       "Timestamp[nanosec],fx[px],fy[px],Frame No.,Exposure time[nanosec],Sensor frame duration[nanosec],"
                       "Frame readout time[nanosec],ISO\n"
                       "1560201774322,2943.75,2943.75,170,240000000,240020087,5628402,100\n"
                       "1560441800624,2943.75,2943.75,171,240000000,240020087,5628402,100\n");
  const std::vector<FrameTime> t = ReadFrameTimes(p);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].exposure_start_ns, 1560201774322);
  EXPECT_EQ(t[1].exposure_ns, 240000000);
  EXPECT_EQ(t[1].readout_ns, 5628402);
}

TEST(FrameTimes, RefusesWhatCannotBeAFrameTime) {
  for (const char* bad : {"frame,exposure_start_s,exposure_s\n1,0.0,0.02\n",            // frame 0 missing
                          "frame,exposure_start_s,exposure_s\n0,767767659000,0.02\n",   // ns typed as s
                          "frame,exposure_start_s,exposure_s\n0,1.0,0\n",               // no exposure
                          "frame,exposure_start_s,exposure_s\n0,1.0,0.02\n1,0.5,0.02\n",  // back in time
                          "frame,exposure_start_s,exposure_s\n0,nan,0.02\n",
                          "frame,exposure_start_s,exposure_s\n"}) {
    EXPECT_THROW(ReadFrameTimes(Write("bad.csv", bad)), ParseError) << bad;
  }
  EXPECT_THROW(ReadFrameTimes("/nonexistent/times.csv"), IoError);
}

}  // namespace
}  // namespace unshake
