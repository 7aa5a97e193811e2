#pragma once
// Helpers shared by the tests: where the data lives, running the photic binary.
#include <functional>
#include <string>
#include <vector>

namespace photic::test {

// The shared data sets folder, or "" when missing. Under CI=true a missing folder fails
// the calling test; elsewhere the test is skipped with a loud message. Use through
// PHOTIC_REQUIRE_DATASETS().
std::string datasetsDir();
bool underCi();
std::string testDataDir();   // tests/data
std::string sourceDir();     // repository root
std::string photicBinary();  // the built photic executable
// s with every character but letters and digits made '_': a test name from a path.
std::string testName(std::string s);
// A fresh temporary folder for one test, removed when the test process exits (kept when a
// test failed, or with PHOTIC_KEEP_TEST_FILES set).
std::string tempDir(const std::string& name);
// Writes text to path (a scene, a table) and returns path.
std::string writeTextFile(const std::string& path, const std::string& text);

// The InputError message of f(), or "" (and a test failure) when f() does not throw one.
std::string errorOf(const std::function<void()>& f);

// The broken-file corpus: every tests/data/bad/<prefix>* file with a .expect beside it, and
// the line of text its error message must contain.
struct BadFile {
  std::string path, expected;
};
std::vector<BadFile> badCorpus(const std::string& prefix = "");
// Runs read(path) on each file of the corpus with that prefix and expects one InputError, on
// one line, naming the file and containing the expected text. Returns how many it checked.
int expectCorpusErrors(const std::string& prefix, const std::function<void(const std::string&)>& read);

struct RunResult {
  int exitCode;
  std::string out, err;
};
// Runs the photic binary with the given arguments (shell-quoted here).
RunResult runPhotic(const std::string& args);
// Runs a shell command line (e.g. mpirun ... photic ...), stdin from /dev/null.
RunResult runCommand(const std::string& commandLine);

}  // namespace photic::test

#define PHOTIC_REQUIRE_DATASETS(dirVar)                                                    \
  std::string dirVar = ::photic::test::datasetsDir();                                      \
  if (dirVar.empty()) {                                                                    \
    if (::photic::test::underCi()) FAIL() << "shared datasets folder missing under CI=true"; \
    GTEST_SKIP() << "SKIPPED: shared datasets folder not found (set PHOTIC_DATASETS_DIR)";  \
  }
