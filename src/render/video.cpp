#include "render/video.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/types.hpp"

namespace oops::render {

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string p = (dir.empty() ? std::string(".") : dir) + "/" + program;
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0)
      return p;
  }
  return "";
}

std::string Video::format_of(const std::string& path) {
  auto ends = [&](const char* ext) {
    const size_t n = std::strlen(ext);
    if (path.size() <= n) return false;
    for (size_t k = 0; k < n; ++k)
      if (std::tolower(static_cast<unsigned char>(path[path.size() - n + k])) != ext[k])
        return false;
    return true;
  };
  if (ends(".mp4")) return "mp4";
  if (ends(".gif")) return "gif";
  return "";
}

void Video::check(const std::string& path) {
  if (format_of(path).empty())
    throw Error(path + ": unknown video format (the name must end in .mp4 or .gif)");
  if (find_on_path("ffmpeg").empty())
    throw Error(
        path +
        ": cannot make the video: ffmpeg is not installed (Debian package ffmpeg) or not on PATH");
  check_writable(path);
}

Video::Video(const std::string& path, int width, int height, int fps)
    : path_(path), tmp_(path + ".tmp"), width_(width), height_(height) {
  check(path);
  const std::string format = format_of(path);
  const std::string ffmpeg = find_on_path("ffmpeg");
  // ffmpeg's messages go to a file beside the output, read if it fails
  log_ = path + ".ffmpeg-log";

  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {ffmpeg, "-nostdin", "-loglevel",         "error", "-y",
                                   "-f",   "rawvideo", "-pix_fmt",          "rgb24", "-s",
                                   size,   "-r",       std::to_string(fps), "-i",    "pipe:0"};
  if (format == "mp4") {
    // H.264 in yuv420p (what players expect) needs even sizes: pad by a pixel where odd
    for (const char* a :
         {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast", "-crf",
          "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"})
      args.push_back(a);
  } else {
    for (const char* a :
         {"-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse", "-f", "gif"})
      args.push_back(a);
  }
  // "file:" makes the name a file's whatever it looks like: "-version.gif" is no option to
  // ffmpeg, and "a:b.gif" no protocol
  args.push_back("file:" + tmp_);

  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0)
    throw Error(path + ": cannot start ffmpeg (" + std::strerror(errno) + ")");
  const int logfd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (logfd < 0) {
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    throw Error(log_ + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ == 0) {
    // the child: stdin from the pipe, stdout and stderr to the log
    ::dup2(pipefd[0], 0);
    ::dup2(logfd, 1);
    ::dup2(logfd, 2);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  const int fork_errno = errno;
  ::close(pipefd[0]);
  ::close(logfd);
  if (pid_ < 0) {
    ::close(pipefd[1]);
    std::remove(log_.c_str());
    throw Error(path + ": cannot start ffmpeg (" + std::string(std::strerror(fork_errno)) + ")");
  }
  fd_ = pipefd[1];
}

Video::~Video() {
  if (pid_ > 0) {
    close_pipe();
    ::kill(pid_, SIGTERM);
    wait_ffmpeg();
    std::remove(tmp_.c_str());
    std::remove(log_.c_str());
  }
}

void Video::close_pipe() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

int Video::wait_ffmpeg() {
  int status = 0;
  pid_t r;
  do r = ::waitpid(pid_, &status, 0);
  while (r < 0 && errno == EINTR);
  pid_ = -1;
  if (r < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Video::ffmpeg_said() const {
  std::ifstream in(log_);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "no message" : last;
}

void Video::add(const Image& frame) {
  if (frame.width != width_ || frame.height != height_)
    throw Error(path_ + ": a video frame of another size");
  if (fd_ < 0) throw Error(path_ + ": the video is finished");
  // a dead ffmpeg must give EPIPE, not kill this process
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, &old);
  const uint8_t* p = frame.rgb.data();
  size_t left = frame.rgb.size();
  int err = 0;
  while (left > 0) {
    const ssize_t k = ::write(fd_, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      err = errno;
      break;
    }
    p += k;
    left -= static_cast<size_t>(k);
  }
  sigaction(SIGPIPE, &old, nullptr);
  if (left > 0) {
    close_pipe();
    wait_ffmpeg();
    const std::string said = ffmpeg_said();
    std::remove(tmp_.c_str());
    std::remove(log_.c_str());
    throw Error(path_ + ": ffmpeg stopped taking frames (" + (err ? std::strerror(err) : "closed") +
                "): " + said);
  }
  ++frames_;
}

void Video::finish() {
  close_pipe();
  const int code = wait_ffmpeg();
  if (code != 0) {
    const std::string said = ffmpeg_said();
    std::remove(tmp_.c_str());
    std::remove(log_.c_str());
    throw Error(path_ + ": ffmpeg failed (exit " + std::to_string(code) + "): " + said);
  }
  std::remove(log_.c_str());
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp_.c_str());
    throw Error(path_ + ": cannot write (" + std::string(std::strerror(e)) + ")");
  }
}

}  // namespace oops::render
