// Replays the committed corpus of one fuzz target (tests/fuzz/corpus/<target>/: its seeds and
// every input that once was a finding) through that target's own checks (fuzz/<target>.cpp),
// in the normal builds: gcc, Release and address + undefined sanitizers, one ctest test per
// input. A finding aborts the test with its message ("FINDING in ...", fuzz/fuzz_support.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::string> corpus_files() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(BIKESTAB_FUZZ_CORPUS))
    if (entry.is_regular_file()) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class Corpus : public testing::TestWithParam<std::string> {};

TEST_P(Corpus, PassesTheTargetsChecks) {
  std::ifstream in(std::filesystem::path(BIKESTAB_FUZZ_CORPUS) / GetParam(), std::ios::binary);
  ASSERT_TRUE(in) << GetParam();
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // -1 (not kept by libFuzzer) for inputs the front ends refuse before any reader; 0 otherwise.
  const int kept = LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  EXPECT_TRUE(kept == 0 || kept == -1);
}

std::string test_name(const testing::TestParamInfo<std::string>& param) {
  std::string name = param.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

// Tests named <target>/Corpus.PassesTheTargetsChecks/<file>, e.g. design/Corpus...(sevilla_z4_1e4_json).
#define BIKESTAB_INSTANTIATE(target) \
  INSTANTIATE_TEST_SUITE_P(target, Corpus, testing::ValuesIn(corpus_files()), test_name)
BIKESTAB_INSTANTIATE(BIKESTAB_FUZZ_TARGET);

TEST(CorpusFolder, HoldsSeeds) {
  EXPECT_GE(corpus_files().size(), 10u) << BIKESTAB_FUZZ_CORPUS;
}

}  // namespace
