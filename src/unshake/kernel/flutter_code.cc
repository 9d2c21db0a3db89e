#include "unshake/kernel/flutter_code.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "unshake/sensor/text_table.h"
#include "unshake/util/bounded_line.h"
#include "unshake/util/errors.h"

namespace unshake {

int FlutterCode::open_chops() const {
  return static_cast<int>(std::count(bits.begin(), bits.end(), uint8_t{1}));
}

std::string FlutterCode::ToString() const {
  std::string s;
  for (uint8_t b : bits) s += b ? '1' : '0';
  return s;
}

FlutterCode ParseFlutterCode(const std::string& bits, const std::string& name) {
  FlutterCode code;
  code.name = name;
  for (char c : bits) {
    if (c == '0' || c == '1') {
      code.bits.push_back(static_cast<uint8_t>(c - '0'));
    } else if (!std::isspace(static_cast<unsigned char>(c))) {
      throw std::invalid_argument("flutter code may hold only 0 and 1, got '" + std::string(1, c) +
                                  "'");
    }
  }
  Require(!code.bits.empty(), "flutter code is empty");
  Require(code.open_chops() > 0, "flutter code has no open chop");
  return code;
}

FlutterCode RaskarCode() {
  return ParseFlutterCode("1010000111000001010000110011110111010111001001100111", "raskar2006");
}

namespace {

// |DFT| of the 0/1 sequence zero-padded to `n`, bins 0..n/2 (the rest mirror them).
std::vector<double> HalfSpectrumMagnitude(const std::vector<uint8_t>& bits, int n) {
  std::vector<double> mag(n / 2 + 1);
  for (int f = 0; f <= n / 2; ++f) {
    std::complex<double> s = 0;
    for (std::size_t j = 0; j < bits.size(); ++j) {
      if (bits[j]) s += std::polar(1.0, -2 * std::numbers::pi * f * static_cast<double>(j) / n);
    }
    mag[f] = std::abs(s);
  }
  return mag;
}

double Variance(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  return var / v.size();
}

}  // namespace

CodeQuality ScoreCode(const FlutterCode& code, int fft_length) {
  Require(!code.bits.empty() && code.open_chops() > 0, "flutter code has no open chop");
  const int n = fft_length > 0 ? fft_length : 9 * code.length();
  Require(n >= code.length(), "FFT length shorter than the code");
  const double k = code.open_chops();
  // The full spectrum |DFT(code/k, n)|: bins f and n - f have the same magnitude.
  const std::vector<double> half = HalfSpectrumMagnitude(code.bits, n);
  std::vector<double> full(n);
  for (int f = 0; f < n; ++f) full[f] = half[f <= n / 2 ? f : n - f] / k;
  CodeQuality q;
  q.fft_length = n;
  q.min_dft = *std::min_element(full.begin(), full.end());
  double mean = 0, gain = 0;
  for (double m : full) {
    mean += m;
    gain += 1.0 / std::max(m * m, 1e-300);
  }
  q.mean_dft = mean / n;
  q.variance_dft = Variance(full);
  q.noise_gain = gain / n;
  // jeweler's minimal_variance: the unnormalized, unpadded real DFT (numpy rfft).
  const std::vector<double> r = HalfSpectrumMagnitude(code.bits, code.length());
  q.raskar_score = *std::min_element(r.begin(), r.end()) - Variance(r);
  return q;
}

namespace {

std::vector<StoredCode> ReadBestSeq(const std::filesystem::path& path, std::istream& in) {
  const std::string stem = path.filename().string();
  int fft_length = 0;
  const auto t = stem.find("T=");
  if (t != std::string::npos) fft_length = std::atoi(stem.c_str() + t + 2);
  if (fft_length <= 0) throw ParseError(path.string(), 0, "file name has no T=<fft length>");
  std::vector<StoredCode> out;
  std::string line;
  int line_no = 0;
  while (ReadBoundedLine(in, line, path.string(), ++line_no)) {
    std::istringstream fields(line);
    int n = 0, k = 0;
    double min_fft = 0, decimal = 0;
    std::string bits;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!(fields >> n >> k >> min_fft >> decimal >> bits)) {
      throw ParseError(path.string(), line_no, "expected columns n k minFFT decimal code");
    }
    StoredCode row;
    try {
      row.code = ParseFlutterCode(bits, stem + ":" + std::to_string(line_no));
    } catch (const std::invalid_argument& e) {
      throw ParseError(path.string(), line_no, e.what());
    }
    if (row.code.length() != n || row.code.open_chops() != k) {
      throw ParseError(path.string(), line_no, "code length or open count differs from n, k");
    }
    row.stored_min_dft = min_fft;
    row.stored_fft_length = fft_length;
    out.push_back(row);
  }
  if (out.empty()) throw ParseError(path.string(), 0, "no codes");
  return out;
}

std::vector<StoredCode> ReadJeweler(const std::filesystem::path& path, std::istream& in) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ParseError(path.string(), 0, e.what());
  }
  std::vector<StoredCode> out;
  if (!j.contains("code") || !j["code"].is_object()) {
    throw ParseError(path.string(), 0, "no \"code\" object");
  }
  for (const auto& [key, bits] : j["code"].items()) {
    const std::string objective = j.contains("objective") && j["objective"].contains(key)
                                      ? j["objective"][key].get<std::string>()
                                      : "";
    StoredCode row;
    std::string s;
    for (const auto& b : bits) s += b.get<int>() ? '1' : '0';
    try {
      row.code = ParseFlutterCode(s, "jeweler" + path.stem().string() + "_" + objective);
    } catch (const std::invalid_argument& e) {
      throw ParseError(path.string(), 0, e.what());
    }
    if (objective == "minimal_variance" && j.contains("cost") && j["cost"].contains(key)) {
      row.stored_raskar_cost = j["cost"][key].get<double>();
      row.has_raskar_cost = true;
    }
    out.push_back(row);
  }
  return out;
}

}  // namespace

std::vector<StoredCode> ReadFlutterCodes(const std::filesystem::path& path) {
  RequireRegularFileOfAtMost(path, 16 << 20);  // the jeweler catalog's files are < 10 kB
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open");
  if (path.extension() == ".json") return ReadJeweler(path, in);
  if (path.filename().string().starts_with("BestSeq")) return ReadBestSeq(path, in);
  std::string line, bits;
  for (int line_no = 1; ReadBoundedLine(in, line, path.string(), line_no); ++line_no) {
    if (line.empty() || line[0] == '#') continue;
    bits += line;
  }
  StoredCode row;
  try {
    row.code = ParseFlutterCode(bits, path.stem().string());
  } catch (const std::invalid_argument& e) {
    throw ParseError(path.string(), 0, e.what());
  }
  return {row};
}

std::vector<StoredCode> ReadFlutterCodeLibrary(const std::filesystem::path& folder) {
  if (!std::filesystem::is_directory(folder)) throw IoError(folder.string(), "not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".txt" || ext == ".json")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<StoredCode> out;
  for (const auto& f : files) {
    auto rows = ReadFlutterCodes(f);
    out.insert(out.end(), rows.begin(), rows.end());
  }
  return out;
}

void CodeSearchOptions::Validate() const {
  Require(length >= 2 && length <= 4096, "code search: length must be in [2, 4096]");
  Require(open_chops >= 1 && open_chops <= length,
          "code search: open chops must be in [1, length]");
  Require(fft_length == 0 || fft_length >= length, "code search: FFT length shorter than the code");
  Require(restarts >= 1 && max_sweeps >= 0, "code search: restarts >= 1, sweeps >= 0");
  Require(!first_chop_open || open_chops >= 2 || length == 1,
          "code search: first and last chop open needs 2 open chops");
}

namespace {

// Incremental spectrum of a 0/1 code on bins 0..n/2: flipping chop j adds ±e^{-iωj}.
struct SpectrumState {
  int n;
  std::vector<std::complex<double>> twiddle;  // e^{-2πi f / n}, f = 0..n-1
  std::vector<std::complex<double>> spectrum;

  explicit SpectrumState(int n_) : n(n_), twiddle(n_), spectrum(n_ / 2 + 1) {
    for (int f = 0; f < n; ++f) twiddle[f] = std::polar(1.0, -2 * std::numbers::pi * f / n);
  }
  void Set(const std::vector<uint8_t>& bits) {
    std::fill(spectrum.begin(), spectrum.end(), 0.0);
    for (std::size_t j = 0; j < bits.size(); ++j) {
      if (bits[j]) Add(static_cast<int>(j), 1.0, spectrum);
    }
  }
  void Add(int j, double sign, std::vector<std::complex<double>>& s) const {
    for (int f = 0; f <= n / 2; ++f) s[f] += sign * twiddle[(static_cast<int64_t>(f) * j) % n];
  }
  // (min |S|, variance of |S|) of a spectrum.
  std::pair<double, double> Quality(const std::vector<std::complex<double>>& s) const {
    double mn = 1e300, sum = 0, sum2 = 0;
    for (int f = 0; f <= n / 2; ++f) {
      const double m = std::abs(s[f]);
      mn = std::min(mn, m);
      sum += m;
      sum2 += m * m;
    }
    const double cnt = n / 2 + 1;
    return {mn, sum2 / cnt - (sum / cnt) * (sum / cnt)};
  }
};

bool Better(std::pair<double, double> a, std::pair<double, double> b) {
  if (a.first > b.first + 1e-12) return true;
  return a.first > b.first - 1e-12 && a.second < b.second;
}

}  // namespace

CodeSearchResult SearchFlutterCode(const CodeSearchOptions& options) {
  options.Validate();
  const int len = options.length, open = options.open_chops;
  const int n = options.fft_length > 0 ? options.fft_length : 9 * len;
  std::mt19937_64 rng(options.seed);
  SpectrumState state(n);
  CodeSearchResult result;
  std::pair<double, double> best_q{-1, 0};
  std::vector<uint8_t> best;
  // Chops that may change: with first_chop_open, the first and last stay open.
  const int lo = options.first_chop_open ? 1 : 0, hi = options.first_chop_open ? len - 1 : len;
  const int free_open = options.first_chop_open ? open - 2 : open;
  Require(free_open >= 0 && free_open <= hi - lo, "code search: open chops do not fit");
  for (int restart = 0; restart < options.restarts; ++restart) {
    std::vector<uint8_t> bits(len, 0);
    if (options.first_chop_open) bits[0] = bits[len - 1] = 1;
    std::vector<int> idx;
    for (int j = lo; j < hi; ++j) idx.push_back(j);
    std::shuffle(idx.begin(), idx.end(), rng);
    for (int i = 0; i < free_open; ++i) bits[idx[i]] = 1;
    state.Set(bits);
    auto q = state.Quality(state.spectrum);
    ++result.evaluations;
    std::vector<std::complex<double>> trial(state.spectrum.size());
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      bool improved = false;
      for (int a = lo; a < hi; ++a) {
        if (!bits[a]) continue;
        for (int b = lo; b < hi; ++b) {
          if (bits[b]) continue;
          trial = state.spectrum;
          state.Add(a, -1, trial);
          state.Add(b, 1, trial);
          const auto tq = state.Quality(trial);
          ++result.evaluations;
          if (Better(tq, q)) {
            q = tq;
            state.spectrum = trial;
            bits[a] = 0;
            bits[b] = 1;
            improved = true;
            break;
          }
        }
      }
      if (!improved) break;
    }
    if (Better(q, best_q)) {
      best_q = q;
      best = bits;
    }
  }
  result.code.bits = best;
  result.code.name = "search_n" + std::to_string(len) + "_k" + std::to_string(open);
  result.quality = ScoreCode(result.code, n);
  std::ostringstream s;
  s << "searched " << result.evaluations << " codes of length " << len << " with " << open
    << " open chops: min |DFT| " << result.quality.min_dft << " (padded to " << n << ")";
  result.summary = s.str();
  return result;
}

}  // namespace unshake
