// ReadBoundedLine is how every text reader reads untrusted files: it must split lines exactly as
// std::getline does and refuse a line over its bound before reading more of it.
#include "unshake/util/bounded_line.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {
namespace {

std::vector<std::string> Lines(const std::string& text, std::size_t max_bytes = kMaxLineBytes) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  std::string line;
  for (int n = 1; ReadBoundedLine(in, line, "t.csv", n, max_bytes); ++n) lines.push_back(line);
  return lines;
}

TEST(BoundedLine, SplitsLikeGetline) {
  EXPECT_EQ(Lines("a\nbc\n"), (std::vector<std::string>{"a", "bc"}));
  EXPECT_EQ(Lines("a\n\nb"), (std::vector<std::string>{"a", "", "b"}));  // no final newline
  EXPECT_EQ(Lines("a\r\n"), (std::vector<std::string>{"a\r"}));          // CR kept, as getline
  EXPECT_TRUE(Lines("").empty());
  EXPECT_EQ(Lines(std::string("a\0b\n", 4)), (std::vector<std::string>{std::string("a\0b", 3)}));
}

TEST(BoundedLine, ALineAtTheBoundIsRead) {
  EXPECT_EQ(Lines("abcd\nef\n", 4), (std::vector<std::string>{"abcd", "ef"}));
  EXPECT_EQ(Lines("abcd", 4), (std::vector<std::string>{"abcd"}));
}

TEST(BoundedLine, ALongerLineIsRefusedWithItsFileAndLine) {
  try {
    Lines("ok\nabcde\n", 4);
    FAIL() << "a 5-byte line passed a 4-byte bound";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "t.csv");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("longer than 4 bytes"), std::string::npos) << e.what();
  }
}

TEST(BoundedLine, StopsReadingAtTheBound) {
  std::istringstream in(std::string(100, 'x'));
  std::string line;
  EXPECT_THROW(ReadBoundedLine(in, line, "t.csv", 1, 10), ParseError);
  EXPECT_EQ(in.tellg(), 11);  // the bound and the byte that passed it, no more
}

TEST(BoundedLine, AFailedStreamReadsNothing) {
  std::istringstream in("a\n");
  in.setstate(std::ios::failbit);
  std::string line = "old";
  EXPECT_FALSE(ReadBoundedLine(in, line, "t.csv", 1));
  EXPECT_TRUE(line.empty());
}

}  // namespace
}  // namespace unshake
