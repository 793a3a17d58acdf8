// A headless OpenGL context for MuJoCo's renderer: EGL on Mesa's surfaceless platform, which needs
// no display, no window system and no GPU (Mesa renders in software where there is none).
// MuJoCo draws into its own offscreen framebuffer, so the context has no surface at all.
#pragma once

namespace oops::render {

class GlContext {
 public:
  // Makes a desktop OpenGL context current on this thread (the display is set up at the first
  // call and kept for the process). Throws Error saying which EGL step failed (e.g. no
  // surfaceless platform, no OpenGL driver). One context at a time per thread.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
};

}  // namespace oops::render
