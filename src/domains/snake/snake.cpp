#include "domains/snake/snake.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/files.hpp"
#include "machine/exec.hpp"
#include "machine/options.hpp"

namespace oops {

namespace fs = std::filesystem;
using snake::End;
using snake::World;

namespace {

// ApplyForces simulates in slices of this many steps, charging after each (no effect on results)
constexpr int64_t SLICE = 256;

Value um(double metres) { return static_cast<Value>(std::floor(metres * 1e6)); }

// ApplyForces(t_n .. t_2 t_1): pops one value per actuator (t_1 on top drives actuator 1: the
// snake's hinge 1, the tail side), holds them and simulates until the robot is at rest, tumbles, or
// the prefix's budget is spent. Cost: 1 for the token, then ceil(steps * k / V), charged as the
// steps are simulated; the simulation never goes past the budget (docs/semantics.md, "One
// instruction").
Flow apply_forces(Exec& x) {
  World* w = dynamic_cast<World*>(x.tape.world.get());
  const Snake* s = dynamic_cast<const Snake*>(x.tape.domain);
  if (!w || !s) return x.halt("ApplyForces: this task has no robot");
  const int n = w->robot().actuators();
  const Value dp = x.dp();
  if (dp < n) return x.halt("ApplyForces: needs one value per actuator on ds");
  // a stopped search's prefix ends here (it is discarded): a program may hold thousands of times
  if (x.stop_requested()) return Flow::INTERRUPT;
  if (!x.charge(1)) return Flow::INTERRUPT;

  double torques[snake::kMaxHinges];
  for (int k = 0; k < n; ++k) torques[k] = static_cast<double>(x.ds(dp - k));
  x.log.save_external(x.tape.cells()[x.tape.dom0() + Snake::STAMP], *w);
  x.set_dp(dp - n);
  w->hold(torques);

  // simulate in slices, charging each slice's steps; stop where the next step would not fit
  Time charged = 0;
  End e = End::BUDGET;
  for (;;) {
    const int64_t affordable = s->affordable_steps(charged + x.budget_left());
    e = w->advance(std::min(affordable, w->held_steps() + SLICE), affordable);
    const Time c = s->cost(w->held_steps()) - charged;
    x.charge(c);  // fits: held_steps <= affordable
    charged += c;
    if (e != End::BUDGET) break;
    if (w->held_steps() >= affordable) return Flow::INTERRUPT;
    if (x.stop_requested()) return Flow::INTERRUPT;  // the phase is stopped and discarded
  }
  if (e == End::TUMBLED) return x.halt("ApplyForces: the robot tumbled");
  if (e == End::UNSTABLE) return x.halt("ApplyForces: the simulation broke down (MuJoCo warning)");
  if (w->tilt_deg() > w->physics().tilt_deg) return x.halt("ApplyForces: the robot tumbled");

  // at rest (or at the step cap): record what the goal measures and where the point is
  const snake::Vec3 p = w->position();
  x.set_dom(Snake::REACHED, um(s->reached(*w)));
  x.set_dom(Snake::COUNT, x.dom(Snake::COUNT) + 1);
  for (int k = 0; k < 3; ++k)
    x.set_dom(Snake::POSITION + k, static_cast<Value>(std::llround(p[k] * 1e6)));
  return Flow::CONTINUE;
}

// The vector instructions of width n, the robot's actuators (docs/semantics.md, "The robot's
// vector instructions"): the paper's 2-D helpers (mul2, add2, sub2, neg2, pushone2) for a robot
// with n motors. mulv, addv and subv pop n pairs ( a1 b1 a2 b2 .. an bn ) and push a1∘b1 .. an∘bn,
// so that at n = 2 each is the 2-D one; cost 1, as theirs.
constexpr const char* kNoRobot = "vector instruction: this task has no robot";

int width_of(const Exec& x) {
  const Snake* s = dynamic_cast<const Snake*>(x.tape.domain);
  return s ? s->actuators() : 0;
}

template <bool (*combine)(Value, Value, Value*)>
Flow vector_pairs(Exec& x) {
  const int n = width_of(x);
  if (n == 0) return x.halt(kNoRobot);
  const Value dp = x.dp();
  if (dp < 2 * n) return x.halt("data stack underflow");
  Value r[snake::kMaxHinges];
  for (int k = 0; k < n; ++k)
    if (!combine(x.ds(dp - 2 * n + 1 + 2 * k), x.ds(dp - 2 * n + 2 + 2 * k), &r[k]))
      return x.halt("arithmetic overflow");
  if (!x.charge(1)) return Flow::INTERRUPT;
  for (int k = 0; k < n; ++k) x.set_ds(dp - 2 * n + 1 + k, r[k]);
  x.set_dp(dp - n);
  return Flow::CONTINUE;
}

bool times(Value a, Value b, Value* r) { return !__builtin_mul_overflow(a, b, r); }
bool plus(Value a, Value b, Value* r) { return !__builtin_add_overflow(a, b, r); }
bool minus(Value a, Value b, Value* r) { return !__builtin_sub_overflow(a, b, r); }

Flow negate_vector(Exec& x) {
  const int n = width_of(x);
  if (n == 0) return x.halt(kNoRobot);
  const Value dp = x.dp();
  if (dp < n) return x.halt("data stack underflow");
  for (int k = 0; k < n; ++k)
    if (x.ds(dp - k) == std::numeric_limits<Value>::min()) return x.halt("arithmetic overflow");
  if (!x.charge(1)) return Flow::INTERRUPT;
  for (int k = 0; k < n; ++k) x.set_ds(dp - k, -x.ds(dp - k));
  return Flow::CONTINUE;
}

Flow push_ones(Exec& x) {
  const int n = width_of(x);
  if (n == 0) return x.halt(kNoRobot);
  const Value dp = x.dp();
  if (dp + n > x.tape.limits().ds) return x.halt("data stack overflow");
  if (!x.charge(1)) return Flow::INTERRUPT;
  for (int k = 1; k <= n; ++k) x.set_ds(dp + k, 1);
  x.set_dp(dp + n);
  return Flow::CONTINUE;
}

std::string name_in(const nlohmann::json& v, const std::string& key) {
  if (!v.is_string() || v.get<std::string>().empty())
    throw Error("snake option '" + key + "' must be a non-empty string");
  return v.get<std::string>();
}

// position = { site = "nose" } or { body = "torso" }
void parse_position(const nlohmann::json& v, snake::RobotParts& parts) {
  const char* form = "snake option 'position' must be { site = \"NAME\" } or { body = \"NAME\" }";
  if (!v.is_object() || v.size() != 1) throw Error(form);
  const auto it = v.begin();
  if (it.key() != "site" && it.key() != "body") throw Error(form);
  parts.position_is_site = it.key() == "site";
  parts.position = name_in(it.value(), "position." + it.key());
}

// tumble = "hinges", "none" or { body = "torso" }
void parse_tumble(const nlohmann::json& v, SnakeConfig& c) {
  const char* form = "snake option 'tumble' must be \"hinges\", \"none\" or { body = \"NAME\" }";
  if (v.is_string()) {
    if (v == "hinges")
      c.physics.tumble = snake::Tumble::HINGES;
    else if (v == "none")
      c.physics.tumble = snake::Tumble::NONE;
    else
      throw Error(form);
    return;
  }
  if (!v.is_object() || v.size() != 1 || !v.contains("body")) throw Error(form);
  c.physics.tumble = snake::Tumble::BODY;
  c.parts.tumble_body = name_in(v["body"], "tumble.body");
}

snake::Vec3 parse_axis(const nlohmann::json& v) {
  const char* form = "snake option 'axis' must be three numbers, not all zero ([1, 0, 0])";
  if (!v.is_array() || v.size() != 3) throw Error(form);
  snake::Vec3 a;
  for (size_t k = 0; k < 3; ++k) {
    if (!v[k].is_number()) throw Error(form);
    a[k] = v[k].get<double>();
  }
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (!(n > 0) || !std::isfinite(n)) throw Error(form);
  for (double& x : a) x /= n;
  return a;
}

// The snake's options, declared (machine/options.hpp; docs/domains.md, "Your own robot").
const OptionSchema<SnakeConfig>& snake_options() {
  using C = SnakeConfig;
  auto positive = [](double x) { return x > 0; };
  static const OptionSchema<C> schema(
      "snake",
      {text_option<C>(
           "model", [](C & c) -> auto& { return c.model; },
           "the robot's MJCF file: a name in models/ or a path"),
       {"position", "{ site = \"NAME\" } or { body = \"NAME\" }", "the point whose travel counts",
        [](const nlohmann::json& v, C& c) { return parse_position(v, c.parts), true; },
        [](C c) {
          return std::string("{ ") + (c.parts.position_is_site ? "site" : "body") + " = \"" +
                 c.parts.position + "\" }";
        }},
       choice_option<C, Goal>(
           "goal", {{"walk", Goal::WALK}, {"along", Goal::ALONG}, {"height", Goal::HEIGHT}},
           [](C & c) -> auto& { return c.goal; },
           "what counts: the distance walked on the ground, the advance along `axis`, or the "
           "height of the jump"),
       {"axis", "three numbers, not all zero", "the direction of goal = \"along\"",
        [](const nlohmann::json& v, C& c) { return c.axis = parse_axis(v), true; },
        [](C c) { return nlohmann::json(c.axis).dump(); }},
       {"tumble", "\"hinges\", \"none\" or { body = \"NAME\" }",
        "what makes a hold stop as a tumble",
        [](const nlohmann::json& v, C& c) { return parse_tumble(v, c), true; },
        [](C c) {
          switch (c.physics.tumble) {
            case snake::Tumble::HINGES:
              return std::string("\"hinges\"");
            case snake::Tumble::NONE:
              return std::string("\"none\"");
            case snake::Tumble::BODY:
              break;
          }
          return "{ body = \"" + c.parts.tumble_body + "\" }";
        }},
       number_option<C>(
           "tilt_deg", "in (0, 90]", [](double x) { return x > 0 && x <= 90; },
           [](C & c) -> auto& { return c.physics.tilt_deg; }, "the tumble angle"),
       number_option<C>(
           "rest_speed", "greater than 0", positive,
           [](C & c) -> auto& { return c.physics.rest_speed; },
           "the speed under which the robot rests (m/s)"),
       integer_option<C>(
           "rest_steps", 1, 1000000, [](C & c) -> auto& { return c.physics.rest_steps; },
           "the physics steps it must stay under rest_speed"),
       integer_option<C>(
           "max_steps", 1, 100000000, [](C & c) -> auto& { return c.physics.max_steps; },
           "the physics steps a hold may take at most"),
       integer_option<C>(
           "k", 0, 1000000000, [](C & c) -> auto& { return c.k; },
           "interpreter steps a physics step counts as"),
       integer_option<C>(
           "V", 1, 1000000000, [](C & c) -> auto& { return c.V; },
           "how many times faster than that the search acts as if the simulation ran"),
       number_option<C>(
           "stop_m", "greater than 0", positive, [](C & c) -> auto& { return c.stop_m; },
           "no further task once a solution went this far"),
       number_option<C>(
           "growth", "in [1, 1000]", [](double x) { return x >= 1 && x <= 1000; },
           [](C & c) -> auto& { return c.growth; },
           "the next task requires growth * (margin_m + best distance)"),
       number_option<C>(
           "margin_m", "in (0, 10^6]", [](double x) { return x > 0 && x <= 1e6; },
           [](C & c) -> auto& { return c.margin_m; }, "the margin of growth (m)"),
       integer_option<C>(
           "memo", 0, 100000000, [](C & c) -> auto& { return c.memo; },
           "entries of the cache of simulations (0: none); wall time only"),
       {"mjcf", "a table of MJCF attributes",
        "attributes of the model's MJCF set before it loads (docs/domains.md)",
        [](const nlohmann::json& v, C& c) { return c.mjcf = snake::parse_mjcf_edits(v), true; }}});
  return schema;
}

}  // namespace

std::string find_model(const std::string& name) {
  std::vector<fs::path> tries = {name, name + ".xml"};
  for (const fs::path& base : {fs::path("models"), fs::path(OOPS_SOURCE_DIR) / "models"}) {
    tries.push_back(base / name);
    tries.push_back(base / (name + ".xml"));
  }
  for (const fs::path& p : tries) {
    if (!fs::is_regular_file(p)) continue;
    // a model is named by an experiment file, which may come from someone else
    if (fs::is_symlink(p)) throw link_refused(p.string());
    return p.string();
  }
  const bool xml = name.size() > 4 && name.compare(name.size() - 4, 4, ".xml") == 0;
  throw Error("no snake model '" + name + "' (not a file, and no models/" + name +
              (xml ? "" : ".xml") + ")");
}

const Snake& Snake::instance() {
  static const Snake s(SnakeConfig{}, false);
  return s;
}

const Snake& Snake::robot_instance() {
  static const Snake s(SnakeConfig{}, false, "robot");
  return s;
}

Snake::Snake(SnakeConfig cfg, bool load_now, std::string name)
    : cfg_(std::move(cfg)), name_(std::move(name)) {
  if (load_now) arity_ = robot().actuators();
}

Snake::~Snake() {
  if (memo_ && std::getenv("OOPS_SNAKE_STATS")) {
    const snake::Memo::Stats st = memo_->stats();
    std::fprintf(
        stderr,
        "snake memo: %llu holds found, %llu simulated (%llu steps, %llu saved), %zu entries\n",
        static_cast<unsigned long long>(st.hits), static_cast<unsigned long long>(st.misses),
        static_cast<unsigned long long>(st.steps_simulated),
        static_cast<unsigned long long>(st.steps_saved), st.entries);
  }
}

int64_t Snake::memo_capacity() const {
  const char* env = std::getenv("OOPS_PHYSICS_CACHE");
  if (!env || !*env) return cfg_.memo;
  char* end = nullptr;
  const long long n = std::strtoll(env, &end, 10);
  if (*end != '\0' || n < 0)
    throw Error(std::string("OOPS_PHYSICS_CACHE='") + env + "': not a number of entries");
  return n;
}

snake::Memo* Snake::memo() const {
  std::call_once(memo_made_, [this] {
    const int64_t n = memo_capacity();
    if (n > 0) memo_ = std::make_shared<snake::Memo>(static_cast<size_t>(n));
  });
  return memo_.get();
}

nlohmann::json Snake::statistics() const {
  const snake::Memo* m = memo();
  if (!m) return {{"physics_cache", {{"enabled", false}}}};
  const snake::Memo::Stats st = m->stats();
  const uint64_t holds = st.hits + st.misses;
  return {{"physics_cache",
           {{"enabled", true},
            {"hits", st.hits},
            {"misses", st.misses},
            {"hit_rate", holds ? static_cast<double>(st.hits) / static_cast<double>(holds) : 0.0},
            {"entries", st.entries},
            {"capacity", st.capacity},
            {"bytes", st.bytes},
            {"steps_simulated", st.steps_simulated},
            {"steps_saved", st.steps_saved},
            {"stores", st.stores},
            {"evictions", st.evictions}}}};
}

const snake::Robot& Snake::robot() const {
  std::call_once(loaded_, [this] {
    robot_ = snake::Robot::load(find_model(cfg_.model), cfg_.parts, cfg_.physics.tumble, cfg_.mjcf);
  });
  return *robot_;
}

std::shared_ptr<const Domain> Snake::configure(const nlohmann::json& options,
                                               const std::string& /*experiment_dir*/) const {
  if (options.is_null() || options.empty()) return nullptr;
  SnakeConfig c = cfg_;
  snake_options().read(options, c);
  if (options.contains("axis") && c.goal != Goal::ALONG)
    throw Error("snake option 'axis' is for goal = \"along\" only");
  return std::make_shared<Snake>(c, true, name_);
}

std::vector<OptionInfo> Snake::options() const { return snake_options().describe(&cfg_); }

// The registered domain's instructions are the default snake's (2 actuators: it loads no model); a
// configured one's have its robot's actuators (`oops instructions` shows them).
std::vector<DomainInstruction> Snake::instructions() const {
  const std::string n = std::to_string(arity_);
  std::vector<DomainInstruction> all;
  if (!robot_) {
    all.push_back({"ApplyForces", apply_forces, arity_, 0,
                   "( t2 t1 -- ) hold torque t1 (N m, top) on hinge 1 (tail side) and t2 on hinge "
                   "2 until the snake rests; one torque per hinge (snake4: 3); cost 1 + ceil(steps "
                   "k / V)"});
  } else {
    std::string stack = "(", held;
    for (int k = arity_; k >= 1; --k) stack += " a" + std::to_string(k);
    for (int k = 0; k < arity_; ++k)
      held += (k ? ", a" : "a") + std::to_string(k + 1) + (k ? "" : " (top)") + " on " +
              robot_->actuator_name(k);
    all.push_back({"ApplyForces", apply_forces, arity_, 0,
                   stack + " -- ) hold " + held +
                       " (N m or N, clamped to the ctrl ranges) until the robot rests; cost 1 + "
                       "ceil(steps k / V)"});
  }
  const std::string pairs = "( a1 b1 .. a" + n + " b" + n + " -- ";
  all.push_back({"mulv", vector_pairs<times>, 2 * arity_, arity_,
                 pairs + "a1*b1 .. a" + n + "*b" + n + " ) one product per actuator; cost 1"});
  all.push_back({"addv", vector_pairs<plus>, 2 * arity_, arity_,
                 pairs + "a1+b1 .. a" + n + "+b" + n + " ) one sum per actuator; cost 1"});
  all.push_back({"subv", vector_pairs<minus>, 2 * arity_, arity_,
                 pairs + "a1-b1 .. a" + n + "-b" + n + " ) one difference per actuator; cost 1"});
  all.push_back({"negv", negate_vector, arity_, arity_,
                 "( a1 .. a" + n + " -- -a1 .. -a" + n + " ) the top " + n + " negated; cost 1"});
  all.push_back(
      {"pushonev", push_ones, 0, arity_, "( -- 1 .. 1 ) " + n + " ones, one per actuator; cost 1"});
  return all;
}

void Snake::check_instance(int64_t n) const {
  if (n < 1 || n > 1000000000)
    throw Error(name_ + ": instance " + std::to_string(n) +
                " (the distance required, in mm) is not in 1..10^9");
}

std::unique_ptr<Restorable> Snake::make_world(int64_t /*n*/) const {
  robot();
  memo();
  return std::make_unique<World>(robot_, cfg_.physics, memo_);
}

double Snake::reached(const World& w) const {
  const snake::Vec3 p = w.position();
  const snake::Vec3& o = w.landed_position();
  switch (cfg_.goal) {
    case Goal::WALK:
      break;
    case Goal::ALONG:
      return (p[0] - o[0]) * cfg_.axis[0] + (p[1] - o[1]) * cfg_.axis[1] +
             (p[2] - o[2]) * cfg_.axis[2];
    case Goal::HEIGHT:
      return w.peak_z() - o[2];
  }
  return std::hypot(p[0] - o[0], p[1] - o[1]);
}

const char* Snake::verb() const {
  return cfg_.goal == Goal::WALK ? "walked" : cfg_.goal == Goal::ALONG ? "advanced" : "rose";
}

int64_t Snake::next_instance(int64_t /*previous*/, const nlohmann::json& results) const {
  const int64_t reached_um = std::llround(results.at("reached_m").get<double>() * 1e6);
  if (static_cast<double>(reached_um) >= cfg_.stop_m * 1e6) return 0;
  // growth * (margin + d_best) in mm: 2 * (1 m + d_best) for the snake (exact in doubles)
  const double next = cfg_.growth * (cfg_.margin_m * 1000 + static_cast<double>(reached_um / 1000));
  return next >= 1e9 ? 1000000000 : static_cast<int64_t>(std::llround(next));
}

void Snake::init(Tape& tp, int64_t /*n*/) const {
  World* w = dynamic_cast<World*>(tp.world.get());
  if (!w) throw Error(name_ + ": a task tape without its world");
  w->reset();
  tp.init_set(tp.dom0() + STAMP, 0);
  tp.init_set(tp.dom0() + REACHED, 0);
  tp.init_set(tp.dom0() + COUNT, 0);
  for (int k = 0; k < 3; ++k)
    tp.init_set(tp.dom0() + POSITION + k, std::llround(w->landed_position()[k] * 1e6));
}

// The goal's measure is taken when an ApplyForces comes to rest; the test reads it at no cost
// (docs/semantics.md, "Goal tests").
bool Snake::solved(const Tape& tp, Time* /*cost*/) const {
  return tp.get(tp.dom0() + REACHED) >= tp.instance * 1000;
}

nlohmann::json Snake::results(const Tape& tp) const {
  const int64_t d = tp.dom0();
  return {{"required_m", static_cast<double>(tp.instance) / 1000.0},
          {"reached_m", static_cast<double>(tp.get(d + REACHED)) / 1e6},
          {"applyforces", tp.get(d + COUNT)},
          {position_key(),
           {static_cast<double>(tp.get(d + POSITION)) / 1e6,
            static_cast<double>(tp.get(d + POSITION + 1)) / 1e6,
            static_cast<double>(tp.get(d + POSITION + 2)) / 1e6}}};
}

std::string Snake::note(const Tape& tp) const {
  const int64_t d = tp.dom0();
  char buf[200];
  auto metres = [&](int64_t cell) { return static_cast<double>(tp.get(d + cell)) / 1e6; };  // µm
  std::snprintf(buf, sizeof buf, "%s at (%.3f, %.3f, %.3f) m, %s %.3f m",
                cfg_.parts.position.substr(0, 64).c_str(), metres(POSITION), metres(POSITION + 1),
                metres(POSITION + 2), verb(), metres(REACHED));
  return buf;
}

int64_t Snake::default_instance(int64_t /*first*/) const {
  return std::llround(cfg_.stop_m * 1000);
}

Time Snake::cost(int64_t steps) const {
  const __int128 c = (static_cast<__int128>(steps) * cfg_.k + cfg_.V - 1) / cfg_.V;
  return static_cast<Time>(c);
}

int64_t Snake::affordable_steps(Time budget) const {
  if (budget < 0) return 0;
  if (cfg_.k == 0) return INT64_MAX;
  const __int128 n = static_cast<__int128>(budget) * cfg_.V / cfg_.k;  // steps * k <= budget * V
  return n > INT64_MAX ? INT64_MAX : static_cast<int64_t>(n);
}

}  // namespace oops
