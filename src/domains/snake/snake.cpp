#include "domains/snake/snake.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "machine/exec.hpp"

namespace oops {

namespace fs = std::filesystem;
using snake::End;
using snake::World;

namespace {

// ApplyForces simulates in slices of this many steps, charging after each (no effect on results)
constexpr int64_t SLICE = 256;

Value um(double metres) { return static_cast<Value>(std::floor(metres * 1e6)); }

// ApplyForces(t_n .. t_2 t_1): pops one torque per hinge (t_1 on top drives hinge 1, the tail
// side), holds them and simulates until the snake is at rest, tumbles, or the prefix's budget is
// spent. Cost: 1 for the token, then ceil(steps * k / V), charged as the steps are simulated; the
// simulation never goes past the budget (docs/semantics.md, "One instruction").
Flow apply_forces(Exec& x) {
  World* w = dynamic_cast<World*>(x.tape.world.get());
  const Snake* s = dynamic_cast<const Snake*>(x.tape.domain);
  if (!w || !s) return x.halt("ApplyForces: this task has no snake");
  const int n = w->robot().hinges();
  const Value dp = x.dp();
  if (dp < n) return x.halt("ApplyForces: needs one torque per hinge on ds");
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
  }
  if (e == End::TUMBLED) return x.halt("ApplyForces: the snake tumbled");
  if (e == End::UNSTABLE) return x.halt("ApplyForces: the simulation broke down (MuJoCo warning)");
  if (w->tilt_deg() > w->physics().tilt_deg) return x.halt("ApplyForces: the snake tumbled");

  // at rest (or at the step cap): record where the nose is
  const snake::Vec3 p = w->nose();
  x.set_dom(Snake::WALK, um(std::hypot(p[0] - w->landed_nose()[0], p[1] - w->landed_nose()[1])));
  x.set_dom(Snake::COUNT, x.dom(Snake::COUNT) + 1);
  for (int k = 0; k < 3; ++k)
    x.set_dom(Snake::NOSE + k, static_cast<Value>(std::llround(p[k] * 1e6)));
  return Flow::CONTINUE;
}

double number(const nlohmann::json& v, const std::string& key) {
  if (!v.is_number()) throw Error("snake option '" + key + "' must be a number");
  return v.get<double>();
}

int64_t integer(const nlohmann::json& v, const std::string& key, int64_t lo, int64_t hi) {
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw Error("snake option '" + key + "' must be an integer in " + std::to_string(lo) + ".." +
                std::to_string(hi));
  return v.get<int64_t>();
}

}  // namespace

std::string find_model(const std::string& name) {
  std::vector<fs::path> tries = {name, name + ".xml"};
  for (const fs::path& base : {fs::path("models"), fs::path(OOPS_SOURCE_DIR) / "models"}) {
    tries.push_back(base / name);
    tries.push_back(base / (name + ".xml"));
  }
  for (const fs::path& p : tries)
    if (fs::is_regular_file(p)) return p.string();
  const bool xml = name.size() > 4 && name.compare(name.size() - 4, 4, ".xml") == 0;
  throw Error("no snake model '" + name + "' (not a file, and no models/" + name +
              (xml ? "" : ".xml") + ")");
}

const Snake& Snake::instance() {
  static const Snake s(SnakeConfig{}, false);
  return s;
}

Snake::Snake(SnakeConfig cfg, bool load_now) : cfg_(std::move(cfg)) {
  if (load_now) robot();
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
  std::call_once(loaded_, [this] { robot_ = snake::Robot::load(find_model(cfg_.model)); });
  return *robot_;
}

std::shared_ptr<const Domain> Snake::configure(const nlohmann::json& options,
                                               const std::string& /*experiment_dir*/) const {
  if (options.is_null() || options.empty()) return nullptr;
  if (!options.is_object()) throw Error("snake options must be a table");
  SnakeConfig c = cfg_;
  for (const auto& [key, v] : options.items()) {
    if (key == "model") {
      if (!v.is_string()) throw Error("snake option 'model' must be a string");
      c.model = v.get<std::string>();
    } else if (key == "k") {
      c.k = integer(v, key, 0, 1000000000);
    } else if (key == "V") {
      c.V = integer(v, key, 1, 1000000000);
    } else if (key == "stop_m") {
      c.stop_m = number(v, key);
    } else if (key == "rest_speed") {
      c.physics.rest_speed = number(v, key);
    } else if (key == "rest_steps") {
      c.physics.rest_steps = static_cast<int>(integer(v, key, 1, 1000000));
    } else if (key == "max_steps") {
      c.physics.max_steps = integer(v, key, 1, 100000000);
    } else if (key == "memo") {
      c.memo = integer(v, key, 0, 100000000);
    } else if (key == "tilt_deg") {
      c.physics.tilt_deg = number(v, key);
    } else {
      throw Error("unknown snake option '" + key +
                  "' (model, k, V, stop_m, rest_speed, rest_steps, max_steps, tilt_deg, memo)");
    }
  }
  if (!(c.stop_m > 0)) throw Error("snake option 'stop_m' must be positive");
  if (!(c.physics.rest_speed > 0)) throw Error("snake option 'rest_speed' must be positive");
  if (!(c.physics.tilt_deg > 0 && c.physics.tilt_deg <= 90))
    throw Error("snake option 'tilt_deg' must be in (0, 90]");
  return std::make_shared<Snake>(c, true);
}

std::vector<DomainInstruction> Snake::instructions() const {
  return {
      {"ApplyForces", apply_forces, 2, 0,
       "( t2 t1 -- ) hold torque t1 (N m, top) on hinge 1 (tail side) and t2 on hinge 2 until the "
       "snake rests; one torque per hinge (snake4: 3); cost 1 + ceil(steps k / V)"}};
}

void Snake::check_instance(int64_t n) const {
  if (n < 1 || n > 1000000000)
    throw Error("snake: instance " + std::to_string(n) +
                " (the walk required, in mm) is not in 1..10^9");
}

std::unique_ptr<Restorable> Snake::make_world(int64_t /*n*/) const {
  robot();
  memo();
  return std::make_unique<World>(robot_, cfg_.physics, memo_);
}

int64_t Snake::next_instance(int64_t /*previous*/, const nlohmann::json& results) const {
  const int64_t walked_um = std::llround(results.at("reached_m").get<double>() * 1e6);
  if (static_cast<double>(walked_um) >= cfg_.stop_m * 1e6) return 0;
  return 2 * (1000 + walked_um / 1000);  // 2 * (1 m + d_best), in mm
}

void Snake::init(Tape& tp, int64_t /*n*/) const {
  World* w = dynamic_cast<World*>(tp.world.get());
  if (!w) throw Error("snake: a task tape without its world");
  w->reset();
  tp.init_set(tp.dom0() + STAMP, 0);
  tp.init_set(tp.dom0() + WALK, 0);
  tp.init_set(tp.dom0() + COUNT, 0);
  for (int k = 0; k < 3; ++k)
    tp.init_set(tp.dom0() + NOSE + k, std::llround(w->landed_nose()[k] * 1e6));
}

// The walk is measured when an ApplyForces comes to rest; the test reads it at no cost
// (docs/semantics.md, "Goal tests").
bool Snake::solved(const Tape& tp, Time* /*cost*/) const {
  return tp.get(tp.dom0() + WALK) >= tp.instance * 1000;
}

nlohmann::json Snake::results(const Tape& tp) const {
  const int64_t d = tp.dom0();
  return {{"required_m", static_cast<double>(tp.instance) / 1000.0},
          {"reached_m", static_cast<double>(tp.get(d + WALK)) / 1e6},
          {"applyforces", tp.get(d + COUNT)},
          {"nose_m",
           {static_cast<double>(tp.get(d + NOSE)) / 1e6,
            static_cast<double>(tp.get(d + NOSE + 1)) / 1e6,
            static_cast<double>(tp.get(d + NOSE + 2)) / 1e6}}};
}

std::string Snake::note(const Tape& tp) const {
  const int64_t d = tp.dom0();
  char buf[160];
  auto metres = [&](int64_t cell) { return static_cast<double>(tp.get(d + cell)) / 1e6; };  // µm
  std::snprintf(buf, sizeof buf, "nose at (%.3f, %.3f, %.3f) m, walked %.3f m", metres(NOSE),
                metres(NOSE + 1), metres(NOSE + 2), metres(WALK));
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
