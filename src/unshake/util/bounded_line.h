// Reading a text file line by line with a bound on a line's length: /dev/zero or a file of one
// 5 GB "line" would otherwise be read into memory whole before it is found malformed.
#pragma once

#include <cstddef>
#include <istream>
#include <string>

namespace unshake {

// No text file unshake reads (logs, tables, timestamps) has lines near this long.
constexpr std::size_t kMaxLineBytes = 1 << 20;

// Like std::getline: false at the end of the input. Throws ParseError(file, line_number) on a
// line longer than max_bytes, before reading more of it.
bool ReadBoundedLine(std::istream& in, std::string& line, const std::string& file, int line_number,
                     std::size_t max_bytes = kMaxLineBytes);

}  // namespace unshake
