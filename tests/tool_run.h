// Runs the unshake binary (UNSHAKE_BINARY) from the end-to-end tests.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace unshake::e2e {

struct ToolRun {
  int status;
  std::string out, err;
};

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// `unshake ARGS`, capturing its exit status, stdout and stderr.
inline ToolRun RunTool(const std::string& args) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("unshake_run_" + std::to_string(::getpid())))
          .string();
  const std::string cmd =
      std::string(UNSHAKE_BINARY) + " " + args + " >" + base + ".out 2>" + base + ".err";
  const int raw = std::system(cmd.c_str());
  ToolRun r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, Slurp(base + ".out"), Slurp(base + ".err")};
  std::filesystem::remove(base + ".out");
  std::filesystem::remove(base + ".err");
  return r;
}

}  // namespace unshake::e2e
