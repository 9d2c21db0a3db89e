#include "unshake/pipeline/batch_jobs.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <set>

#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace fs = std::filesystem;

const std::vector<std::string>& BatchColumns() {
  static const std::vector<std::string> columns = {
      "input",          "output",    "imu",     "camera",      "report",   "imu_format",
      "exposure_start", "exposure",  "readout", "time_offset", "method",   "forward_model",
      "noise",          "gyro_bias", "linear",  "refine",      "no_guard", "calibrate"};
  return columns;
}

namespace {

struct Cells {
  int line;
  std::vector<std::string> values;
};

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// One CSV line: commas separate, double quotes quote ("" inside is a quote).
std::vector<std::string> SplitCsv(const std::string& path, int line, const std::string& text) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
      cells.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  if (quoted) throw ParseError(path, line, "unterminated quote");
  for (std::string& cell : cells) cell = Trim(cell);
  return cells;
}

// "exposure-start", "--exposure-start" and "Exposure_Start" all name exposure_start.
std::string ColumnName(std::string name) {
  name.erase(0, name.find_first_not_of('-'));
  for (char& c : name) c = c == '-' ? '_' : static_cast<char>(std::tolower(c));
  return name;
}

double Number(const std::string& path, int line, const std::string& column,
              const std::string& cell) {
  double v = 0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || end != cell.data() + cell.size())
    throw ParseError(path, line, column + " \"" + cell + "\" is not a number");
  return v;
}

// "BX,BY,BZ" (quoted in the CSV), "BX BY BZ" or "BX;BY;BZ".
std::vector<double> Numbers(const std::string& path, int line, const std::string& column,
                            const std::string& cell) {
  std::vector<double> values;
  std::string token;
  for (const char c : cell + ' ') {
    if (c == ',' || c == ';' || c == ' ') {
      if (!token.empty()) values.push_back(Number(path, line, column, token));
      token.clear();
    } else {
      token += c;
    }
  }
  return values;
}

bool YesNo(const std::string& path, int line, const std::string& column, const std::string& cell) {
  std::string v = cell;
  for (char& c : v) c = static_cast<char>(std::tolower(c));
  if (v == "1" || v == "true" || v == "yes") return true;
  if (v.empty() || v == "0" || v == "false" || v == "no") return false;
  throw ParseError(path, line, column + " \"" + cell + "\" must be 1/0, true/false or yes/no");
}

// Sets the job's field for one non-empty cell.
void SetField(const std::string& path, int line, const fs::path& folder, const std::string& column,
              const std::string& cell, PhotoJob* job) {
  const auto file = [&] {
    return fs::path(cell).is_absolute() ? fs::path(cell) : folder / cell;
  };  // folder may be empty
  const auto number = [&] { return Number(path, line, column, cell); };
  const auto yes = [&] { return YesNo(path, line, column, cell); };
  if (column == "input")
    job->input = file();
  else if (column == "output")
    job->output = file();
  else if (column == "imu")
    job->imu = file();
  else if (column == "camera")
    job->camera = file();
  else if (column == "report")
    job->report = file();
  else if (column == "imu_format")
    job->imu_format = cell;
  else if (column == "exposure_start")
    job->exposure_start_s = number();
  else if (column == "exposure")
    job->exposure_s = number();
  else if (column == "readout")
    job->readout_s = number();
  else if (column == "time_offset")
    job->time_offset_s = number();
  else if (column == "method")
    job->method = cell;
  else if (column == "forward_model")
    job->forward_model = cell;
  else if (column == "noise")
    job->noise = number();
  else if (column == "linear")
    job->linear = yes();
  else if (column == "refine")
    job->refine = yes();
  else if (column == "no_guard")
    job->no_guard = yes();
  else if (column == "gyro_bias")
    job->gyro_bias_rad_s = Numbers(path, line, column, cell);
  else if (column == "calibrate")
    job->calibrate = yes() ? "default" : "";
}

std::vector<Cells> ReadRows(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open");
  std::vector<Cells> rows;
  std::string text;
  for (int line = 1; ReadBoundedLine(in, text, path.string(), line); ++line) {
    const std::string trimmed = Trim(text);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    rows.push_back({line, SplitCsv(path.string(), line, text)});
  }
  if (rows.empty()) throw ParseError(path.string(), 0, "no header line (input,output,imu,...)");
  return rows;
}

std::vector<std::string> Header(const std::string& path, const Cells& header) {
  std::vector<std::string> columns;
  const auto& known = BatchColumns();
  for (const std::string& cell : header.values) {
    const std::string name = ColumnName(cell);
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw ParseError(path, header.line, "unknown column \"" + cell + "\" (docs/batch.md)");
    if (std::find(columns.begin(), columns.end(), name) != columns.end())
      throw ParseError(path, header.line, "column \"" + cell + "\" given twice");
    columns.push_back(name);
  }
  for (const char* needed : {"input", "output", "imu", "camera", "exposure_start"}) {
    if (std::find(columns.begin(), columns.end(), needed) == columns.end())
      throw ParseError(path, header.line, std::string("no \"") + needed + "\" column");
  }
  return columns;
}

// Two rows (in any shard) writing one file would race: refused before anything runs.
void CheckDistinctOutputs(const std::string& path, const std::vector<BatchJob>& jobs) {
  std::map<fs::path, int> writer;
  for (const BatchJob& j : jobs) {
    for (const fs::path& out : j.job.Outputs()) {
      const fs::path key = fs::weakly_canonical(out);
      const auto [it, fresh] = writer.emplace(key, j.line);
      if (!fresh) {
        throw ParseError(
            path, j.line,
            out.string() + " is written by line " + std::to_string(it->second) + " too");
      }
    }
  }
}

}  // namespace

std::vector<BatchJob> ReadBatchJobs(const fs::path& path) {
  const std::string name = path.string();
  const std::vector<Cells> rows = ReadRows(path);
  const std::vector<std::string> columns = Header(name, rows[0]);
  const fs::path folder = path.parent_path();  // empty for a CSV in the working folder
  std::vector<BatchJob> jobs;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const Cells& row = rows[r];
    if (row.values.size() != columns.size()) {
      throw ParseError(name, row.line,
                       std::to_string(row.values.size()) + " cells, the header has " +
                           std::to_string(columns.size()));
    }
    BatchJob j{static_cast<int>(r - 1), row.line, {}};
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (!row.values[c].empty())
        SetField(name, row.line, folder, columns[c], row.values[c], &j.job);
    }
    for (const char* needed : {"input", "output", "imu", "camera", "exposure_start"}) {
      const auto c = std::find(columns.begin(), columns.end(), needed) - columns.begin();
      if (row.values[c].empty()) throw ParseError(name, row.line, std::string("empty ") + needed);
    }
    jobs.push_back(std::move(j));
  }
  CheckDistinctOutputs(name, jobs);
  return jobs;
}

}  // namespace unshake
