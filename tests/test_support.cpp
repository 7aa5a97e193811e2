#include "test_support.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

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

std::string tempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("photic_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

RunResult runPhotic(const std::string& args) {
  static int counter = 0;
  std::string base = tempDir("run") + "/" + std::to_string(++counter);
  std::string cmd = photicBinary() + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

}  // namespace photic::test
