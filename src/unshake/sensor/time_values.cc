#include "unshake/sensor/time_values.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace unshake {

namespace {

std::string Format(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// The value the user probably meant when `start_s` is in a smaller unit than seconds.
std::string UnitSuggestion(double start_s, double log_begin_s, double log_end_s) {
  struct Unit {
    double per_second;
    const char* name;
  };
  for (const Unit unit :
       {Unit{1e9, "nanoseconds"}, Unit{1e6, "microseconds"}, Unit{1e3, "milliseconds"}}) {
    const double meant_s = start_s / unit.per_second;
    if (meant_s >= log_begin_s && meant_s <= log_end_s) {
      return "; did you mean " + Format(meant_s, "%.9g") + " (" + unit.name + "?)";
    }
  }
  return "";
}

}  // namespace

std::optional<int64_t> TrySecondsToNs(double seconds) {
  if (!std::isfinite(seconds) || std::fabs(seconds) > kMaxTimeS) return std::nullopt;
  return std::llround(seconds * 1e9);
}

int64_t CheckedSecondsToNs(double seconds, const std::string& what) {
  const std::optional<int64_t> ns = TrySecondsToNs(seconds);
  if (!ns) {
    throw std::invalid_argument(what + " = " + Format(seconds, "%g") +
                                " s is not a time within ±9e9 s (nanoseconds typed as seconds?)");
  }
  return *ns;
}

double ParseDurationText(const std::string& text) {
  auto whole_number = [](const std::string& s) -> double {
    try {
      std::size_t used = 0;
      const double v = std::stod(s, &used);
      return used == s.size() ? v : NAN;
    } catch (const std::exception&) {
      return NAN;
    }
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) return whole_number(text);
  return whole_number(text.substr(0, slash)) / whole_number(text.substr(slash + 1));
}

void RequireExposureInLog(const ImuLog& log, double start_s, double end_s, double time_offset_s,
                          const std::string& what) {
  const double begin_s = log.begin_ns() * 1e-9 + time_offset_s;
  const double log_end_s = log.end_ns() * 1e-9 + time_offset_s;
  if (start_s >= begin_s && end_s <= log_end_s) return;
  // Where only the end runs past the log, say where it ends.
  const std::string end = start_s >= begin_s && start_s <= log_end_s
                              ? " (the exposure ends at " + Format(end_s, "%.15g") + " s)"
                              : "";
  throw std::invalid_argument(
      what + " " + Format(start_s, "%.15g") + " s is outside the log: the log covers " +
      Format(begin_s, "%.3f") + "-" + Format(log_end_s, "%.3f") + " s on the camera clock" + end +
      UnitSuggestion(start_s, begin_s, log_end_s) + " (" + log.source() + ")");
}

}  // namespace unshake
