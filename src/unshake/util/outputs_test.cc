// Outputs: all of them or none (StagedOutputs), never a partial file (WriteAtomically), never an
// input or a device overwritten (RequireDistinct, RequireReplaceableOutput).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/util/staged_outputs.h"

namespace unshake {
namespace {

namespace fs = std::filesystem;

// A fresh folder of this test process.
fs::path Folder(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("unshake_util_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int FileCount(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesThroughATemporary) {
  const fs::path dir = Folder("atomic");
  fs::path seen;
  WriteAtomically(dir / "out.png", [&](const fs::path& temp) {
    seen = temp;
    EXPECT_EQ(temp.parent_path(), dir);
    EXPECT_EQ(temp.extension(), ".png");  // encoders choose the format from it
    WriteText(temp, "new");
  });
  EXPECT_EQ(ReadText(dir / "out.png"), "new");
  EXPECT_FALSE(fs::exists(seen));
  EXPECT_EQ(FileCount(dir), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = Folder("atomic_fail");
  WriteText(dir / "out.txt", "old");
  auto half_write = [](const fs::path& temp) {
    WriteText(temp, "half");
    throw std::runtime_error("disk full");
  };
  EXPECT_THROW(WriteAtomically(dir / "out.txt", half_write), std::runtime_error);
  EXPECT_EQ(ReadText(dir / "out.txt"), "old");
  EXPECT_EQ(FileCount(dir), 1);
  EXPECT_THROW(WriteAtomically(dir / "missing" / "out.txt", half_write), IoError);
  fs::remove_all(dir);
}

TEST(AtomicFile, RefusesFoldersAndFifosAsOutputs) {
  const fs::path dir = Folder("replaceable");
  EXPECT_NO_THROW(RequireReplaceableOutput(dir / "new.txt"));
  WriteText(dir / "file.txt", "x");
  EXPECT_NO_THROW(RequireReplaceableOutput(dir / "file.txt"));
  EXPECT_THROW(RequireReplaceableOutput(dir), IoError);
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_THROW(RequireReplaceableOutput(dir / "fifo"), IoError);
  fs::create_symlink(dir / "fifo", dir / "link");  // judged by what it points to
  EXPECT_THROW(RequireReplaceableOutput(dir / "link"), IoError);
  fs::remove_all(dir);
}

TEST(AtomicFile, RequireDistinctSeesLinksToTheInput) {
  const fs::path dir = Folder("distinct");
  WriteText(dir / "in.csv", "1\n");
  fs::create_hard_link(dir / "in.csv", dir / "hard.csv");
  fs::create_symlink(dir / "in.csv", dir / "soft.csv");
  EXPECT_THROW(RequireDistinct(dir / "in.csv", dir / "in.csv"), IoError);
  EXPECT_THROW(RequireDistinct(dir / "in.csv", dir / "hard.csv"), IoError);
  EXPECT_THROW(RequireDistinct(dir / "in.csv", dir / "soft.csv"), IoError);
  EXPECT_NO_THROW(RequireDistinct(dir / "in.csv", dir / "new.csv"));
  fs::remove_all(dir);
}

TEST(StagedOutputs, NothingAppearsBeforeCommit) {
  const fs::path dir = Folder("staged");
  {
    StagedOutputs outputs;
    outputs.Stage(dir / "a.txt", [](const fs::path& temp) { WriteText(temp, "a"); });
    outputs.Stage(dir / "b.txt", [](const fs::path& temp) { WriteText(temp, "b"); });
    EXPECT_FALSE(fs::exists(dir / "a.txt"));
    EXPECT_FALSE(fs::exists(dir / "b.txt"));
    outputs.Commit();
  }
  EXPECT_EQ(ReadText(dir / "a.txt"), "a");
  EXPECT_EQ(ReadText(dir / "b.txt"), "b");
  EXPECT_EQ(FileCount(dir), 2);
  fs::remove_all(dir);
}

TEST(StagedOutputs, AFailedOutputLeavesNoneOfThem) {
  const fs::path dir = Folder("staged_fail");
  {
    StagedOutputs outputs;
    outputs.Stage(dir / "a.txt", [](const fs::path& temp) { WriteText(temp, "a"); });
    EXPECT_THROW(outputs.Stage(dir / "b.txt",
                               [](const fs::path& temp) {
                                 WriteText(temp, "half");
                                 throw std::runtime_error("encoder failed");
                               }),
                 std::runtime_error);
  }  // never committed
  EXPECT_EQ(FileCount(dir), 0);
  StagedOutputs outputs;
  EXPECT_THROW(outputs.Stage(dir / "missing" / "c.txt", [](const fs::path&) {}), IoError);
  EXPECT_THROW(outputs.Stage(dir, [](const fs::path&) {}), IoError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace unshake
