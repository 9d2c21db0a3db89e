#include "unshake/calib/photo_timestamps.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>

#include "unshake/sensor/camera.h"
#include "unshake/sensor/time_values.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

bool ParseDouble(const std::string& s, double& v) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  return ec == std::errc() && ptr == end && !s.empty();
}

// Splits "name,t" at the last comma (names may hold blanks), else at the last blank run.
void SplitLine(const std::string& line, std::string& name, std::string& time) {
  const auto comma = line.rfind(',');
  if (comma != std::string::npos) {
    name = Trim(line.substr(0, comma));
    time = Trim(line.substr(comma + 1));
    return;
  }
  const std::string t = Trim(line);
  const auto blank = t.find_last_of(" \t");
  if (blank == std::string::npos) {
    name.clear();
    time = t;
  } else {
    name = Trim(t.substr(0, blank));
    time = t.substr(blank + 1);
  }
}

}  // namespace

std::vector<int64_t> ReadPhotoTimestamps(const std::filesystem::path& path,
                                         const std::vector<std::filesystem::path>& photos) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open timestamps file");
  const std::string file = path.string();
  const int n = static_cast<int>(photos.size());
  std::vector<int64_t> times(n, 0);
  std::vector<int> line_of(n, 0);  // where each photo was named
  std::string line, name, time;
  int number = 0, rows = 0;
  bool first = true, named = false;
  while (ReadBoundedLine(in, line, file, number + 1)) {
    ++number;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    SplitLine(t, name, time);
    double seconds = 0;
    if (!ParseDouble(time, seconds)) {
      if (first) {  // a header
        first = false;
        continue;
      }
      throw ParseError(file, number, "time \"" + time + "\" is not a number (seconds)");
    }
    if (!TrySecondsToNs(seconds)) {
      throw ParseError(file, number, "time is not finite or beyond ±9e9 s (nanoseconds?)");
    }
    if (rows == 0) named = !name.empty();
    if (named != !name.empty()) {
      throw ParseError(file, number, "either every line names its photo or none does");
    }
    first = false;
    int index = rows;
    if (named) {
      index = -1;
      int parsed = 0;
      const auto [ptr, ec] = std::from_chars(name.data(), name.data() + name.size(), parsed);
      if (ec == std::errc() && ptr == name.data() + name.size()) {
        if (parsed < 0 || parsed >= n) {
          throw ParseError(
              file, number,
              "photo index " + name + " is out of range (0.." + std::to_string(n - 1) + ")");
        }
        index = parsed;
      } else {
        for (int i = 0; i < n && index < 0; ++i) {
          if (photos[i].string() == name) index = i;
        }
        for (int i = 0; i < n && index < 0; ++i) {
          if (photos[i].filename().string() == name) index = i;
        }
        if (index < 0) throw ParseError(file, number, "\"" + name + "\" is none of the photos");
      }
      if (line_of[index] != 0) {
        throw ParseError(file, number,
                         "photo " + photos[index].string() + " already has a time (line " +
                             std::to_string(line_of[index]) + ")");
      }
    } else if (index >= n) {
      throw ParseError(file, number, "more times than the " + std::to_string(n) + " photos given");
    }
    times[index] = SecondsToNs(seconds);
    line_of[index] = number;
    ++rows;
  }
  if (rows != n) {
    if (named) {
      for (int i = 0; i < n; ++i) {
        if (line_of[i] == 0) throw ParseError(file, 0, "no time for photo " + photos[i].string());
      }
    }
    throw ParseError(file, 0, std::to_string(rows) + " times for " + std::to_string(n) + " photos");
  }
  return times;
}

}  // namespace unshake
