// RGB images and PNG files (libpng).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace oops::render {

// 8-bit RGB, rows from the top, 3 bytes a pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;

  Image() = default;
  Image(int w, int h, uint8_t grey = 0)
      : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, grey) {}
  uint8_t* at(int x, int y) { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
  const uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
  // Copies `src` with its top left corner at (x, y) (clipped to this image).
  void paste(const Image& src, int x, int y);
};

// Writes `img` to `path` as a PNG: first to path + ".tmp", renamed into place once complete, so
// a failure leaves no partial file. Throws Error naming the file.
void write_png(const std::string& path, const Image& img);
// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws Error naming the file.
Image read_png(const std::string& path);

// Throws Error naming `path` unless a file can be created there (checked by creating and removing
// path + ".tmp"), so that a long rendering does not end in a failure to write.
void check_writable(const std::string& path);

}  // namespace oops::render
