// Flutter-shutter (coded exposure) codes: n chops, bit 1 = shutter open (Raskar et al. 2006).
// A code library, the codes' spectral quality, and a search for good codes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace unshake {

struct FlutterCode {
  std::string name;           // where it came from ("raskar2006", a file name and row, ...)
  std::vector<uint8_t> bits;  // first chop first; 1 = open

  int length() const { return static_cast<int>(bits.size()); }
  int open_chops() const;
  std::string ToString() const;  // "1010..."
};

// Parses a string of '0'/'1' (spaces ignored); throws std::invalid_argument otherwise, or when
// the code has no open chop.
FlutterCode ParseFlutterCode(const std::string& bits, const std::string& name = "");

// The 52-chop code of Raskar, Agrawal and Tumblin 2006 (26 open).
FlutterCode RaskarCode();

// The spectrum of a code as a blur: |DFT| of code / open_chops, zero-padded to `fft_length`.
struct CodeQuality {
  int fft_length = 0;
  double min_dft = 0;  // smallest |DFT| (0 for a plain box of the same length: it has zeros)
  double mean_dft = 0;
  double variance_dft = 0;  // population variance of |DFT|
  // Raskar's criterion: large min |DFT|, small variance; score = min - variance on the
  // unnormalized real DFT (as the jeweler library scores codes; larger is better).
  double raskar_score = 0;
  // Noise gain of inverting the code's blur (mean 1/|DFT|² over the padded spectrum): the
  // factor by which white noise grows under an unregularized inverse. Smaller is better.
  double noise_gain = 0;
};

// `fft_length` 0 means 9 x the code's length (Raskar's padding of a 52-chop code to 468).
CodeQuality ScoreCode(const FlutterCode& code, int fft_length = 0);

// One row of a code file: the code, and the quality value the file stores for it (NaN if none).
struct StoredCode {
  FlutterCode code;
  double stored_min_dft = -1;     // BestSeq files: min |DFT(code/k, T)|; < 0 if absent
  int stored_fft_length = 0;      // T of a BestSeq file
  double stored_raskar_cost = 0;  // jeweler catalog: "cost" of "minimal_variance" (= raskar_score)
  bool has_raskar_cost = false;
};

// Reads a code file: a text file with one 0/1 string (lines starting with '#' are comments),
// a code-search output "BestSeq_n=..k=..T=...txt" (columns n k minFFT decimal code; every row),
// or a jeweler catalog N.json (its "minimal_variance" code). Throws IoError/ParseError.
std::vector<StoredCode> ReadFlutterCodes(const std::filesystem::path& path);

// Every code file in a folder tree (recursively, sorted by path).
std::vector<StoredCode> ReadFlutterCodeLibrary(const std::filesystem::path& folder);

struct CodeSearchOptions {
  int length = 52;
  int open_chops = 26;
  int fft_length = 0;   // 0: 9 x length
  int restarts = 20;    // random starts
  int max_sweeps = 50;  // swap-improvement sweeps per start
  uint64_t seed = 1;
  bool first_chop_open = true;  // a code starts and ends with an open chop (no wasted window)

  void Validate() const;
};

struct CodeSearchResult {
  FlutterCode code;
  CodeQuality quality;
  int evaluations = 0;
  std::string summary;
};

// Searches for the code with the largest min |DFT| (ties: smaller variance) of the given length
// and open count: random starts, then hill climbing by swapping one open and one closed chop.
CodeSearchResult SearchFlutterCode(const CodeSearchOptions& options = {});

}  // namespace unshake
