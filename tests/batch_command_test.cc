// `unshake batch` end to end on the demo: two shards together write every output once, a rerun
// skips them all, a failing row gives exit status 1 and its error, a bad jobs file runs nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "demo_files.h"
#include "tool_run.h"
#include "unshake/image/image_io.h"

namespace unshake::e2e {
namespace {

namespace fs = std::filesystem;

// One folder per test: ctest runs the tests of this file in parallel processes.
fs::path TestDir() {
  return fs::temp_directory_path() /
         ("unshake_batch_command_" +
          std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
}

std::string P(const std::string& name) { return (TestDir() / name).string(); }

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// Three rows of the demo's blurred photo (paths relative to the CSV), and the blurred photo.
void MakeJobs(const std::string& csv, const std::string& extra_row = "") {
  std::ofstream out(P(csv));
  const std::string d = DemoDir().string();
  out << "input,output,imu,camera,exposure_start,exposure,method,report\n";
  for (int i = 0; i < 3; ++i) {
    out << "blurred.png,out" << i << ".png," << d << "/hero6.raw," << d
        << "/camera.json,0.2,0.1,gauss,out" << i << ".json\n";
  }
  out << extra_row;
}

class BatchCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::remove_all(TestDir());
    fs::create_directories(TestDir());
    const ToolRun sim = RunTool("simulate " + (DemoDir() / "coffee.png").string() + " -o " +
                                P("blurred.png") + " " + DemoMotion() + " --noise 0.002 --seed 1");
    ASSERT_EQ(sim.status, 0) << sim.err;
  }
};

TEST_F(BatchCommand, TwoShardsWriteEveryOutputOnceAndARerunSkipsThem) {
  MakeJobs("jobs.csv");
  const ToolRun first = RunTool("batch " + P("jobs.csv") + " --shard 0/2");
  const ToolRun second = RunTool("batch " + P("jobs.csv") + " --shard 1/2 --jobs 2");
  ASSERT_EQ(first.status, 0) << first.err;
  ASSERT_EQ(second.status, 0) << second.err;
  std::vector<int> done(3, 0);
  for (const ToolRun* run : {&first, &second}) {
    for (const nlohmann::json& j : JsonLines(run->out)) {
      EXPECT_EQ(j["status"], "done") << j.dump();
      EXPECT_TRUE(fs::exists(j["report"].get<std::string>())) << j.dump();
      ++done[j["row"].get<int>()];
    }
  }
  EXPECT_EQ(done, std::vector<int>({1, 1, 1}));  // rows 0 and 2 in shard 0, row 1 in shard 1
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(fs::exists(P("out" + std::to_string(i) + ".png")));
  // The same job as `photo` runs it: the same file.
  const ToolRun photo = RunTool("photo " + P("blurred.png") + " " + DemoMotion() +
                                " --method gauss -o " + P("photo.png"));
  ASSERT_EQ(photo.status, 0) << photo.err;
  EXPECT_EQ(cv::norm(ReadImage(P("photo.png")), ReadImage(P("out1.png")), cv::NORM_INF), 0);
  const auto start = std::chrono::steady_clock::now();
  const ToolRun rerun = RunTool("batch " + P("jobs.csv"));
  const double rerun_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  const std::vector<nlohmann::json> lines = JsonLines(rerun.out);
  ASSERT_EQ(lines.size(), 3u);
  for (const nlohmann::json& j : lines) EXPECT_EQ(j["status"], "skipped");
  EXPECT_LT(rerun_s, 2.0);
}

TEST_F(BatchCommand, AFailingRowGivesStatusOneAndItsError) {
  const std::string d = DemoDir().string();
  MakeJobs("fail.csv",
           "blurred.png,late.png," + d + "/hero6.raw," + d + "/camera.json,99,0.1,gauss,\n");
  const ToolRun run = RunTool("batch " + P("fail.csv") + " --shard 1/2");  // rows 1 and 3
  EXPECT_EQ(run.status, 1);
  const std::vector<nlohmann::json> lines = JsonLines(run.out);
  ASSERT_EQ(lines.size(), 2u);
  const nlohmann::json& failed = lines[0]["row"] == 3 ? lines[0] : lines[1];
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_NE(failed["error"].get<std::string>().find("does not cover"), std::string::npos)
      << failed.dump();
  EXPECT_NE(run.err.find("line 5"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(P("late.png")));
  EXPECT_TRUE(fs::exists(P("out1.png")));
}

TEST_F(BatchCommand, ABadJobsFileRunsNothing) {
  MakeJobs("bad.csv", "blurred.png,out9.png,x,y,soon,0.1,gauss,\n");
  ToolRun run = RunTool("batch " + P("bad.csv"));
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("bad.csv:5: exposure_start"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(P("out0.png")));
  MakeJobs("shard.csv");
  run = RunTool("batch " + P("shard.csv") + " --shard 2/2");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("I/N"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(P("out0.png")));
}

}  // namespace
}  // namespace unshake::e2e
