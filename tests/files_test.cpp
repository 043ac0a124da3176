// The BicycleParameters text format (core/files/bp_text.h): every file of its data set reads, a
// written file reads back to the same doubles, and malformed lines are errors naming the file,
// the line and the rule.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/files/bp_text.h"
#include "tests/slurp.h"

namespace fs = std::filesystem;
using bikestab::ValidationError;
using namespace bikestab::files;

namespace {

using bikestab::test::slurp;

std::vector<bikestab::FieldError> errors_of(std::string_view text) {
  try {
    parse_text_file(text, "Bad.txt");
  } catch (const ValidationError& e) {
    return e.errors();
  }
  return {};
}

}  // namespace

TEST(BpText, EveryFileOfTheDataSetReads) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(BIKESTAB_DATA_DIR "/bicycleparameters")) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name.find("Yeadon") != std::string::npos || e.path().extension() != ".txt" ||
        name == "LICENSE.txt" || name.find("Template") != std::string::npos)  // a blank form: refused
      continue;
    SCOPED_TRACE(e.path().string());
    const TextFile f = parse_text_file(slurp(e.path()), name);
    EXPECT_GT(f.entries.size(), 5u);
    ++files;
  }
  EXPECT_EQ(files, 28);  // 12 Benchmark.txt, 13 Measured.txt, 3 riders' Benchmark.txt
}

TEST(BpText, BrowserBenchmarkValuesAndDeviations) {
  const TextFile f = parse_text_file(
      slurp(BIKESTAB_DATA_DIR "/bicycleparameters/bicycles/Browser/Parameters/BrowserBenchmark.txt"),
      "BrowserBenchmark.txt");
  ASSERT_NE(f.find("IBxx"), nullptr);
  EXPECT_EQ(f.find("IBxx")->values[0].value, 0.52962890621);
  EXPECT_EQ(f.find("IBxx")->values[0].std, 0.00247550148476);
  EXPECT_EQ(f.find("IBxx")->line, 1);
  EXPECT_EQ(f.find("w")->values[0].value, 1.121);
}

TEST(BpText, ListsScaledFormsAndComments) {
  const TextFile f = parse_text_file("# a comment\n d1 = 0.0370713+/-0.00004, 0.03703574+/-0.00004\n"
                                     "LhbF=0.6552\nx = (1.25+/-0.5)e-3 # trailing\nnF = 13\n",
                                     "F.txt");
  ASSERT_EQ(f.find("d1")->values.size(), 2u);
  EXPECT_EQ(f.find("d1")->values[1].value, 0.03703574);
  EXPECT_EQ(f.find("d1")->line, 2);
  EXPECT_EQ(f.find("LhbF")->values[0].value, 0.6552);
  EXPECT_DOUBLE_EQ(f.find("x")->values[0].value, 1.25e-3);
  EXPECT_DOUBLE_EQ(f.find("x")->values[0].std, 0.5e-3);
  EXPECT_EQ(f.find("nF")->values[0].std, 0.0);
}

TEST(BpText, WrittenTextReadsBackBitForBit) {
  const std::vector<std::pair<std::string, Measured>> entries = {
      {"w", {1.02, 0}}, {"IBxz", {-0.1162856078780001, 0.00114783359707}}, {"tiny", {1e-300, 3e-310}}};
  const TextFile f = parse_text_file(write_text_file(entries), "W.txt");
  ASSERT_EQ(f.entries.size(), entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    EXPECT_EQ(f.entries[i].name, entries[i].first);
    EXPECT_EQ(f.entries[i].values[0].value, entries[i].second.value);
    EXPECT_EQ(f.entries[i].values[0].std, entries[i].second.std);
  }
}

TEST(BpText, MalformedLinesNameFileLineAndRule) {
  auto e = errors_of("w = 1.02\nc 0.08\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "Bad.txt:2");
  EXPECT_NE(e[0].message.find("no '='"), std::string::npos);

  e = errors_of("w = 1.02\n\nlam = abc\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "Bad.txt:3: lam");
  EXPECT_EQ(e[0].value, "abc");

  e = errors_of("w = 1+/--0.1\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].message.find("standard deviation"), std::string::npos);

  e = errors_of("w = 1\nw = 2\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].field, "Bad.txt:2: w");
  EXPECT_NE(e[0].message.find("twice"), std::string::npos);

  EXPECT_EQ(errors_of("2w = 1\n").size(), 1u);
  EXPECT_EQ(errors_of("w = \n").size(), 1u);
  EXPECT_EQ(errors_of("w = 1e400\n").size(), 1u);
  EXPECT_EQ(errors_of("w = nan\n").size(), 1u);
  EXPECT_EQ(errors_of("w = 1, \n").size(), 1u);
}

TEST(BpText, RequireSingle) {
  bikestab::FieldErrors errors;
  const TextFile f = parse_text_file("w = 1\nd = 1, 2\n", "R.txt");
  EXPECT_EQ(require_single(f, "w", errors)->value, 1.0);
  EXPECT_FALSE(require_single(f, "d", errors));
  EXPECT_FALSE(require_single(f, "c", errors));
  EXPECT_EQ(errors.size(), 2u);
}
