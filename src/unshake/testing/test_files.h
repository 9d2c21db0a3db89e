// Small files written by tests, and checks of the errors readers raise for them.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "unshake/util/errors.h"

namespace unshake::testing {

// Writes `text` to `name` in a per-suite temporary folder and returns its path.
inline std::filesystem::path WriteTestFile(const std::string& folder, const std::string& name,
                                           const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// Expects `read(path)` to throw a ParseError on `line` whose message names the file and
// contains `needle`.
inline void ExpectParseError(const std::function<void(const std::filesystem::path&)>& read,
                             const std::filesystem::path& path, int line,
                             const std::string& needle) {
  try {
    read(path);
    ADD_FAILURE() << "no ParseError for " << path;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace unshake::testing
