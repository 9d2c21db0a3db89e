// Where tests find ../shared/data, and how they skip without it.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace unshake::testing {

// $UNSHAKE_DATA, else the build's default (../shared/data beside the project).
std::filesystem::path DataDir();

// The path of `relative` under DataDir(), or empty if it does not exist.
std::filesystem::path DataPath(const std::string& relative);

}  // namespace unshake::testing

// Skips the test with a message when the shared data file is absent.
#define UNSHAKE_REQUIRE_DATA(var, relative)                                 \
  const std::filesystem::path var = ::unshake::testing::DataPath(relative); \
  if (var.empty())                                                          \
  GTEST_SKIP() << "shared data not found: " << (relative) << " (set UNSHAKE_DATA to ../shared/data)"
