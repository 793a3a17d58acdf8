#include "render/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <string>

#include "core/types.hpp"

namespace oops::render {

namespace {

std::string egl_error() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04x", eglGetError());
  return buf;
}

[[noreturn]] void fail(const std::string& what) {
  throw Error(
      "cannot make a headless OpenGL context: " + what +
      " (needs Mesa's EGL and drivers: Debian packages libegl1, libegl-mesa0, libgl1-mesa-dri)");
}

// The surfaceless display, initialised once per process and never terminated: eglTerminate
// unloads Mesa's driver, which leaves a few blocks of its memory unfreed (LeakSanitizer reports
// them without names, the library being gone), and loading it again costs time. EGL's own exit
// handler releases the display.
EGLDisplay surfaceless_display() {
  static EGLDisplay display = EGL_NO_DISPLAY;
  if (display != EGL_NO_DISPLAY) return display;
  // the surfaceless platform must be asked for by name: the default display wants X11 or Wayland
  // unless EGL_PLATFORM=surfaceless is set
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display) fail("EGL has no eglGetPlatformDisplayEXT");
  EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) fail("no surfaceless Mesa display (" + egl_error() + ")");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) fail("eglInitialize failed (" + egl_error() + ")");
  display = dpy;
  return display;
}

}  // namespace

GlContext::GlContext() {
  EGLDisplay dpy = surfaceless_display();
  display_ = dpy;
  const EGLint attributes[] = {EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,
                               EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, attributes, &config, 1, &n) || n < 1)
    fail("no EGL configuration with desktop OpenGL and 8-bit RGB (" + egl_error() + ")");
  if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(OpenGL) failed (" + egl_error() + ")");
  // MuJoCo 2.2's renderer uses the compatibility profile (fixed-function calls): no attributes
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT) fail("eglCreateContext failed (" + egl_error() + ")");
  // MuJoCo draws into its own framebuffer objects: the context needs no surface
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    const std::string why = egl_error();
    eglDestroyContext(dpy, ctx);
    fail("eglMakeCurrent without a surface failed (" + why + ")");
  }
  context_ = ctx;
}

GlContext::~GlContext() {
  EGLDisplay dpy = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, static_cast<EGLContext>(context_));
  eglReleaseThread();
}

}  // namespace oops::render
