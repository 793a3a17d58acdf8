#include "render/render.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "domains/snake/snake.hpp"
#include "render/gl_context.hpp"
#include "render/snake_view.hpp"
#include "render/video.hpp"

namespace oops::render {

namespace {

std::string metres(double m) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f m", m);
  return buf;
}

std::string address(Addr ip) { return ip > 0 ? std::to_string(ip) : "ds" + std::to_string(-ip); }

// Watches the run: the interpreter's steps (which instruction runs, when an ApplyForces has come
// to rest: a snapshot) and the world's physics steps (video frames). `shots` draws the snapshots,
// `frames` the video (either may be null).
class Recorder final : public TraceSink, public snake::StepWatcher {
 public:
  Recorder(const RenderOptions& opt, SnakeView* shots, SnakeView* frames, Video* video)
      : opt_(opt), shots_(shots), frames_(frames), video_(video) {}

  // the task tape before the run: watch its world, take the first snapshot and frame
  void prepare(Tape& tp) {
    world_ = dynamic_cast<snake::World*>(tp.world.get());
    if (!world_) throw Error("render: the task has no snake world");
    world_->watch(this);
    landed_ = world_->landed_nose();
    for (SnakeView* v : {shots_, frames_})
      if (v) v->set_start(landed_.data());
    const mjData* d = world_->data();
    t0_ = next_frame_ = d->time;
    snapshot("start", 0);
    frame(d, false);
  }

  void step(const Model& m, const Tape& tp, Addr ip, Token z) override {
    after_applyforces(tp);
    if (m.lang.info(z).op == Op::DOMAIN && m.lang.info(z).name == "ApplyForces") force_ip_ = ip;
  }
  void finish(const Model& /*m*/, const Tape& tp) override {
    after_applyforces(tp);
    // beyond the limit the filmstrip's last place shows the last snapshot, drawn only now
    if (!pending_.qpos.empty()) {
      shots_->set_state(pending_.qpos.data());
      kept_.back() = shots_->picture(pending_.left, pending_.right);
      pending_.qpos.clear();
    }
    // the video ends on the final state, held for half a second
    if (video_) {
      const int hold = std::max(1, opt_.fps / 2);
      for (int k = 0; k < hold; ++k) frame(world_->data(), true);
    }
    // the world ends with the task's tape, after the run
    simulated_ = world_->data()->time - t0_;
    world_->watch(nullptr);
    world_ = nullptr;
  }

  void stepped(const mjModel* /*m*/, const mjData* d) override {
    if (video_ && d->time + 1e-9 >= next_frame_) frame(d, false);
  }

  std::vector<Image>& snapshots() { return kept_; }
  size_t taken() const { return taken_; }
  double simulated() const { return simulated_; }  // seconds of motion (known after the run)

 private:
  // an ApplyForces has completed since the last look: picture its result
  void after_applyforces(const Tape& tp) {
    const Value count = tp.get(tp.dom0() + Snake::COUNT);
    if (count == count_) return;
    count_ = count;
    // the walk as the search saw it (the WALK cell, floored to um)
    snapshot("ip " + address(force_ip_),
             static_cast<double>(tp.get(tp.dom0() + Snake::WALK)) / 1e6);
  }

  void snapshot(const std::string& what, double walked) {
    ++taken_;
    if (!shots_) return;
    const mjData* d = world_->data();
    std::string left = std::to_string(taken_) + "  " + what, right = "nose " + metres(walked);
    if (kept_.size() < opt_.max_snapshots) {
      shots_->set_state(d->qpos);
      kept_.push_back(shots_->picture(left, right));
    } else {
      // beyond the limit only the newest one is kept, to be drawn in the last place at the end
      pending_.qpos.assign(d->qpos, d->qpos + world_->robot().model()->nq);
      pending_.left = std::move(left);
      pending_.right = std::move(right);
    }
  }

  void frame(const mjData* d, bool final) {
    if (!video_) return;
    frames_->set_state(d->qpos);
    const double* p = frames_->nose();
    const double walked = std::hypot(p[0] - landed_[0], p[1] - landed_[1]);
    char time[64];
    std::snprintf(time, sizeof time, "t %.2f s%s", d->time - t0_, final ? ", at rest" : "");
    video_->add(frames_->picture(force_ip_ ? "ip " + address(force_ip_) : "start",
                                 "nose " + metres(walked), time));
    if (!final) {
      const double dt = opt_.speed / opt_.fps;
      while (next_frame_ <= d->time + 1e-9) next_frame_ += dt;
    }
  }

  const RenderOptions& opt_;
  SnakeView* shots_;
  SnakeView* frames_;
  Video* video_;
  snake::World* world_ = nullptr;
  snake::Vec3 landed_{};
  double t0_ = 0, next_frame_ = 0, simulated_ = 0;
  Value count_ = 0;
  Addr force_ip_ = 0;
  size_t taken_ = 0;
  std::vector<Image> kept_;
  struct {
    std::vector<double> qpos;
    std::string left, right;
  } pending_;
};

// The snapshots tiled in rows of `columns`, with a gap between them.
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

}  // namespace

void check_outputs(const RenderOptions& opt) {
  if (!opt.png.empty()) check_writable(opt.png);
  if (!opt.video.empty()) Video::check(opt.video);
}

RenderResult render_snake(const Experiment& x, const ProgramSetup& s, size_t family, int64_t n,
                          Time max_time, const RenderOptions& opt) {
  const TaskFamily& f = x.families.at(family);
  const Snake* snake = dynamic_cast<const Snake*>(f.domain);
  if (!snake)
    throw Error("render: the task is a " + f.domain->name() + " task; only the snake can be drawn");
  f.domain->check_instance(n);
  if (opt.png.empty() && opt.video.empty()) throw Error("render: no output asked for");
  if (opt.columns < 1 || opt.max_snapshots < 2 || opt.fps < 1 || opt.fps > 240 || !(opt.speed > 0))
    throw Error("render: bad options (columns >= 1, snapshots >= 2, fps 1..240, speed > 0)");
  check_outputs(opt);

  // the robot first (its loading installs MuJoCo's error handlers), then OpenGL, the views and
  // the video; video frames without multisampling, which costs most in software rendering
  const snake::Robot& robot = snake->robot();
  GlContext gl;
  std::optional<SnakeView> shots, frames;
  if (!opt.png.empty()) shots.emplace(robot.model(), opt.width, opt.height);
  std::optional<Video> video;
  if (!opt.video.empty()) {
    frames.emplace(robot.model(), opt.width, opt.height, ViewQuality{0, 1024});
    video.emplace(opt.video, opt.width, opt.height, opt.fps);
  }

  Recorder rec(opt, shots ? &*shots : nullptr, frames ? &*frames : nullptr,
               video ? &*video : nullptr);
  RenderResult r;
  r.outcome = execute(x, s, family, n, max_time, &rec, [&](Tape& tp) { rec.prepare(tp); });
  r.snapshots = rec.taken();
  r.shown = rec.snapshots().size();
  r.simulated_s = rec.simulated();
  if (!opt.png.empty()) write_png(opt.png, filmstrip(rec.snapshots(), opt.columns));
  if (video) {
    r.video_frames = video->frames();
    video->finish();
  }
  return r;
}

}  // namespace oops::render
