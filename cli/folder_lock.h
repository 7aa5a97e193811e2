#pragma once
// One writer per output folder: `photic sweep` holds an flock(2) on DIR/.photic-sweep.lock
// while it writes there. The kernel drops the lock when the holder dies, even by SIGKILL,
// so a killed sweep never blocks its restart; the file then stays behind, harmless.
#include <string>

namespace photic::cli {

class FolderLock {
 public:
  // Takes the lock on folder (which must exist) and writes the holder into the file: "pid P
  // on host H since TIME". InputError naming the folder and the holder when another process
  // holds it, or when the lock file cannot be made.
  FolderLock(const std::string& folder, const std::string& host);
  // Removes the file, then releases the lock.
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static std::string fileName() { return ".photic-sweep.lock"; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace photic::cli
