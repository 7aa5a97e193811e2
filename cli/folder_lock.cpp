#include "cli/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <thread>

#include "core/error.h"

namespace photic::cli {

namespace {

// The first line of the lock file: its holder. The holder writes it just after it takes the
// lock, so a reader that comes in between finds the file empty and tries again.
std::string readHolder(int fd) {
  for (int attempt = 0; attempt < 40; ++attempt) {
    char buf[512];
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    if (n > 0) {
      std::string text(buf, size_t(n));
      return text.substr(0, text.find('\n'));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return "a process that has not written its pid yet";
}

}  // namespace

FolderLock::FolderLock(const std::string& folder, const std::string& host) : path_(folder + "/" + fileName()) {
  for (int attempt = 0;; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(folder + ": cannot create the lock file " + fileName() + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = err == EWOULDBLOCK ? readHolder(fd) : std::string();
      ::close(fd);
      if (err != EWOULDBLOCK) throw InputError(folder + ": cannot lock " + fileName() + ": " + std::strerror(err));
      throw InputError(folder + ": another photic sweep is writing this folder (" + holder +
                       "); wait for it to finish or use another -o");
    }
    // A holder that finished removed the file between our open and our flock: the lock is
    // then on a file no one else can find. Start again on the file the path names now.
    struct stat held {}, named {};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino) {
      fd_ = fd;
      break;
    }
    ::close(fd);
    if (attempt == 100) throw InputError(folder + ": cannot lock " + fileName() + ": it keeps being removed");
  }
  char since[32] = "";
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  if (localtime_r(&now, &local)) std::strftime(since, sizeof since, "%Y-%m-%d %H:%M:%S", &local);
  const std::string text = "pid " + std::to_string(::getpid()) + " on host " + host + " since " + since + "\n";
  // Written over the old text and then cut to length: a reader never sees an empty file
  // after this, and reads the first line only. A stale text left by a killed holder is
  // replaced; if this write fails the lock still holds, only its message is poorer.
  if (::pwrite(fd_, text.data(), text.size(), 0) == ssize_t(text.size())) (void)!::ftruncate(fd_, off_t(text.size()));
}

FolderLock::~FolderLock() {
  // Removed while still held, so that no one can lock this file after we let it go.
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace photic::cli
