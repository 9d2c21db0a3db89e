// The timestamps file of `unshake calibrate`: names, indices, order, header, comments, errors.
#include "unshake/calib/photo_timestamps.h"

#include <gtest/gtest.h>

#include "unshake/testing/test_files.h"

namespace unshake {
namespace {

using testing::ExpectParseError;
using testing::WriteTestFile;

const std::vector<std::filesystem::path> kPhotos = {"shots/a.jpg", "shots/b.jpg", "shots/c 1.jpg"};

std::filesystem::path Write(const std::string& name, const std::string& text) {
  return WriteTestFile("unshake_photo_timestamps", name, text);
}

TEST(PhotoTimestamps, NamesInAnyOrderWithHeaderAndComments) {
  const auto p =
      Write("named.csv", "# mid-exposure times\nphoto,t\nc 1.jpg,3.5\nshots/a.jpg,1.25\n\n1,2\n");
  const std::vector<int64_t> t = ReadPhotoTimestamps(p, kPhotos);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], 1'250'000'000);
  EXPECT_EQ(t[1], 2'000'000'000);  // by index
  EXPECT_EQ(t[2], 3'500'000'000);
}

TEST(PhotoTimestamps, TimesOnlyFollowThePhotos) {
  const auto p = Write("plain.txt", "t\n0.5\n0.75\n1.0\n");
  EXPECT_EQ(ReadPhotoTimestamps(p, kPhotos),
            (std::vector<int64_t>{500'000'000, 750'000'000, 1'000'000'000}));
  const auto blanks = Write("blanks.txt", "a.jpg 0.5\nb.jpg\t0.75\nc 1.jpg 1.0\n");
  EXPECT_EQ(ReadPhotoTimestamps(blanks, kPhotos)[2], 1'000'000'000);
}

TEST(PhotoTimestamps, Errors) {
  auto read = [](const std::filesystem::path& p) { ReadPhotoTimestamps(p, kPhotos); };
  ExpectParseError(read, Write("count.csv", "0.5\n0.75\n"), 0, "2 times for 3 photos");
  ExpectParseError(read, Write("extra.csv", "1\n2\n3\n4\n"), 4, "more times than the 3 photos");
  ExpectParseError(read, Write("bad.csv", "t\n0.5\nx\n1\n"), 3, "is not a number");
  ExpectParseError(read, Write("unknown.csv", "a.jpg,1\nd.jpg,2\n"), 2, "none of the photos");
  ExpectParseError(read, Write("twice.csv", "a.jpg,1\n0,2\nb.jpg,3\n"), 2, "already has a time");
  ExpectParseError(read, Write("missing.csv", "a.jpg,1\nb.jpg,2\n"), 0,
                   "no time for photo shots/c 1.jpg");
  ExpectParseError(read, Write("mixed.csv", "a.jpg,1\n2\n3\n"), 2, "either every line names");
  ExpectParseError(read, Write("index.csv", "7,1\n"), 1, "out of range");
  EXPECT_THROW(ReadPhotoTimestamps("/nonexistent/t.csv", kPhotos), IoError);
}

}  // namespace
}  // namespace unshake
