// The robot's side of `oops render` (render::Drawable): a snapshot of the landed robot and one
// each time an ApplyForces comes to rest, labelled with the ApplyForces' address (ip) and what the
// goal measured (the snake: the nose's distance from where it was after landing); video frames at
// a fixed rate of simulated time.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "domains/snake/snake.hpp"
#include "domains/snake/view.hpp"

namespace oops {

namespace {

using render::Image;
using render::RenderOptions;
using render::Video;
using snake::SnakeView;
using snake::ViewQuality;

std::string metres(double m) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f m", m);
  return buf;
}

std::string address(Addr ip) { return ip > 0 ? std::to_string(ip) : "ds" + std::to_string(-ip); }

// Watches the run: the interpreter's steps (which instruction runs, when an ApplyForces has come
// to rest: a snapshot) and the world's physics steps (video frames). `shots` draws the snapshots,
// `frames` the video (either may be absent).
class SnakeRecorder final : public render::Recorder, public snake::StepWatcher {
 public:
  SnakeRecorder(const RenderOptions& opt, const Snake& domain)
      : opt_(opt), domain_(domain), label_(domain.config().parts.position + " ") {
    const snake::Robot& robot = domain.robot();
    if (!opt.png.empty()) shots_.emplace(robot, opt.width, opt.height);
    // video frames without multisampling, which costs most in software rendering
    if (!opt.video.empty()) frames_.emplace(robot, opt.width, opt.height, ViewQuality{0, 1024});
  }

  void film(Video* video) override { video_ = video; }

  // the task tape before the run: watch its world, take the first snapshot and frame
  void prepare(Tape& tp) override {
    world_ = dynamic_cast<snake::World*>(tp.world.get());
    if (!world_) throw Error("render: the task has no snake world");
    world_->watch(this);
    landed_ = world_->landed_position();
    for (std::optional<SnakeView>* v : {&shots_, &frames_})
      if (*v) (*v)->set_start(landed_.data());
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

  std::vector<Image>& snapshots() override { return kept_; }
  size_t taken() const override { return taken_; }
  double simulated() const override { return simulated_; }

 private:
  // an ApplyForces has completed since the last look: picture its result
  void after_applyforces(const Tape& tp) {
    const Value count = tp.get(tp.dom0() + Snake::COUNT);
    if (count == count_) return;
    count_ = count;
    // the walk as the search saw it (the REACHED cell, floored to um)
    snapshot("ip " + address(force_ip_),
             static_cast<double>(tp.get(tp.dom0() + Snake::REACHED)) / 1e6);
  }

  void snapshot(const std::string& what, double walked) {
    ++taken_;
    if (!shots_) return;
    const mjData* d = world_->data();
    std::string left = std::to_string(taken_) + "  " + what, right = label_ + metres(walked);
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
    // the goal's measure of this frame (the height goal: the point's height now)
    const double* p = frames_->point();
    const SnakeConfig& c = domain_.config();
    const double walked = c.goal == Goal::WALK ? std::hypot(p[0] - landed_[0], p[1] - landed_[1])
                          : c.goal == Goal::ALONG
                              ? (p[0] - landed_[0]) * c.axis[0] + (p[1] - landed_[1]) * c.axis[1] +
                                    (p[2] - landed_[2]) * c.axis[2]
                              : p[2] - landed_[2];
    char time[64];
    std::snprintf(time, sizeof time, "t %.2f s%s", d->time - t0_, final ? ", at rest" : "");
    video_->add(frames_->picture(force_ip_ ? "ip " + address(force_ip_) : "start",
                                 label_ + metres(walked), time));
    if (!final) {
      const double dt = opt_.speed / opt_.fps;
      while (next_frame_ <= d->time + 1e-9) next_frame_ += dt;
    }
  }

  const RenderOptions& opt_;
  const Snake& domain_;
  const std::string label_;  // "nose ": the measured point's name
  std::optional<SnakeView> shots_, frames_;
  Video* video_ = nullptr;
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

}  // namespace

void Snake::prepare_drawing() const { robot(); }

std::unique_ptr<render::Recorder> Snake::recorder(const render::RenderOptions& opt) const {
  return std::make_unique<SnakeRecorder>(opt, *this);
}

std::string Snake::drawn_text(const nlohmann::json& results) const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%lld ApplyForces, %s %.3f m",
                static_cast<long long>(results.value("applyforces", int64_t{0})), verb(),
                results.value("reached_m", 0.0));
  return buf;
}

std::string Snake::required_text(const nlohmann::json& results) const {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f m", results.value("required_m", 0.0));
  return buf;
}

bool Snake::replays(const nlohmann::json& results, const nlohmann::json& record) const {
  return results.value("reached_m", -1.0) == record.value("reached_m", -2.0) &&
         results.value("applyforces", -1) == record.value("applyforces", -2);
}

std::string Snake::recorded_text(const nlohmann::json& record) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s %.6f m", verb(), record.value("reached_m", 0.0));
  return buf;
}

}  // namespace oops
