#include "unshake/kernel/flutter_code.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "unshake/testing/test_data.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

TEST(FlutterCode, RaskarCodeHasItsPublishedShapeAndSpectrum) {
  const FlutterCode c = RaskarCode();
  EXPECT_EQ(c.length(), 52);
  EXPECT_EQ(c.open_chops(), 26);
  EXPECT_EQ(c.bits.front(), 1);
  EXPECT_EQ(c.bits.back(), 1);
  // SOURCES.md: min |DFT| of code/26 zero-padded to 468 = 0.0520.
  const CodeQuality q = ScoreCode(c, 468);
  EXPECT_NEAR(q.min_dft, 0.0520, 5e-4);
  EXPECT_EQ(q.fft_length, 468);
  EXPECT_EQ(ScoreCode(c).fft_length, 468);  // default padding 9 n
}

TEST(FlutterCode, ABoxHasSpectralZerosAndACodeDoesNot) {
  FlutterCode box;
  box.bits.assign(26, 1);
  const CodeQuality b = ScoreCode(box, 468);
  EXPECT_LT(b.min_dft, 1e-6);
  EXPECT_GT(b.noise_gain, 1e6);
  const CodeQuality r = ScoreCode(RaskarCode(), 468);
  EXPECT_GT(r.min_dft, 0.04);
  EXPECT_LT(r.noise_gain, 100);
  // The mean |DFT| of code/26 zero-padded to 468, by a direct DFT sum (Python's cmath, not
  // this code): 0.155391; the box's spectrum is lower on average as well as at its zeros.
  EXPECT_NEAR(r.mean_dft, 0.155391, 1e-6);
  EXPECT_NEAR(b.mean_dft, 0.088709, 1e-6);
}

TEST(FlutterCode, ParsesAndRejects) {
  EXPECT_EQ(ParseFlutterCode("10 1").ToString(), "101");
  EXPECT_THROW(ParseFlutterCode("10a1"), std::invalid_argument);
  EXPECT_THROW(ParseFlutterCode("000"), std::invalid_argument);
  EXPECT_THROW(ParseFlutterCode(""), std::invalid_argument);
}

TEST(FlutterCode, ScoresReproduceTheSearchProgramOutputs) {
  UNSHAKE_REQUIRE_DATA(dir, "flutter_codes/raskar_search_program_outputs");
  int rows = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::vector<StoredCode> codes = ReadFlutterCodes(e.path());
    ASSERT_FALSE(codes.empty()) << e.path();
    for (const StoredCode& s : codes) {
      ASSERT_GT(s.stored_fft_length, 0);
      const CodeQuality q = ScoreCode(s.code, s.stored_fft_length);
      // The files print 6 decimals.
      EXPECT_NEAR(q.min_dft, s.stored_min_dft, 1e-6) << s.code.name << " " << s.code.ToString();
      ++rows;
    }
    // Rows are successive improvements: the last is the best.
    EXPECT_GE(codes.back().stored_min_dft, codes.front().stored_min_dft) << e.path();
  }
  EXPECT_GE(rows, 7);
}

TEST(FlutterCode, ScoresReproduceTheJewelerCatalog) {
  UNSHAKE_REQUIRE_DATA(dir, "flutter_codes/jeweler_catalog");
  int checked = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    for (const StoredCode& s : ReadFlutterCodes(e.path())) {
      if (!s.has_raskar_cost) continue;
      // jeweler's stored cost for this objective is min |rfft| - var |rfft| itself.
      EXPECT_NEAR(ScoreCode(s.code).raskar_score, s.stored_raskar_cost, 2e-6) << e.path();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 17);
}

TEST(FlutterCode, TheLibraryReadsEveryFile) {
  UNSHAKE_REQUIRE_DATA(dir, "flutter_codes");
  const std::vector<StoredCode> all = ReadFlutterCodeLibrary(dir);
  bool raskar = false;
  for (const auto& s : all) raskar = raskar || s.code.ToString() == RaskarCode().ToString();
  EXPECT_TRUE(raskar);
  EXPECT_GT(all.size(), 17u + 7u);
}

TEST(FlutterCode, MalformedFilesAreParseErrors) {
  const auto path = std::filesystem::temp_directory_path() / "BestSeq_n=4k=2T=8.txt";
  {
    std::ofstream out(path);
    out << "4 2 0.5 5 0101\n4 2 0.5 x\n";
  }
  try {
    ReadFlutterCodes(path);
    ADD_FAILURE() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);
  }
  std::filesystem::remove(path);
  EXPECT_THROW(ReadFlutterCodes("/nonexistent/code.txt"), IoError);
}

TEST(FlutterCode, SearchBeatsRandomCodesAndKeepsTheShape) {
  CodeSearchOptions o;
  o.length = 20;
  o.open_chops = 10;
  o.restarts = 4;
  const CodeSearchResult r = SearchFlutterCode(o);
  EXPECT_EQ(r.code.length(), 20);
  EXPECT_EQ(r.code.open_chops(), 10);
  EXPECT_EQ(r.code.bits.front(), 1);
  EXPECT_EQ(r.code.bits.back(), 1);
  std::mt19937_64 rng(5);
  double best_random = 0;
  for (int i = 0; i < 200; ++i) {
    FlutterCode c;
    c.bits.assign(20, 0);
    std::vector<int> idx(20);
    for (int j = 0; j < 20; ++j) idx[j] = j;
    std::shuffle(idx.begin(), idx.end(), rng);
    for (int j = 0; j < 10; ++j) c.bits[idx[j]] = 1;
    best_random = std::max(best_random, ScoreCode(c, 180).min_dft);
  }
  EXPECT_GT(r.quality.min_dft, best_random);
  EXPECT_THROW(SearchFlutterCode({.length = 10, .open_chops = 11}), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
