// A video encoded by ffmpeg (the Debian package), fed raw RGB frames through a pipe.
#pragma once

#include <sys/types.h>

#include <string>

#include "render/image.hpp"

namespace oops::render {

class Video {
 public:
  // Starts ffmpeg writing `path` (.mp4: H.264, .gif: a palette made for the video) from frames of
  // width x height at `fps` frames a second. ffmpeg writes path + ".tmp"; finish() renames it into
  // place. Throws Error if the extension is neither, ffmpeg is not installed, or it cannot start.
  Video(const std::string& path, int width, int height, int fps);
  // Without finish() (an error on the way): stops ffmpeg and removes the temporary file.
  ~Video();
  Video(const Video&) = delete;
  Video& operator=(const Video&) = delete;

  // Throws Error if ffmpeg has stopped taking frames.
  void add(const Image& frame);
  // Ends the stream and waits for ffmpeg; throws Error with ffmpeg's last message if it failed.
  void finish();
  int frames() const { return frames_; }

  // The video formats by file name: "mp4", "gif", or "" for none.
  static std::string format_of(const std::string& path);
  // Throws the Error the constructor would for a bad name, a missing ffmpeg or an unwritable path.
  static void check(const std::string& path);

 private:
  void close_pipe();
  int wait_ffmpeg();                // exit status, or -1
  std::string ffmpeg_said() const;  // the last line of ffmpeg's stderr

  std::string path_, tmp_, log_;
  int width_, height_;
  int fd_ = -1;  // ffmpeg's stdin
  pid_t pid_ = -1;
  int frames_ = 0;
};

// Where `program` is found on PATH, or "" if nowhere.
std::string find_on_path(const std::string& program);

}  // namespace oops::render
