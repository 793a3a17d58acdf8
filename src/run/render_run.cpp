#include "run/render_run.hpp"

#include <optional>

#include "domains/registry.hpp"
#include "render/gl_context.hpp"

namespace oops::render {

namespace {

// "the snake", "the snake or the X": the registered domains that can be drawn
std::string drawable_names() {
  std::string names;
  for (const Domain* d : domains())
    if (dynamic_cast<const Drawable*>(d))
      names += (names.empty() ? "the " : " or the ") + d->name();
  return names.empty() ? "no domain" : names;
}

}  // namespace

RenderResult render_run(const Experiment& x, const ProgramSetup& s, size_t family, int64_t n,
                        Time max_time, const RenderOptions& opt) {
  const TaskFamily& f = x.families.at(family);
  const Drawable* drawable = dynamic_cast<const Drawable*>(f.domain);
  if (!drawable)
    throw Error("render: the task is a " + f.domain->name() + " task; only " + drawable_names() +
                " can be drawn");
  f.domain->check_instance(n);
  if (opt.png.empty() && opt.video.empty()) throw Error("render: no output asked for");
  if (opt.columns < 1 || opt.max_snapshots < 2 || opt.fps < 1 || opt.fps > 240 || !(opt.speed > 0))
    throw Error("render: bad options (columns >= 1, snapshots >= 2, fps 1..240, speed > 0)");
  check_outputs(opt);

  // the domain first (the snake's robot: its loading installs MuJoCo's error handlers), then
  // OpenGL, the domain's views and the video
  drawable->prepare_drawing();
  GlContext gl;
  std::unique_ptr<Recorder> rec = drawable->recorder(opt);
  std::optional<Video> video;
  if (!opt.video.empty()) {
    video.emplace(opt.video, opt.width, opt.height, opt.fps);
    rec->film(&*video);
  }

  RenderResult r;
  r.outcome = execute(x, s, family, n, max_time, rec.get(), [&](Tape& tp) { rec->prepare(tp); });
  r.snapshots = rec->taken();
  r.shown = rec->snapshots().size();
  r.simulated_s = rec->simulated();
  if (!opt.png.empty()) write_png(opt.png, filmstrip(rec->snapshots(), opt.columns));
  if (video) {
    r.video_frames = video->frames();
    video->finish();
  }
  return r;
}

}  // namespace oops::render
