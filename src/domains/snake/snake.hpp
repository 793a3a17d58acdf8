// The robot domain (docs/semantics.md, "The snake"; docs/domains.md, "Your own robot"): a MuJoCo
// robot driven by hinge and slide actuators that must get ever farther. Its default configuration
// is the snake of the paper, which must walk ever farther.
//
// Task n's instance is the distance it must reach, in mm: by default the horizontal distance of
// the nose tip from where it was after landing (the `goal` option: also a signed distance along an
// axis, or the height reached). The sequence is adaptive: the next task requires
// growth * (margin + d_best), 2 * (1 m + d_best) by default, d_best being what the solution just
// found reached; it ends once a solution has reached stop_m (100 m). Its instructions are
// ApplyForces and the vector instructions of the robot's width (mulv, addv, subv, negv, pushonev);
// the paper's 2-D mul2, add2, sub2, neg2, pushone2 and the constants are core primitives
// (src/lang/instructions.def).
#pragma once

#include <memory>
#include <mutex>

#include "domains/snake/world.hpp"
#include "machine/domain.hpp"
#include "render/render.hpp"

namespace oops {

// What an ApplyForces that came to rest measures, from the point's position p and where it was
// after landing, o (in m).
enum class Goal : uint8_t {
  WALK,    // |(p - o) in x, y|: the horizontal distance (the snake)
  ALONG,   // (p - o) . axis: the signed distance along a unit axis
  HEIGHT,  // the highest z of the point during the ApplyForces, minus o's z
};

// What the [[tasks]] options of the robot choose (defaults in brackets: the snake).
struct SnakeConfig {
  std::string model = "snake3";  // MJCF file: a name in models/ or a path [snake3]
  snake::RobotParts parts;       // the measured point [site nose], the tumble body
  Goal goal = Goal::WALK;
  snake::Vec3 axis{1, 0, 0};  // of Goal::ALONG, unit length
  double growth = 2;          // the next task requires growth * (margin_m + d_best) [2]
  double margin_m = 1;        // [1]
  // ApplyForces costs 1 + ceil(steps * k / V) units (docs/semantics.md, "The snake"): a physics
  // step of 5 ms counts as k interpreter steps, and the search acts as if the simulation ran V
  // times faster than that.
  int64_t k = 100;
  int64_t V = 10000;
  double stop_m = 100;                // no further task once a solution walked this far [100]
  snake::Physics physics;             // rest criterion, step cap, tumbling rule and angle
  std::vector<snake::MjcfEdit> mjcf;  // attributes of the model's MJCF set before it loads
  // entries of the transposition cache of ApplyForces simulations (0: no cache), about 700 bytes
  // each; it changes wall time only, never a result. OOPS_PHYSICS_CACHE in the environment
  // overrides it (0 turns the cache off).
  int64_t memo = 400000;
};

// Its runs can be drawn (render::Drawable: src/domains/snake/drawing.cpp, view.hpp).
class Snake final : public Domain, public render::Drawable {
 public:
  // domain cells
  static constexpr int64_t STAMP = 0;     // stands for the world in the undo log
  static constexpr int64_t REACHED = 1;   // the goal's measure after the last ApplyForces, in um
                                          // (floor): the walk of the snake
  static constexpr int64_t COUNT = 2;     // ApplyForces simulated on this tape
  static constexpr int64_t POSITION = 3;  // the point's x, y, z in um (rounded): cells 3, 4, 5
  static constexpr int64_t CELLS = 6;

  // The registered domains, default configuration: "snake", and "robot", the same under the name
  // an experiment with its own robot reads better with.
  static const Snake& instance();
  static const Snake& robot_instance();
  explicit Snake(SnakeConfig cfg, bool load_now, std::string name = "snake");
  // With OOPS_SNAKE_STATS set in the environment, prints the memo's statistics to stderr.
  ~Snake() override;

  std::string name() const override { return name_; }
  std::vector<OptionInfo> options() const override;
  std::shared_ptr<const Domain> configure(const nlohmann::json& options,
                                          const std::string& experiment_dir) const override;
  std::vector<DomainInstruction> instructions() const override;
  void check_instance(int64_t n) const override;
  int64_t state_cells(int64_t /*n*/) const override { return CELLS; }
  std::unique_ptr<Restorable> make_world(int64_t n) const override;
  bool continuable() const override { return false; }  // a world, and ApplyForces reads the budget
  bool adaptive() const override { return true; }
  int64_t next_instance(int64_t previous, const nlohmann::json& results) const override;
  void init(Tape& tp, int64_t n) const override;
  bool solved(const Tape& tp, Time* cost) const override;
  // a state goal: the task is solved the moment the tape shows it
  GoalTiming goal_timing() const override { return GoalTiming::AFTER_EVERY_INSTRUCTION; }
  nlohmann::json results(const Tape& tp) const override;
  std::string note(const Tape& tp) const override;
  int64_t default_instance(int64_t first) const override;
  // {"physics_cache": {"enabled", "hits", "misses", "hit_rate", "entries", "capacity", "bytes",
  // "steps_simulated", "steps_saved", "stores", "evictions"}}; only "enabled": false without one.
  nlohmann::json statistics() const override;
  // oops render: loads the robot; a recorder drawing it with views of its model
  void prepare_drawing() const override;
  std::unique_ptr<render::Recorder> recorder(const render::RenderOptions& opt) const override;
  // "3 ApplyForces, walked 2.041 m" (advanced, rose: the goal's verb), "2.000 m"; a replay must
  // reach as far with as many ApplyForces as the record
  std::string drawn_text(const nlohmann::json& results) const override;
  std::string required_text(const nlohmann::json& results) const override;
  bool replays(const nlohmann::json& results, const nlohmann::json& record) const override;
  std::string recorded_text(const nlohmann::json& record) const override;

  const SnakeConfig& config() const { return cfg_; }
  const snake::Robot& robot() const;
  // The loaded robot's actuators (the default's: snake3's 2): ApplyForces' pops and the width of
  // the vector instructions.
  int actuators() const { return arity_; }
  // What the goal measures at the world's current state (m), and the verb that says it.
  double reached(const snake::World& w) const;
  const char* verb() const;
  // The results' key of the point's position: its site's or body's name + "_m" ("nose_m").
  std::string position_key() const { return cfg_.parts.position + "_m"; }
  // The transposition cache shared by this configuration's worlds, or nullptr if it is off.
  snake::Memo* memo() const;
  // The cache's capacity: the `memo` option, or OOPS_PHYSICS_CACHE if set.
  int64_t memo_capacity() const;
  // The physics part of ApplyForces' cost for `steps` steps: ceil(steps * k / V).
  Time cost(int64_t steps) const;
  // The most steps whose cost fits into `budget` units.
  int64_t affordable_steps(Time budget) const;

 private:
  SnakeConfig cfg_;
  std::string name_;
  int arity_ = 2;  // ApplyForces' pops: the loaded robot's actuators (the default's: snake3's 2)
  mutable std::once_flag loaded_;
  mutable std::shared_ptr<const snake::Robot> robot_;
  mutable std::once_flag memo_made_;
  mutable std::shared_ptr<snake::Memo> memo_;  // shared by this configuration's worlds
};

// Where the robot's model `name` is: the path itself, else models/<name>(.xml) in the working
// directory or the source tree. Throws Error if none exists.
std::string find_model(const std::string& name);

}  // namespace oops
