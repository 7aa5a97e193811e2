#include "core/file_io.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "core/error.h"

namespace photic {

std::string readFileBytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError::inFile(path, "is a directory, expected a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError::inFile(path, std::string("cannot open: ") + std::strerror(errno));
  std::string data;
  // Size the string once from the file size: growing it chunk by chunk re-allocates and
  // page-faults about twice the file size (130 ms instead of 70 ms for the 17 MB post.off).
  std::error_code sizeError;
  uintmax_t expected = std::filesystem::file_size(path, sizeError);
  if (!sizeError && expected > 0) {
    data.resize(static_cast<size_t>(expected));
    data.resize(std::fread(data.data(), 1, data.size(), f));
  }
  char buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) data.append(buffer, n);
  bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw InputError::inFile(path, "read error");
  return data;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  temp_ = path_ + ".tmp" + std::to_string(::getpid());
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_)
    throw InputError::inFile(path_, std::string("cannot write: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
  if (!file_) throw Error("AtomicFile: write after commit: " + path_);
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw InputError::inFile(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::commit() {
  if (file_) {
    bool bad = std::fflush(file_) != 0;
    bad |= std::fclose(file_) != 0;
    file_ = nullptr;
    if (bad) throw InputError::inFile(path_, "write failed (disk full?)");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0)
    throw InputError::inFile(path_, std::string("cannot rename into place: ") + std::strerror(errno));
  committed_ = true;
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void writeFileAtomic(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace photic
