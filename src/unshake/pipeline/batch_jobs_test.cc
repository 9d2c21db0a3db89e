#include "unshake/pipeline/batch_jobs.h"

#include <gtest/gtest.h>

#include "unshake/pipeline/batch.h"
#include "unshake/testing/test_files.h"

namespace unshake {
namespace {

namespace fs = std::filesystem;
using testing::ExpectParseError;
using testing::WriteTestFile;

constexpr const char* kFolder = "unshake_batch_jobs";
const auto kRead = [](const fs::path& p) { ReadBatchJobs(p); };

TEST(BatchJobs, ReadsColumnsLikeThePhotoFlags) {
  const fs::path csv =
      WriteTestFile(kFolder, "jobs.csv",
                    "# a comment\n"
                    "input,output,--imu,camera,Exposure-Start,exposure,no_guard,method,report,"
                    "gyro-bias\n"
                    "a.jpg,out/a.jpg,log.csv,/abs/cam.json,1.5,0.02,yes,hl,,\"0.1,0,-0.2\"\n"
                    "\n"
                    "\"b, c.jpg\",out/b.jpg,log.csv,cam.json,2,,0,,b.json,\n");
  const std::vector<BatchJob> jobs = ReadBatchJobs(csv);
  ASSERT_EQ(jobs.size(), 2u);
  const fs::path dir = csv.parent_path();
  EXPECT_EQ(jobs[0].row, 0);
  EXPECT_EQ(jobs[0].line, 3);
  EXPECT_EQ(jobs[0].job.input, dir / "a.jpg");  // relative to the CSV's folder
  EXPECT_EQ(jobs[0].job.camera, fs::path("/abs/cam.json"));
  EXPECT_DOUBLE_EQ(jobs[0].job.exposure_start_s, 1.5);
  EXPECT_DOUBLE_EQ(jobs[0].job.exposure_s, 0.02);
  EXPECT_TRUE(jobs[0].job.no_guard);
  EXPECT_EQ(jobs[0].job.method, "hl");
  EXPECT_TRUE(jobs[0].job.report.empty());
  EXPECT_EQ(jobs[0].job.gyro_bias_rad_s, std::vector<double>({0.1, 0, -0.2}));
  EXPECT_TRUE(jobs[1].job.gyro_bias_rad_s.empty());
  EXPECT_EQ(jobs[1].line, 5);
  EXPECT_EQ(jobs[1].job.input, dir / "b, c.jpg");
  EXPECT_TRUE(std::isnan(jobs[1].job.exposure_s));  // from EXIF
  EXPECT_FALSE(jobs[1].job.no_guard);
  EXPECT_EQ(jobs[1].job.method, "auto");
  EXPECT_EQ(jobs[1].job.report, dir / "b.json");
}

TEST(BatchJobs, RefusesBadFiles) {
  const std::string header = "input,output,imu,camera,exposure_start\n";
  ExpectParseError(kRead, WriteTestFile(kFolder, "empty.csv", "# only\n"), 0, "header");
  ExpectParseError(
      kRead,
      WriteTestFile(kFolder, "unknown.csv", "input,output,imu,camera,exposure_start,speed\n"), 1,
      "unknown column");
  ExpectParseError(
      kRead, WriteTestFile(kFolder, "twice.csv", "input,output,imu,camera,exposure_start,imu\n"), 1,
      "twice");
  ExpectParseError(kRead,
                   WriteTestFile(kFolder, "missing.csv", "input,output,imu,exposure_start\n"), 1,
                   "\"camera\"");
  ExpectParseError(kRead, WriteTestFile(kFolder, "short.csv", header + "a,b,c,d\n"), 2, "cells");
  ExpectParseError(kRead, WriteTestFile(kFolder, "number.csv", header + "a,b,c,d,soon\n"), 2,
                   "not a number");
  ExpectParseError(kRead, WriteTestFile(kFolder, "blank.csv", header + "a,,c,d,1\n"), 2,
                   "empty output");
  ExpectParseError(kRead, WriteTestFile(kFolder, "quote.csv", header + "\"a,b,c,d,1\n"), 2,
                   "quote");
  ExpectParseError(
      kRead,
      WriteTestFile(kFolder, "yesno.csv",
                    "input,output,imu,camera,exposure_start,linear\na,b,c,d,1,maybe\n"),
      2, "yes/no");
  ExpectParseError(kRead,
                   WriteTestFile(kFolder, "same.csv", header + "a,o.jpg,c,d,1\nb,o.jpg,c,d,2\n"), 3,
                   "line 2");
}

TEST(Shard, TakesEveryNthRowFromI) {
  const Shard s = Shard::Parse("1/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_FALSE(s.Holds(0));
  EXPECT_TRUE(s.Holds(1));
  EXPECT_TRUE(s.Holds(4));
  for (const char* bad : {"3/3", "-1/2", "1", "a/2", "1/0", "1/2x", ""})
    EXPECT_THROW(Shard::Parse(bad), std::invalid_argument) << bad;
}

TEST(Batch, ARowThatCannotRunFailsAloneAndOthersStillRun) {
  const fs::path dir = fs::temp_directory_path() / kFolder;
  const fs::path csv = WriteTestFile(kFolder, "run.csv",
                                     "input,output,imu,camera,exposure_start\n"
                                     "none1.png,o1.png,none.csv,none.json,1\n"
                                     "none2.png,o2.png,none.csv,none.json,1\n");
  std::vector<int> seen;
  BatchOptions options;
  options.jobs = 2;
  options.on_outcome = [&](const BatchOutcome& o) { seen.push_back(o.row); };
  const std::vector<BatchOutcome> outcomes = RunBatch(ReadBatchJobs(csv), options);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_EQ(seen.size(), 2u);
  for (const BatchOutcome& o : outcomes) {
    EXPECT_EQ(o.status, "failed");
    EXPECT_NE(o.error.find("none"), std::string::npos) << o.error;
    EXPECT_EQ(o.ToJson()["report"], nullptr);
  }
  EXPECT_FALSE(fs::exists(dir / "o1.png"));
}

}  // namespace
}  // namespace unshake
