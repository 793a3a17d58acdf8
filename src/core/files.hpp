// Reading a whole file with a size cap: every file oops reads (an experiment, a checkpoint, a
// summary, recorded signatures) goes through here, so no file, not even /dev/zero or a FIFO, can
// make oops read until it runs out of memory (docs/reliability.md, "Bounds").
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/types.hpp"

namespace oops {

// The caps: experiment files are written by hand, run files by oops (a 60-task Hanoi run's
// checkpoint is a few kB); both leave orders of magnitude of room.
constexpr size_t kMaxExperimentFileBytes = size_t{16} << 20;
constexpr size_t kMaxRunFileBytes = size_t{256} << 20;

// "16 MiB": a cap in words
inline std::string mebibytes_text(size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// Reads the file at `path` into *text. Returns false if it does not exist or cannot be opened
// (errno says why); throws Error naming the path if it is a directory, cannot be read, or holds
// more than `cap` bytes. Reads at most cap + 1 bytes whatever the file is.
inline bool read_file_capped(const std::string& path, size_t cap, std::string* text) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": is a directory, not a file");
  }
  text->clear();
  char buf[65536];
  for (;;) {
    const ssize_t k = ::read(fd, buf, sizeof buf);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw Error(path + ": cannot read (" + why + ")");
    }
    if (k == 0) break;
    if (text->size() + static_cast<size_t>(k) > cap) {
      ::close(fd);
      text->clear();
      throw Error(path + ": larger than " + mebibytes_text(cap) +
                  ", the most oops reads from such a file");
    }
    text->append(buf, static_cast<size_t>(k));
  }
  ::close(fd);
  return true;
}

}  // namespace oops
