// unshake codes: list and score flutter-shutter codes; search for a new one.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/exe/common.h"
#include "unshake/kernel/flutter_code.h"

namespace unshake::cli {

namespace {
struct CodesArgs {
  std::string library, json;
  int fft_length = 0, search_length = 0, search_open = 0, restarts = 20;
  uint64_t seed = 1;
};

nlohmann::json Row(const FlutterCode& code, const CodeQuality& q) {
  return {{"name", code.name},
          {"code", code.ToString()},
          {"length", code.length()},
          {"open", code.open_chops()},
          {"fft_length", q.fft_length},
          {"min_dft", q.min_dft},
          {"variance_dft", q.variance_dft},
          {"raskar_score", q.raskar_score},
          {"noise_gain", q.noise_gain}};
}

void RunCodes(const CodesArgs& a) {
  std::vector<FlutterCode> codes;
  codes.push_back(RaskarCode());
  FlutterCode box;
  box.name = "plain26 (box, same open time)";
  box.bits.assign(26, 1);
  codes.push_back(box);  // a plain exposure of the same open time, for comparison
  std::filesystem::path lib = a.library;
  if (lib.empty()) {
    const char* data = std::getenv("UNSHAKE_DATA");
    if (data != nullptr &&
        std::filesystem::is_directory(std::filesystem::path(data) / "flutter_codes")) {
      lib = std::filesystem::path(data) / "flutter_codes";
    }
  }
  if (!lib.empty()) {
    for (const StoredCode& s : ReadFlutterCodeLibrary(lib)) codes.push_back(s.code);
  }
  if (a.search_length > 0) {
    CodeSearchOptions o;
    o.length = a.search_length;
    o.open_chops = a.search_open > 0 ? a.search_open : a.search_length / 2;
    o.fft_length = a.fft_length;
    o.restarts = a.restarts;
    o.seed = a.seed;
    const CodeSearchResult r = SearchFlutterCode(o);
    codes.push_back(r.code);
    std::fprintf(stderr, "%s\n", r.summary.c_str());
  }
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%-40s %4s %4s %8s %10s %9s %10s  %s\n", "name", "n", "open", "min|DFT|", "var|DFT|",
              "raskar", "noise_gain", "code");
  for (const FlutterCode& c : codes) {
    const CodeQuality q = ScoreCode(c, a.fft_length);
    rows.push_back(Row(c, q));
    std::printf("%-40s %4d %4d %8.4f %10.6f %9.4f %10.3g  %s\n", c.name.c_str(), c.length(),
                c.open_chops(), q.min_dft, q.variance_dft, q.raskar_score, q.noise_gain,
                c.ToString().c_str());
  }
  if (!a.json.empty()) WriteJson(a.json, rows);
}
}  // namespace

void AddCodesCommand(CLI::App& app) {
  auto args = std::make_shared<CodesArgs>();
  CLI::App* cmd =
      app.add_subcommand("codes", "list and score flutter-shutter codes, or search for one");
  cmd->add_option("--library", args->library,
                  "folder of code files (default: $UNSHAKE_DATA/flutter_codes, if present)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--fft-length", args->fft_length,
                  "zero-padded DFT length for scoring (default 9 n)");
  cmd->add_option("--search", args->search_length, "also search for the best code of this length");
  cmd->add_option("--open", args->search_open, "open chops of the searched code (default n/2)");
  cmd->add_option("--restarts", args->restarts, "random starts of the search");
  cmd->add_option("--seed", args->seed, "seed of the search");
  cmd->add_option("--json", args->json, "also write the table as JSON");
  cmd->callback([args] { RunCodes(*args); });
}

}  // namespace unshake::cli
