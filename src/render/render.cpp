#include "render/render.hpp"

#include <algorithm>

namespace oops::render {

void check_outputs(const RenderOptions& opt) {
  if (!opt.png.empty()) check_writable(opt.png);
  if (!opt.video.empty()) Video::check(opt.video);
}

Image filmstrip(const std::vector<Image>& shots, int columns) {
  const int gap = 6;
  const int n = static_cast<int>(shots.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  const int w = shots[0].width, h = shots[0].height;
  Image out(gap + cols * (w + gap), gap + rows * (h + gap), 255);
  for (int k = 0; k < n; ++k)
    out.paste(shots[k], gap + (k % cols) * (w + gap), gap + (k / cols) * (h + gap));
  return out;
}

}  // namespace oops::render
