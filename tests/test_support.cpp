#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "core/error.h"

namespace photic::test {

bool underCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

std::string datasetsDir() {
  const char* env = std::getenv("PHOTIC_DATASETS_DIR");
  std::string dir = env && *env ? env : PHOTIC_DATASETS_DIR;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::path(dir) / "README.md", ec)) return dir;
  return "";
}

std::string testDataDir() { return PHOTIC_TEST_DATA_DIR; }
std::string sourceDir() { return PHOTIC_SOURCE_DIR; }
std::string photicBinary() { return PHOTIC_BINARY; }

std::string testName(std::string s) {
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

namespace {
// The folders tempDir() made in this process: removed when it exits, unless a test failed
// (then they are kept for a look, and named) or PHOTIC_KEEP_TEST_FILES is set. Only by the
// process that made them (not by a forked child that exits).
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  const pid_t owner = ::getpid();
  ~TempDirs() {
    if (::getpid() != owner) return;
    const char* keep = std::getenv("PHOTIC_KEEP_TEST_FILES");
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const auto& dir : dirs) {
      if (failed || (keep && *keep)) {
        std::fprintf(stderr, "[ files ] kept %s\n", dir.string().c_str());
      } else {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      }
    }
  }
};
TempDirs& tempDirs() {
  static TempDirs dirs;
  return dirs;
}
}  // namespace

std::string tempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("photic_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TempDirs& made = tempDirs();
  if (std::find(made.dirs.begin(), made.dirs.end(), dir) == made.dirs.end()) made.dirs.push_back(dir);
  return dir.string();
}

std::string writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

std::vector<BadFile> badCorpus(const std::string& prefix) {
  namespace fs = std::filesystem;
  std::vector<BadFile> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(testDataDir()) / "bad", ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".expect" || name.rfind(prefix, 0) != 0) continue;
    std::ifstream in(entry.path());
    BadFile f;
    std::getline(in, f.expected);
    while (!f.expected.empty() && f.expected.back() == '\r') f.expected.pop_back();
    f.path = (entry.path().parent_path() / entry.path().stem()).string();
    files.push_back(std::move(f));
  }
  std::sort(files.begin(), files.end(), [](const BadFile& a, const BadFile& b) { return a.path < b.path; });
  return files;
}

int expectCorpusErrors(const std::string& prefix, const std::function<void(const std::string&)>& read) {
  int checked = 0;
  for (const BadFile& f : badCorpus(prefix)) {
    EXPECT_FALSE(f.expected.empty()) << f.path << ".expect is empty";
    const std::string msg = errorOf([&] { read(f.path); });
    EXPECT_NE(msg.find(f.path), std::string::npos) << msg;
    EXPECT_NE(msg.find(f.expected), std::string::npos) << "'" << msg << "' lacks '" << f.expected << "'";
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    ++checked;
  }
  return checked;
}

RunResult runPhotic(const std::string& args) { return runCommand(photicBinary() + " " + args); }

RunResult runCommand(const std::string& commandLine) {
  static int counter = 0;
  std::string base = tempDir("run") + "/" + std::to_string(++counter);
  std::string cmd = commandLine + " >" + base + ".out 2>" + base + ".err </dev/null";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

}  // namespace photic::test
