// Bad input through the command-line tool: one "unshake: error:" line naming the file or
// field, exit status 2, and no output file left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "unshake/testing/test_data.h"

namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int status;
  std::string err;
};

// Runs the tool with `args`, capturing stderr.
ToolRun RunTool(const std::string& args) {
  const fs::path err_file = fs::temp_directory_path() / ("unshake_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(UNSHAKE_BINARY) + " " + args + " 2>" + err_file.string() + " >/dev/null";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(err_file);
  std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(err_file);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, err};
}

int CountLines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

class CliErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Expects exit 2, exactly one error line mentioning `needle`, and no file at `output`.
  void ExpectError(const std::string& args, const std::string& needle, const fs::path& output) {
    const ToolRun r = RunTool(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(CountLines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "expected \"" << needle << "\" in: " << r.err;
    if (!output.empty()) EXPECT_FALSE(fs::exists(output)) << output;
    // No temporaries either.
    for (const auto& e : fs::directory_iterator(output.empty() ? dir_ : output.parent_path())) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
  }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
};

TEST_F(CliErrors, HelpExitsZero) {
  EXPECT_EQ(RunTool("--help").status, 0);
  EXPECT_EQ(RunTool("photo --help").status, 0);
}

TEST_F(CliErrors, UnknownOptionAndCommand) {
  const std::string f = Write("x.png", "not an image").string();
  ExpectError("eval " + f + " " + f + " --frobnicate", "frobnicate", {});
  ExpectError("frobnicate", "frobnicate", {});
}

}  // namespace
