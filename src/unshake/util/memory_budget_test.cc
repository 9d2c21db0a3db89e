// The memory budget every size from input is estimated against (docs/reliability.md, "Limits").
#include "unshake/util/memory_budget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

TEST(MemoryBudget, TheDefaultIsWithinItsRange) {
  EXPECT_GE(MemoryBudgetBytes(), kMinMemoryBudgetBytes);
  EXPECT_LE(MemoryBudgetBytes(), kDefaultMemoryBudgetCapBytes);
}

TEST(MemoryBudget, SetsTheImageLimit) {
  const double before = MemoryBudgetBytes();
  SetMemoryBudgetBytes(4e9);
  EXPECT_DOUBLE_EQ(MaxImagePixels(), 64e6);  // 64 MP at 4 GB
  EXPECT_EQ(MemoryBudgetText(), "4.0 GB memory budget (--memory-budget)");
  SetMemoryBudgetBytes(kMinMemoryBudgetBytes);
  EXPECT_DOUBLE_EQ(MaxImagePixels(), 4e6);
  SetMemoryBudgetBytes(before);
}

TEST(MemoryBudget, RefusesBudgetsOutsideItsRange) {
  const double before = MemoryBudgetBytes();
  for (double bytes :
       {0.0, -1.0, 0.2e9, 1001e9, std::nan(""), std::numeric_limits<double>::infinity(), 1e300}) {
    EXPECT_THROW(SetMemoryBudgetBytes(bytes), std::invalid_argument) << bytes;
    EXPECT_EQ(MemoryBudgetBytes(), before) << bytes;
  }
  try {
    SetMemoryBudgetBytes(1e300);
    FAIL() << "1e300 bytes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--memory-budget 1e+291 GB is outside [0.25, 1000] GB");
  }
}

TEST(Errors, NameTheFileAndLine) {
  EXPECT_STREQ(ParseError("log.csv", 7, "bad time").what(), "log.csv:7: bad time");
  EXPECT_STREQ(ParseError("log.csv", 0, "empty").what(), "log.csv: empty");
  EXPECT_STREQ(IoError("cam.json", "missing").what(), "cam.json: missing");
  EXPECT_THROW(Require(false, "x"), std::invalid_argument);
  EXPECT_NO_THROW(Require(true, "x"));
}

}  // namespace
}  // namespace unshake
