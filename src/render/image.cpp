#include "render/image.hpp"

#include <png.h>
#include <sys/stat.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "core/types.hpp"

namespace oops::render {

void Image::paste(const Image& src, int x, int y) {
  for (int r = 0; r < src.height; ++r) {
    const int ty = y + r;
    if (ty < 0 || ty >= height) continue;
    for (int c = 0; c < src.width; ++c) {
      const int tx = x + c;
      if (tx < 0 || tx >= width) continue;
      std::memcpy(at(tx, ty), src.at(c, r), 3);
    }
  }
}

namespace {

// libpng reports errors by longjmp: these functions keep only trivially destructible locals
// between setjmp and the calls that may jump. They return an error text, or nullptr.
struct PngMessage {
  char text[200] = "";
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* m = static_cast<PngMessage*>(png_get_error_ptr(png));
  std::snprintf(m->text, sizeof m->text, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

const char* encode(std::FILE* f, const Image* img, PngMessage* msg) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, msg, on_png_error, on_png_warning);
  if (!png) return "cannot allocate a PNG writer";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return "cannot allocate a PNG writer";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return msg->text;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img->width),
               static_cast<png_uint_32>(img->height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < img->height; ++y) png_write_row(png, img->at(0, y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return nullptr;
}

// Reading in two parts: the header (size and format), then, once the caller has made the image
// (outside any jump region), the rows into it.
const char* decode_header(std::FILE* f, png_structp* png, png_infop* info, PngMessage* msg,
                          png_uint_32* w, png_uint_32* h) {
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f) != 8 || png_sig_cmp(sig, 0, 8) != 0) return "not a PNG file";
  *png = png_create_read_struct(PNG_LIBPNG_VER_STRING, msg, on_png_error, on_png_warning);
  if (!*png) return "cannot allocate a PNG reader";
  *info = png_create_info_struct(*png);
  if (!*info) return "cannot allocate a PNG reader";
  if (setjmp(png_jmpbuf(*png))) return msg->text;
  png_init_io(*png, f);
  png_set_sig_bytes(*png, 8);
  png_read_info(*png, *info);
  int depth = 0, color = 0;
  png_get_IHDR(*png, *info, w, h, &depth, &color, nullptr, nullptr, nullptr);
  if (depth != 8 || (color != PNG_COLOR_TYPE_RGB && color != PNG_COLOR_TYPE_RGB_ALPHA))
    return "not an 8-bit RGB or RGBA PNG";
  if (color == PNG_COLOR_TYPE_RGB_ALPHA) png_set_strip_alpha(*png);
  png_read_update_info(*png, *info);
  return nullptr;
}

const char* decode_rows(png_structp png, png_bytep* rows, PngMessage* msg) {
  if (setjmp(png_jmpbuf(png))) return msg->text;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return nullptr;
}

std::string why(int err) { return std::strerror(err); }

}  // namespace

void check_writable(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw Error(path + ": cannot write (it is a directory)");
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path + ": cannot write (" + why(errno) + ")");
  std::fclose(f);
  std::remove(tmp.c_str());
}

void write_png(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0) throw Error(path + ": cannot write an empty image");
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path + ": cannot write (" + why(errno) + ")");
  PngMessage msg;
  const char* err = encode(f, &img, &msg);
  const bool closed = std::fclose(f) == 0;
  if (err || !closed) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write the PNG (" + (err ? std::string(err) : why(errno)) + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw Error(path + ": cannot write (" + why(e) + ")");
  }
}

Image read_png(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path + ": cannot read (" + why(errno) + ")");
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngMessage msg;
  png_uint_32 w = 0, h = 0;
  const char* err = decode_header(f, &png, &info, &msg, &w, &h);
  Image img;
  if (!err) {
    if (w == 0 || h == 0 || w > 1u << 15 || h > 1u << 15) {
      err = "image size out of range";
    } else {
      img = Image(static_cast<int>(w), static_cast<int>(h));
      std::vector<png_bytep> rows(h);
      for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.at(0, static_cast<int>(y));
      err = decode_rows(png, rows.data(), &msg);
    }
  }
  std::string text = err ? err : "";
  if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  std::fclose(f);
  if (!text.empty()) throw Error(path + ": cannot read the PNG (" + text + ")");
  return img;
}

}  // namespace oops::render
