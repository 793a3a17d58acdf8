#include "domains/snake/view.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/types.hpp"

namespace oops::snake {

struct SnakeView::Scene {
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
};

namespace {

constexpr int kExtraGeoms = 200;  // room in the scene for the ground lines, labels and backdrop

void add_box(mjvScene* scn, const double pos[3], const double size[3], const float rgba[4],
             const char* label = nullptr) {
  if (scn->ngeom >= scn->maxgeom) return;
  mjvGeom* g = scn->geoms + scn->ngeom++;
  const mjtNum mat[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  mjv_initGeom(g, mjGEOM_BOX, size, pos, mat, rgba);
  g->category = mjCAT_DECOR;
  if (label) std::snprintf(g->label, sizeof g->label, "%s", label);
}

}  // namespace

SnakeView::SnakeView(const Robot& robot, int width, int height, ViewQuality q)
    : width_(width), height_(height) {
  const mjModel* model = robot.model();
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("picture size " + std::to_string(width) + "x" + std::to_string(height) +
                " is not in 16..8192");
  s_ = std::make_unique<Scene>();
  mjv_defaultScene(&s_->scn);
  mjv_defaultCamera(&s_->cam);
  mjv_defaultOption(&s_->opt);
  mjr_defaultContext(&s_->con);
  m_ = mj_copyModel(nullptr, model);
  d_ = m_ ? mj_makeData(m_) : nullptr;
  try {
    if (!m_ || !d_) throw Error("cannot copy the MuJoCo model for drawing");
    point_is_site_ = robot.position_is_site();
    point_id_ = robot.position_id();
    root_body_ = robot.root_body();
    // the robot's size: the radius around its centre of mass that holds its geoms' bounding
    // spheres, in the initial pose; the camera stands 4 radii away, at most 16 m (the snakes)
    mj_forward(m_, d_);
    const mjtNum* com = d_->subtree_com + 3 * root_body_;
    double radius = 0.1;
    for (int g = 0; g < m_->ngeom; ++g) {
      int b = m_->geom_bodyid[g];
      while (b != 0 && b != root_body_) b = m_->body_parentid[b];
      if (b != root_body_) continue;
      const mjtNum* p = d_->geom_xpos + 3 * g;
      radius = std::max(
          radius, std::hypot(p[0] - com[0], p[1] - com[1], p[2] - com[2]) + m_->geom_rbound[g]);
    }
    distance_ = std::min(16.0, 4 * radius);
    // the view's look (visual settings only; the physics is not used here): an offscreen buffer
    // of the picture's size, a brighter headlight, a darker floor than the model's, clipping far
    // enough for the ground ahead and behind
    m_->vis.global.offwidth = width;
    m_->vis.global.offheight = height;
    m_->vis.quality.offsamples = q.samples;
    m_->vis.quality.shadowsize = q.shadow;
    for (int k = 0; k < 3; ++k) {
      m_->vis.headlight.ambient[k] = 0.35f;
      m_->vis.headlight.diffuse[k] = 0.55f;
    }
    m_->vis.map.zfar = 60;
    for (int g = 0; g < m_->ngeom; ++g)
      if (m_->geom_type[g] == mjGEOM_PLANE) {
        const float floor[4] = {0.66f, 0.67f, 0.64f, 1};
        std::memcpy(m_->geom_rgba + 4 * g, floor, sizeof floor);
      }
    mjv_makeScene(m_, &s_->scn, m_->ngeom + kExtraGeoms);
    mjr_makeContext(m_, &s_->con,
                    width >= 900   ? mjFONTSCALE_200
                    : width >= 320 ? mjFONTSCALE_150
                                   : mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &s_->con);
    if (s_->con.currentBuffer != mjFB_OFFSCREEN)
      throw Error("MuJoCo cannot draw offscreen with this OpenGL");
    s_->cam.type = mjCAMERA_FREE;
    s_->cam.azimuth = 75;  // along +y, 15 degrees oblique: x to the right, z up
    s_->cam.elevation = -18;
    s_->cam.distance = distance_;
  } catch (...) {
    mjr_freeContext(&s_->con);
    mjv_freeScene(&s_->scn);
    if (d_) mj_deleteData(d_);
    if (m_) mj_deleteModel(m_);
    throw;
  }
}

SnakeView::~SnakeView() {
  mjr_freeContext(&s_->con);
  mjv_freeScene(&s_->scn);
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

void SnakeView::set_start(const double* point) {
  start_[0] = point[0];
  start_[1] = point[1];
  start_set_ = true;
}

// a line across the path every metre near the snake, darker and labelled every 5 m; the start
// line; a backdrop for the sky
void SnakeView::add_decor() {
  mjvScene* scn = &s_->scn;
  const double cx = s_->cam.lookat[0], cy = s_->cam.lookat[1];
  const float minor[4] = {0.5f, 0.5f, 0.5f, 1}, major[4] = {0.25f, 0.25f, 0.25f, 1};
  for (int x = static_cast<int>(std::floor(cx)) - 30; x <= static_cast<int>(std::ceil(cx)) + 30;
       ++x) {
    const bool five = x % 5 == 0;
    const double pos[3] = {static_cast<double>(x), cy, 0.002};
    const double size[3] = {five ? 0.06 : 0.03, five ? 3 : 1.5, 0.002};
    add_box(scn, pos, size, five ? major : minor);
    if (five) {
      // the label at the line's near end, on a dot
      char label[32];
      std::snprintf(label, sizeof label, "%d m", x);
      const double at[3] = {static_cast<double>(x), cy - 3.4, 0.01}, dot[3] = {0.06, 0.06, 0.005};
      add_box(scn, at, dot, major, label);
    }
  }
  if (start_set_) {
    const float blue[4] = {0.2f, 0.35f, 0.85f, 1};
    const double pos[3] = {start_[0], start_[1], 0.003}, size[3] = {0.05, 2.5, 0.003};
    add_box(scn, pos, size, blue);
  }
  const float sky[4] = {0.78f, 0.86f, 0.95f, 1};
  const double pos[3] = {cx, cy + 45, 0}, size[3] = {200, 0.1, 60};
  add_box(scn, pos, size, sky);
}

void SnakeView::set_state(const double* qpos) {
  std::memcpy(d_->qpos, qpos, sizeof(mjtNum) * m_->nq);
  mj_forward(m_, d_);
  std::memcpy(point_, (point_is_site_ ? d_->site_xpos : d_->xpos) + 3 * point_id_, sizeof point_);
}

render::Image SnakeView::picture(const std::string& left, const std::string& right,
                                 const std::string& bottom) {
  // follow the robot: look at its centre of mass (its root body's subtree), at least 1 m up (a
  // quarter of the camera's distance for a small robot)
  const mjtNum* com = d_->subtree_com + 3 * root_body_;
  s_->cam.lookat[0] = com[0];
  s_->cam.lookat[1] = com[1];
  s_->cam.lookat[2] = std::max(std::min(1.0, distance_ / 4), com[2]);
  mjv_updateScene(m_, d_, &s_->opt, nullptr, &s_->cam, mjCAT_ALL, &s_->scn);
  add_decor();
  // views may share the OpenGL context: draw into this one's buffer
  mjr_setBuffer(mjFB_OFFSCREEN, &s_->con);
  const mjrRect vp = {0, 0, width_, height_};
  mjr_render(vp, &s_->scn, &s_->con);
  if (!left.empty())
    mjr_overlay(mjFONT_SHADOW, mjGRID_TOPLEFT, vp, left.c_str(), nullptr, &s_->con);
  if (!right.empty())
    mjr_overlay(mjFONT_SHADOW, mjGRID_TOPRIGHT, vp, right.c_str(), nullptr, &s_->con);
  if (!bottom.empty())
    mjr_overlay(mjFONT_SHADOW, mjGRID_BOTTOMLEFT, vp, bottom.c_str(), nullptr, &s_->con);
  render::Image img(width_, height_);
  std::vector<uint8_t> rows(img.rgb.size());
  mjr_readPixels(rows.data(), nullptr, vp, &s_->con);
  // OpenGL's rows go from the bottom
  const size_t stride = static_cast<size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y)
    std::memcpy(img.rgb.data() + y * stride,
                rows.data() + static_cast<size_t>(height_ - 1 - y) * stride, stride);
  return img;
}

}  // namespace oops::snake
