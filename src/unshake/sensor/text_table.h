// Line-by-line numeric tables, shared by the text IMU readers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace unshake {

struct TableRow {
  int line = 0;  // 1-based line number in the file
  std::vector<double> values;
};

struct Table {
  std::vector<std::string> header;  // names of a non-numeric first line, if any
  std::vector<TableRow> rows;
};

// Reads rows of numbers separated by commas, tabs or spaces. Skips blank lines and lines
// starting with '#'. A first non-comment line that is not numeric is the header. A non-numeric
// or non-finite field elsewhere, or a line over 1 MB, is a ParseError with its line.
Table ReadTable(const std::filesystem::path& path);

// Throws IoError unless `path`, where it exists, is a regular file (not /dev/zero, a FIFO or a
// folder, which a reader would wait on or read without end).
void RequireRegularFile(const std::filesystem::path& path);
// The same, and throws IoError naming the size and the limit for a file over `max_bytes`: for
// files read whole (JSON), whose parse takes ~10x their size.
void RequireRegularFileOfAtMost(const std::filesystem::path& path, std::uintmax_t max_bytes);

// The largest text table (a log, a kernel, a depth grid) read: a number of two bytes ("1,")
// becomes a double of eight, so a table takes up to ~4x its size; an eighth of the memory budget
// (500 MB at 4 GB: a 500 Hz log of 20 hours).
std::uintmax_t MaxTextTableBytes();

// ASCII lower case (headers, keys and format names are matched case-blind).
std::string ToLower(std::string s);

// Splits a line at commas, tabs and spaces (runs of blanks count once).
std::vector<std::string> SplitFields(const std::string& line);

}  // namespace unshake
