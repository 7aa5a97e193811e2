#pragma once
// Whole-file reads and atomic writes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace photic {

// The whole file as bytes; InputError naming the file when it cannot be read.
std::string readFileBytes(const std::string& path);

// Writes go to a temporary file beside the target and become visible only on commit(),
// by rename, so a reader never sees a half-written file. Without commit() (an exception
// on the way) the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The temporary path to write to (for libraries that want a file name).
  const std::string& tempPath() const { return temp_; }
  const std::string& path() const { return path_; }
  // Write bytes to the temporary file (appending).
  void write(std::string_view bytes);
  void commit();

 private:
  std::string path_, temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// The extension of path with its dot, in lower case ("" when it has none).
std::string lowerExtension(const std::string& path);

// Convenience: write the whole of bytes to path atomically.
void writeFileAtomic(const std::string& path, std::string_view bytes);

}  // namespace photic
