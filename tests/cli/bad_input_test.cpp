// The broken-file corpus: every tests/data/bad/NAME with a NAME.expect beside it must make
// `photic info NAME` exit with code 2 and print one line on stderr that names the file and
// contains the text of NAME.expect.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> corpus() {
  std::vector<std::string> names;
  for (const test::BadFile& f : test::badCorpus()) names.push_back(fs::path(f.path).filename().string());
  return names;
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, ClearOneLineErrorAndExitCode2) {
  fs::path file = fs::path(test::testDataDir()) / "bad" / GetParam();
  std::ifstream in(file.string() + ".expect");
  std::string expected;
  std::getline(in, expected);
  ASSERT_FALSE(expected.empty()) << file << ".expect is empty";
  test::RunResult r = test::runPhotic("info '" + file.string() + "'");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(file.filename().string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << "expected '" << expected << "' in: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

std::string caseName(const ::testing::TestParamInfo<std::string>& info) { return test::testName(info.param); }

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(corpus()), caseName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(BadInput);

TEST(BadInputCorpus, IsNotEmpty) { EXPECT_GE(corpus().size(), 10u); }

}  // namespace
}  // namespace photic
