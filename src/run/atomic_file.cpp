#include "run/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "core/types.hpp"

namespace oops {

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw Error(tmp + ": cannot write");
  size_t done = 0;
  while (done < text.size()) {
    ssize_t k = ::write(fd, text.data() + done, text.size() - done);
    if (k <= 0) {
      ::close(fd);
      throw Error(tmp + ": write failed");
    }
    done += static_cast<size_t>(k);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw Error(tmp + ": write failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(path + ": cannot replace");
}

}  // namespace oops
