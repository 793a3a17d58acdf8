// The snake's pictures (oops render): the robot drawn offscreen by MuJoCo's own renderer (mjv_*
// scene, mjr_* OpenGL); src/render/ has what any domain's drawing uses (OpenGL context, images,
// video).
#pragma once

#include <memory>
#include <string>

#include "domains/snake/world.hpp"
#include "render/image.hpp"

struct mjModel_;
struct mjData_;

namespace oops::snake {

// How a view draws: multisampling (4 in a picture; 0 is far cheaper in software rendering, for
// video frames) and the shadow map's size in pixels.
struct ViewQuality {
  int samples = 4;
  int shadow = 2048;
};

// Draws states of one robot model seen from the side, a little obliquely: the camera follows the
// robot, looking along +y (x to the right) from a distance that fits its size (16 m for the
// snakes), with a line on the ground every metre (every 5 m darker and labelled with its x) so that
// its progress shows, and a blue line where the measured point was after landing. Needs a current
// OpenGL context (GlContext); several views may share one.
class SnakeView {
 public:
  // `robot`'s model is read only (the view draws with a copy); width x height pixels. Throws
  // Error if MuJoCo cannot draw offscreen in the current context.
  SnakeView(const Robot& robot, int width, int height, ViewQuality q = {});
  ~SnakeView();
  SnakeView(const SnakeView&) = delete;
  SnakeView& operator=(const SnakeView&) = delete;

  // Marks where the measured point was after landing (x, y; a blue line on the ground).
  void set_start(const double* point);
  // Sets the state to draw: positions `qpos` (nq numbers).
  void set_state(const double* qpos);
  // Where the measured point of that state is (x, y, z in m).
  const double* point() const { return point_; }
  // The picture of that state; `left` is written at its top left, `right` at its top right and
  // `bottom` at its bottom left (any may be empty; '\n' breaks lines).
  render::Image picture(const std::string& left, const std::string& right,
                        const std::string& bottom = "");

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void add_decor();

  mjModel_* m_ = nullptr;  // the copy, with the view's visual settings
  mjData_* d_ = nullptr;
  struct Scene;  // mjvScene, mjvCamera, mjvOption, mjrContext
  std::unique_ptr<Scene> s_;
  int width_, height_;
  bool point_is_site_ = true;
  int point_id_ = -1;
  int root_body_ = 1;
  double distance_ = 16;  // of the camera from the robot's centre of mass
  double point_[3] = {0, 0, 0};
  double start_[2] = {0, 0};
  bool start_set_ = false;
};

}  // namespace oops::snake
