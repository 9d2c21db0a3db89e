#include "unshake/sensor/text_table.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string current;
  bool pending = false;  // a comma ends a field even if it is empty
  for (char c : line) {
    if (c == ',') {
      fields.push_back(current);
      current.clear();
      pending = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      if (!current.empty()) {
        fields.push_back(current);
        current.clear();
        pending = false;
      }
    } else {
      current += c;
      pending = true;
    }
  }
  if (!current.empty() || (pending && !fields.empty() && line.back() == ',')) {
    fields.push_back(current);
  }
  return fields;
}

static bool ParseNumber(const std::string& s, double& v) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc() && ptr == end) return true;
  // from_chars rejects "nan"/"inf" spellings in some forms; treat them as numbers to report.
  if (s == "nan" || s == "NaN" || s == "-nan" || s == "inf" || s == "-inf") {
    v = std::nan("");
    return true;
  }
  return false;
}

std::uintmax_t MaxTextTableBytes() { return static_cast<std::uintmax_t>(MemoryBudgetBytes() / 8); }

Table ReadTable(const std::filesystem::path& path) {
  RequireRegularFileOfAtMost(path, MaxTextTableBytes());
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open IMU log");
  Table table;
  std::string line;
  int number = 0;
  bool first = true;
  while (ReadBoundedLine(in, line, path.string(), number + 1)) {
    ++number;
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    const std::vector<std::string> fields = SplitFields(line);
    TableRow row{number, {}};
    row.values.reserve(fields.size());
    bool numeric = true;
    for (const std::string& f : fields) {
      double v;
      if (!ParseNumber(f, v)) {
        numeric = false;
        break;
      }
      row.values.push_back(v);
    }
    if (!numeric) {
      if (first) {
        table.header = fields;
        first = false;
        continue;
      }
      throw ParseError(path.string(), number, "not a row of numbers: \"" + line + "\"");
    }
    first = false;
    for (double v : row.values) {
      if (!std::isfinite(v)) throw ParseError(path.string(), number, "value is not finite");
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string ToLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void RequireRegularFile(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error)) {
    // A device (/dev/zero), a FIFO or a folder never ends or never holds a log.
    throw IoError(path.string(), "not a regular file");
  }
}

void RequireRegularFileOfAtMost(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  RequireRegularFile(path);
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > max_bytes) {
    throw IoError(path.string(), std::to_string(size >> 20) + " MB, over the " +
                                     std::to_string(max_bytes >> 20) + " MB such a file may hold");
  }
}

}  // namespace unshake
