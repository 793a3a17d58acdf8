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

// Whether links are followed where a file is read: a file the user names on the command line is
// theirs to link; a file named by another file (an experiment's data file) or found inside a run
// directory is read only as itself, so that a shared experiment or run directory cannot make oops
// read, quote or write what a link points to (docs/reliability.md, "Threat model").
enum class Links { FOLLOW, REFUSE };

inline Error link_refused(const std::string& path) {
  return Error(path + ": is a symbolic link; oops does not follow links to data files or inside " +
               "run directories (copy the file there instead)");
}

// Throws link_refused for the first of base/rel's components below `base` that is a symbolic link
// (rel is relative; base itself, which the user named, may be one).
inline void refuse_links_below(const std::string& base, const std::string& rel) {
  std::string path = base.empty() ? "." : base;
  size_t a = 0;
  while (a <= rel.size()) {
    size_t b = rel.find('/', a);
    if (b == std::string::npos) b = rel.size();
    if (b > a) {
      path += "/" + rel.substr(a, b - a);
      struct stat st {};
      if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) throw link_refused(path);
    }
    a = b + 1;
  }
}

// base/rel, once refuse_links_below(base, rel) has found no link in it: the path of a run
// directory's file (experiment.toml, checkpoint.json, ...) as oops opens it.
inline std::string path_below(const std::string& base, const std::string& rel) {
  refuse_links_below(base, rel);
  return (base.empty() ? std::string(".") : base) + "/" + rel;
}

// Reads the file at `path` into *text. Returns false if it does not exist or cannot be opened
// (errno says why); throws Error naming the path if it is a directory, cannot be read, holds more
// than `cap` bytes, or is a symbolic link while `links` refuses them. Reads at most cap + 1 bytes
// whatever the file is.
inline bool read_file_capped(const std::string& path, size_t cap, std::string* text,
                             Links links = Links::FOLLOW) {
  const int fd =
      ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (links == Links::REFUSE ? O_NOFOLLOW : 0));
  if (fd < 0 && errno == ELOOP && links == Links::REFUSE) throw link_refused(path);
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
