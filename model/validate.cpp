// Semantic checks of a ScenarioSpec (the "thrown exception for bad user input" kind of check).
//
// Besides the documented ranges, two families of checks protect the code downstream:
//  * Magnitudes. Compile() converts to float and inverts masses and inertias, so every positive
//    real is kept within [1e-6, 1e6] and every non-negative real within [0, 1e6]: all derived
//    quantities then stay far inside float range (no overflow, no division by ~0).
//  * Solver limits. Cross-field bounds under which the sequential-impulse solver keeps its
//    invariants (contacts found before bodies meet, exact headings, motors that do not
//    overpower contacts); each is derived in model/spec.h next to the field.
//  * Layout feasibility. The simulator places entities on rings with random phases and, if
//    random offsets fail, falls back to zero offsets; that fallback must never overlap, for any
//    pair of ring phases, and everything must stay inside the arena at maximal offset.

#include <algorithm>
#include <array>
#include <charconv>
#include <initializer_list>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "model/error.h"
#include "model/model.h"

namespace model {
namespace {

constexpr double kMinPositive = 1e-6;
constexpr double kMaxMagnitude = 1e6;
constexpr int kMaxRobots = 64;
constexpr int kMaxObjects = 64;
constexpr int kMaxEpisodeSteps = 1'000'000;
constexpr int kMaxSolverCount = 100;
/// Compile() stores ceil(mu m g / F) in an int; a larger team is meaningless anyway.
constexpr double kMaxRobotsNeeded = 1e6;
/// Slack for sums of decimal inputs ("3.85 + 0.15 <= 4" must hold despite rounding).
constexpr double kFitTolerance = 1e-9;
/// Solver limits (derived in model/spec.h).
constexpr double kMaxContactSlopM = 0.005;
constexpr double kMaxTurnPerSubstepRad = 0.5;

/// An input value, exactly (shortest round-trip form, as SaveSpecToString writes it).
std::string Exact(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

/// A derived quantity, to three significant digits.
std::string Approx(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 3);
  return std::string(buf, res.ptr);
}

/// " (got V)": every message shows the offending value.
std::string Got(std::int64_t v) { return " (got " + std::to_string(v) + ")"; }
std::string Got(double v) { return " (got " + Exact(v) + ")"; }

class Checker {
 public:
  explicit Checker(const ScenarioSpec& spec) : spec_(spec) {}

  /// The first of `fields` the source gave explicitly (its line is then known), else the
  /// first: a cross-field bound names the value the user most likely changed.
  std::string Blame(std::initializer_list<const char*> fields) const {
    for (const char* f : fields) {
      if (spec_.source.line_of.contains(f)) return f;
    }
    return *fields.begin();
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& reason) const {
    const auto it = spec_.source.line_of.find(field);
    const int line = it == spec_.source.line_of.end() ? 0 : it->second;
    throw SpecError(spec_.source.name, line, field, reason);
  }

  void IntIn(const std::string& field, std::int64_t v, std::int64_t lo, std::int64_t hi) const {
    if (v < lo) Fail(field, "must be at least " + std::to_string(lo) + Got(v));
    if (v > hi) Fail(field, "must be at most " + std::to_string(hi) + Got(v));
  }

  /// Finite and in [kMinPositive, kMaxMagnitude].
  void Positive(const std::string& field, double v) const {
    Finite(field, v);
    if (!(v > 0)) Fail(field, "must be positive" + Got(v));
    InRange(field, v, kMinPositive, kMaxMagnitude);
  }

  /// Finite and in [0, kMaxMagnitude].
  void NonNegative(const std::string& field, double v) const {
    Finite(field, v);
    if (v < 0) Fail(field, "must not be negative" + Got(v));
    InRange(field, v, 0.0, kMaxMagnitude);
  }

  /// Finite and in [0, 1].
  void Fraction(const std::string& field, double v) const {
    Finite(field, v);
    if (v < 0 || v > 1) Fail(field, "must be between 0 and 1" + Got(v));
  }

  void Finite(const std::string& field, double v) const {
    if (!std::isfinite(v)) Fail(field, "must be a finite number" + Got(v));
  }

 private:
  void InRange(const std::string& field, double v, double lo, double hi) const {
    if (v < lo || v > hi) {
      Fail(field, "is outside the supported range [" + Exact(lo) + ", " + Exact(hi) + "]" + Got(v));
    }
  }

  const ScenarioSpec& spec_;
};

void CheckRobots(const Checker& c, const RobotSpec& r) {
  c.IntIn("robots.count", r.count, 1, kMaxRobots);
  c.Positive("robots.max_speed_mps", r.max_speed_mps);
  c.Positive("robots.max_yaw_rate_radps", r.max_yaw_rate_radps);
  c.Positive("robots.mass_kg", r.mass_kg);
  c.Positive("robots.footprint_length_m", r.footprint_length_m);
  c.Positive("robots.footprint_width_m", r.footprint_width_m);
  c.Positive("robots.collision_radius_m", r.collision_radius_m);
  c.Positive("robots.wheel_track_m", r.wheel_track_m);
  c.Positive("robots.max_push_force_n", r.max_push_force_n);
}

void CheckObjects(const Checker& c, const ObjectSpec& o) {
  c.IntIn("objects.light", o.light, 0, kMaxObjects);
  c.IntIn("objects.medium", o.medium, 0, kMaxObjects);
  c.IntIn("objects.heavy", o.heavy, 0, kMaxObjects);
  const std::int64_t total = std::int64_t{o.light} + o.medium + o.heavy;
  const std::string counts = "light " + std::to_string(o.light) + " + medium " +
                             std::to_string(o.medium) + " + heavy " + std::to_string(o.heavy);
  if (total < 1) c.Fail("objects", "a scenario needs at least one object (got " + counts + ")");
  if (total > kMaxObjects) {
    c.Fail("objects", "at most " + std::to_string(kMaxObjects) + " objects are supported (got " +
                          std::to_string(total) + ": " + counts + ")");
  }
  c.Positive("objects.radius_m", o.radius_m);
  c.Positive("objects.light_mass_kg", o.light_mass_kg);
  c.Positive("objects.medium_mass_kg", o.medium_mass_kg);
  c.Positive("objects.heavy_mass_kg", o.heavy_mass_kg);
  c.NonNegative("objects.ground_friction", o.ground_friction);
}

void CheckTask(const Checker& c, const TaskSpec& t) {
  c.Positive("task.goal_radius_m", t.goal_radius_m);
  c.IntIn("task.episode_steps", t.episode_steps, 1, kMaxEpisodeSteps);
  c.Positive("task.control_period_s", t.control_period_s);
}

void CheckPhysics(const Checker& c, const PhysicsSpec& p) {
  c.IntIn("physics.substeps", p.substeps, 1, kMaxSolverCount);
  c.IntIn("physics.solver_iterations", p.solver_iterations, 1, kMaxSolverCount);
  c.IntIn("physics.relax_iterations", p.relax_iterations, 0, kMaxSolverCount);
  c.Positive("physics.gravity_mps2", p.gravity_mps2);
  c.NonNegative("physics.contact_friction", p.contact_friction);
  c.NonNegative("physics.contact_slop_m", p.contact_slop_m);
  if (p.contact_slop_m > kMaxContactSlopM) {
    c.Fail("physics.contact_slop_m",
           "must be at most " + Exact(kMaxContactSlopM) +
               " m: resting contacts settle this deep, and the penetration bound (1 cm, "
               "monitor P4) needs the rest for contacts being pushed in" +
               Got(p.contact_slop_m));
  }
  c.Fraction("physics.position_correction", p.position_correction);
  if (!(p.position_correction > 0)) {
    c.Fail("physics.position_correction",
           "must be positive: with 0 no penetration is ever pushed out" +
               Got(p.position_correction));
  }
  c.Positive("physics.max_correction_speed_mps", p.max_correction_speed_mps);
  c.Positive("physics.speculative_margin_m", p.speculative_margin_m);
}

/// The cross-field bounds of the solver (derivations in model/spec.h).
void CheckSolverLimits(const Checker& c, const ScenarioSpec& s) {
  const RobotSpec& r = s.robots;
  const PhysicsSpec& p = s.physics;
  const double h = s.task.control_period_s / p.substeps;
  const std::string sub = "sub-step h = control_period_s " + Exact(s.task.control_period_s) +
                          " s / substeps " + std::to_string(p.substeps) + " = " + Approx(h) +
                          " s";
  // Tunnelling: everything that moves within a sub-step stays inside the contact margin.
  const double travel = (2 * r.max_speed_mps + p.max_correction_speed_mps) * h;
  if (travel > p.speculative_margin_m) {
    c.Fail(c.Blame({"task.control_period_s", "physics.substeps", "robots.max_speed_mps",
                    "physics.max_correction_speed_mps", "physics.speculative_margin_m"}),
           "bodies can tunnel through each other: in one " + sub + " two bodies close by up to "
               "(2 * max_speed_mps " + Exact(r.max_speed_mps) + " + max_correction_speed_mps " +
               Exact(p.max_correction_speed_mps) + ") * h = " + Approx(travel) +
               " m > speculative_margin_m " + Exact(p.speculative_margin_m) +
               " m (use more substeps)");
  }
  // Rotation per sub-step.
  const double turn = r.max_yaw_rate_radps * h;
  if (turn > kMaxTurnPerSubstepRad) {
    c.Fail(c.Blame({"task.control_period_s", "physics.substeps", "robots.max_yaw_rate_radps"}),
           "a robot turns by max_yaw_rate_radps " + Exact(r.max_yaw_rate_radps) + " rad/s * " +
               sub + " = " + Approx(turn) + " rad per sub-step > " +
               Exact(kMaxTurnPerSubstepRad) +
               " rad: it moves along its start heading for a whole sub-step (use more "
               "substeps)");
  }
  // Motor authority: one sub-step of full traction changes the robot's speed by F h / m.
  const double dv = r.max_push_force_n * h / r.mass_kg;
  if (dv > 2 * r.max_speed_mps) {
    c.Fail(c.Blame({"robots.mass_kg", "robots.max_push_force_n", "task.control_period_s",
                    "physics.substeps", "robots.max_speed_mps"}),
           "the motors overpower the contacts: full traction changes the robot's speed by "
           "max_push_force_n " + Exact(r.max_push_force_n) + " N * h / mass_kg " +
               Exact(r.mass_kg) + " kg = " + Approx(dv) + " m/s in one " + sub +
               ", more than a full reversal 2 * max_speed_mps = " +
               Approx(2 * r.max_speed_mps) + " m/s (robots then push " +
               "into what they touch by more than 1 cm)");
  }
  // The margin and the slop are lengths at the scale of the smallest disc.
  const double smallest = std::min(r.collision_radius_m, s.objects.radius_m);
  if (p.speculative_margin_m > smallest) {
    c.Fail(c.Blame({"physics.speculative_margin_m", "objects.radius_m",
                    "robots.collision_radius_m"}),
           "speculative_margin_m must be at most the smallest disc radius " + Exact(smallest) +
               " m: contacts are predicted along the normal of the start positions, which a "
               "disc's width of motion no longer resembles" + Got(p.speculative_margin_m));
  }
  if (r.wheel_track_m > 2 * r.collision_radius_m) {
    c.Fail(c.Blame({"robots.wheel_track_m", "robots.collision_radius_m"}),
           "wheel_track_m must be at most the collision disc's diameter 2 * " +
               Exact(r.collision_radius_m) + " m: the wheels sit under the robot" +
               Got(r.wheel_track_m));
  }
}

/// The team size Compile() derives per weight class must be a sane integer.
void CheckRobotsNeeded(const Checker& c, const ScenarioSpec& s) {
  const ObjectSpec& o = s.objects;
  const struct {
    const char* name;
    double mass;
  } classes[] = {
      {"light", o.light_mass_kg}, {"medium", o.medium_mass_kg}, {"heavy", o.heavy_mass_kg}};
  for (const auto& cls : classes) {
    const double friction = o.ground_friction * cls.mass * s.physics.gravity_mps2;
    const double needed = friction / s.robots.max_push_force_n;
    if (needed > kMaxRobotsNeeded) {
      c.Fail(std::string("objects.") + cls.name + "_mass_kg",
             std::string("moving one ") + cls.name + " object would take " + Approx(needed) +
                 " robots (ground friction " + Approx(friction) + " N / push force " +
                 Exact(s.robots.max_push_force_n) + " N); at most " + Approx(kMaxRobotsNeeded) +
                 " are supported");
    }
  }
}

/// `count` discs of `radius` at equal angles on a ring never overlap, whatever the ring phase.
void CheckRing(const Checker& c, const std::string& field, const char* what, int count,
               double radius, double ring) {
  if (count < 2) return;
  const double spacing = 2.0 * ring * std::sin(std::numbers::pi / count);
  const double needed = 2.0 * radius;
  if (!(spacing > needed)) {
    c.Fail(field, std::to_string(count) + " " + what + " of radius " + Exact(radius) +
                      " m do not fit on a ring of radius " + Exact(ring) +
                      " m (neighbour spacing " + Approx(spacing) + " m" +
                      (spacing < needed ? " < " : " <= ") + Exact(needed) + " m)");
  }
}

/// Something at `ring` (+ `offset`, if any) with `radius` stays inside the walls at
/// +-`half_extent`: the square arena contains the disc of radius ring + offset + radius.
void CheckInArena(const Checker& c, const char* what, const char* ring_name, double ring,
                  const double* offset, double radius, double half_extent) {
  const double reach = ring + (offset ? *offset : 0.0) + radius;
  if (reach > half_extent + kFitTolerance) {
    std::string sum = std::string(ring_name) + " " + Exact(ring) + " m";
    if (offset) sum += " + offset " + Exact(*offset) + " m";
    sum += " + radius " + Exact(radius) + " m = " + Approx(reach) + " m";
    c.Fail("layout.arena_half_extent_m", std::string(what) + " can leave the arena: " + sum +
                                             " > arena half extent " + Exact(half_extent) + " m");
  }
}

void CheckLayout(const Checker& c, const ScenarioSpec& s) {
  const LayoutSpec& l = s.layout;
  c.NonNegative("layout.robot_ring_radius_m", l.robot_ring_radius_m);
  c.NonNegative("layout.robot_offset_max_m", l.robot_offset_max_m);
  c.NonNegative("layout.object_ring_radius_m", l.object_ring_radius_m);
  c.NonNegative("layout.object_offset_max_m", l.object_offset_max_m);
  c.NonNegative("layout.goal_ring_radius_m", l.goal_ring_radius_m);
  c.Positive("layout.arena_half_extent_m", l.arena_half_extent_m);

  const double robot_radius = s.robots.collision_radius_m;
  const double object_radius = s.objects.radius_m;
  const int num_objects = s.objects.light + s.objects.medium + s.objects.heavy;
  CheckRing(c, "layout.robot_ring_radius_m", "robots", s.robots.count, robot_radius,
            l.robot_ring_radius_m);
  CheckRing(c, "layout.object_ring_radius_m", "objects", num_objects, object_radius,
            l.object_ring_radius_m);
  // With independent ring phases a robot and an object can sit at the same angle, so the
  // rings themselves must be further apart than the two radii.
  const double gap = std::abs(l.object_ring_radius_m - l.robot_ring_radius_m);
  const double contact = robot_radius + object_radius;
  if (!(gap > contact)) {
    c.Fail("layout.object_ring_radius_m",
           "the object ring (radius " + Exact(l.object_ring_radius_m) +
               " m) is too close to the robot ring (radius " + Exact(l.robot_ring_radius_m) +
               " m): robots and objects can overlap (ring gap " + Approx(gap) +
               " m <= robot radius + object radius " + Approx(contact) + " m)");
  }
  const double half = l.arena_half_extent_m;
  CheckInArena(c, "robots", "robot ring", l.robot_ring_radius_m, &l.robot_offset_max_m,
               robot_radius, half);
  CheckInArena(c, "objects", "object ring", l.object_ring_radius_m, &l.object_offset_max_m,
               object_radius, half);
  // Goals are not bodies, but an object delivered onto a goal must fit inside the walls.
  CheckInArena(c, "goals", "goal ring", l.goal_ring_radius_m, nullptr, object_radius, half);
}

/// The explicit initial configuration (model/spec.h, InitialSpec): sizes, classes, arena, overlap.
void CheckInitial(const Checker& c, const ScenarioSpec& s) {
  if (!s.initial) return;
  const InitialSpec& init = *s.initial;
  const int num_objects = s.objects.light + s.objects.medium + s.objects.heavy;
  if (static_cast<int>(init.robots.size()) != s.robots.count) {
    c.Fail("initial.robots", "has " + std::to_string(init.robots.size()) +
                                 " entries but robots.count is " + std::to_string(s.robots.count));
  }
  if (static_cast<int>(init.objects.size()) != num_objects) {
    c.Fail("initial.objects", "has " + std::to_string(init.objects.size()) +
                                  " entries but objects.light + medium + heavy is " +
                                  std::to_string(num_objects));
  }
  const double half = s.layout.arena_half_extent_m;
  const double rr = s.robots.collision_radius_m, ro = s.objects.radius_m;
  struct Body {
    std::string field;
    double x, y, r;
  };
  std::vector<Body> bodies;
  // x_field / y_field: the fields named when x or y is the problem (the larger of |x|, |y| sets
  // how close to a wall the body is).
  auto inside = [&](const std::string& x_field, const std::string& y_field, double x, double y,
                    double r, const char* what) {
    c.Finite(x_field, x);
    c.Finite(y_field, y);
    const double reach = std::max(std::abs(x), std::abs(y)) + r;
    if (!(reach <= half + kFitTolerance)) {
      c.Fail(std::abs(x) >= std::abs(y) ? x_field : y_field,
             std::string(what) + " at (" + Exact(x) + ", " + Exact(y) + ") with radius " +
                 Exact(r) + " m is not inside the walls at +-" + Exact(half) + " m");
    }
  };

  for (std::size_t i = 0; i < init.robots.size(); ++i) {
    const InitialRobot& r = init.robots[i];
    const std::string item = "initial.robots[" + std::to_string(i) + "]";
    inside(item + ".x_m", item + ".y_m", r.x_m, r.y_m, rr, "the robot");
    c.Finite(item + ".theta_rad", r.theta_rad);
    if (!(std::abs(r.theta_rad) <= std::numbers::pi)) {
      c.Fail(item + ".theta_rad", "must be in [-pi, pi]" + Got(r.theta_rad));
    }
    bodies.push_back({item, r.x_m, r.y_m, rr});
  }
  std::array<int, kNumWeightClasses> count{};
  for (std::size_t l = 0; l < init.objects.size(); ++l) {
    const InitialObject& o = init.objects[l];
    const std::string item = "initial.objects[" + std::to_string(l) + "]";
    inside(item + ".x_m", item + ".y_m", o.x_m, o.y_m, ro, "the object");
    inside(item + ".goal_x_m", item + ".goal_y_m", o.goal_x_m, o.goal_y_m, ro,
           "the goal (with the object on it)");
    if (o.weight_class == "light") {
      ++count[0];
    } else if (o.weight_class == "medium") {
      ++count[1];
    } else if (o.weight_class == "heavy") {
      ++count[2];
    } else {
      c.Fail(item + ".class", "must be light, medium or heavy (got '" + o.weight_class + "')");
    }
    bodies.push_back({item, o.x_m, o.y_m, ro});
  }
  const std::array<int, kNumWeightClasses> want = {s.objects.light, s.objects.medium,
                                                   s.objects.heavy};
  constexpr const char* kNames[] = {"light", "medium", "heavy"};
  for (int k = 0; k < kNumWeightClasses; ++k) {
    if (count[k] != want[k]) {
      c.Fail("initial.objects", "has " + std::to_string(count[k]) + " " + kNames[k] +
                                    " objects but objects." + kNames[k] + " is " +
                                    std::to_string(want[k]));
    }
  }
  for (std::size_t a = 0; a < bodies.size(); ++a) {
    for (std::size_t b = a + 1; b < bodies.size(); ++b) {
      const double d = std::hypot(bodies[a].x - bodies[b].x, bodies[a].y - bodies[b].y);
      if (!(d >= bodies[a].r + bodies[b].r)) {
        // The depth too: at 3 digits a 1e-12 m overlap shows equal distances otherwise.
        c.Fail(bodies[b].field, "overlaps " + bodies[a].field + " by " +
                                    Approx(bodies[a].r + bodies[b].r - d) + " m: centres " +
                                    Approx(d) + " m apart, radii sum " +
                                    Approx(bodies[a].r + bodies[b].r) + " m");
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Text fields (the rules are documented next to the fields in model/spec.h).
//
// The text ends up in JSON (results.json, rollout headers; nlohmann::json throws on invalid
// UTF-8, i.e. after the whole run), in terminals and HTML, and the name in output file names.
// Checking here, before anything runs, turns each of those late failures into an error that
// names the field and the offending byte.

constexpr std::size_t kMaxNameBytes = 64;
constexpr std::size_t kMaxDescriptionBytes = 4096;

std::string Hex(unsigned char b) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  return std::string("0x") + kDigits[b >> 4] + kDigits[b & 0xf];
}

std::string CodePoint(char32_t cp) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string hex;
  for (char32_t v = cp; v != 0 || hex.size() < 4; v >>= 4) hex.insert(hex.begin(), kDigits[v & 0xf]);
  return "U+" + hex;
}

/// One decoded UTF-8 sequence: its length in bytes, or 0 and the reason it is malformed.
struct Utf8Char {
  std::size_t length = 0;
  char32_t cp = 0;
  std::string error;
};

/// Decodes the sequence at s[i] by the well-formed byte ranges of Unicode 15, Table 3-7: this
/// rejects overlong forms (C0, C1, E0 80..9F, F0 80..8F), surrogates (ED A0..BF) and code
/// points above U+10FFFF (F4 90..BF, F5..F7; F8..FF never start anything), not only bad
/// continuation bytes.
Utf8Char DecodeUtf8(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char b0 = byte(0);
  if (b0 < 0x80) return {1, b0, ""};
  std::size_t length = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // Allowed range of the second byte.
  if (b0 < 0xC0) return {0, 0, Hex(b0) + " is a continuation byte without a lead byte"};
  if (b0 < 0xC2) return {0, 0, Hex(b0) + " starts an overlong encoding"};
  if (b0 < 0xE0) {
    length = 2;
  } else if (b0 < 0xF0) {
    length = 3;
    if (b0 == 0xE0) lo = 0xA0;
    if (b0 == 0xED) hi = 0x9F;
  } else if (b0 < 0xF5) {
    length = 4;
    if (b0 == 0xF0) lo = 0x90;
    if (b0 == 0xF4) hi = 0x8F;
  } else if (b0 < 0xF8) {
    return {0, 0, Hex(b0) + " never occurs in UTF-8 (it would start a code point above U+10FFFF)"};
  } else {
    return {0, 0, Hex(b0) + " never occurs in UTF-8"};
  }
  char32_t cp = b0 & (length == 2 ? 0x1F : length == 3 ? 0x0F : 0x07);
  for (std::size_t k = 1; k < length; ++k) {
    if (i + k >= s.size()) {
      return {0, 0, "truncated sequence: " + Hex(b0) + " starts " + std::to_string(length) +
                        " bytes, only " + std::to_string(k) + " left"};
    }
    const unsigned char b = byte(k);
    if (b < 0x80 || b > 0xBF) {
      return {0, 0, Hex(b0) + " is followed by " + Hex(b) + ", which is not a continuation byte"};
    }
    if (k == 1 && (b < lo || b > hi)) {
      const char* what = b0 == 0xED ? "encodes a UTF-16 surrogate (U+D800..U+DFFF)"
                         : b0 == 0xF4 ? "encodes a code point above U+10FFFF"
                                      : "is an overlong encoding";
      return {0, 0, Hex(b0) + " " + Hex(b) + " " + what};
    }
    cp = (cp << 6) | (b & 0x3F);
  }
  return {length, cp, ""};
}

std::string ControlName(char32_t cp) {
  switch (cp) {
    case 0x00: return " (NUL)";
    case 0x09: return " (tab)";
    case 0x0A: return " (newline)";
    case 0x0D: return " (carriage return)";
    case 0x1B: return " (escape)";
    case 0x7F: return " (delete)";
    default: return "";
  }
}

/// C0 controls, DEL and the C1 controls U+0080..U+009F.
bool IsControl(char32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }

/// Characters that are safe in a file name on every system we write to (POSIX's portable
/// file name set).
bool IsFileNameChar(char32_t cp) {
  return (cp >= 'a' && cp <= 'z') || (cp >= 'A' && cp <= 'Z') || (cp >= '0' && cp <= '9') ||
         cp == '.' || cp == '_' || cp == '-';
}

struct TextRules {
  std::size_t max_bytes;
  bool allow_newline_and_tab;
  bool file_name;  ///< Only IsFileNameChar, and not starting with '.' or '-'.
};

void CheckText(const Checker& c, const std::string& field, std::string_view text,
               const TextRules& rules) {
  if (text.size() > rules.max_bytes) {
    c.Fail(field, "is " + std::to_string(text.size()) + " bytes long; at most " +
                      std::to_string(rules.max_bytes) + " are allowed");
  }
  for (std::size_t i = 0; i < text.size();) {
    const Utf8Char ch = DecodeUtf8(text, i);
    const std::string at = " at byte " + std::to_string(i);
    if (ch.length == 0) c.Fail(field, "invalid UTF-8" + at + ": " + ch.error);
    const bool allowed_space = rules.allow_newline_and_tab && (ch.cp == '\n' || ch.cp == '\t');
    if (IsControl(ch.cp) && !allowed_space) {
      c.Fail(field, "control character " + CodePoint(ch.cp) + ControlName(ch.cp) + at +
                        (rules.allow_newline_and_tab
                             ? " is not allowed (of the control characters only newline and tab are)"
                             : " is not allowed"));
    }
    if (rules.file_name) {
      const std::string shown = ch.cp < 0x80 ? "'" + std::string(1, static_cast<char>(ch.cp)) + "'"
                                             : CodePoint(ch.cp);
      if (!IsFileNameChar(ch.cp)) {
        c.Fail(field, "character " + shown + at +
                          " is not allowed: the name is part of output file names, so it may "
                          "hold only letters a-z A-Z, digits, '.', '_' and '-'");
      }
      if (i == 0 && (ch.cp == '.' || ch.cp == '-')) {
        c.Fail(field, "must not start with " + shown +
                          " (a hidden file, or a file name that reads as a command-line option)");
      }
    }
    i += ch.length;
  }
}

/// Every text field of the scenario. Called from Validate.
void ValidateText(const Checker& c, const ScenarioSpec& s) {
  CheckText(c, "name", s.name, {kMaxNameBytes, false, true});
  CheckText(c, "description", s.description, {kMaxDescriptionBytes, true, false});
}

}  // namespace

void Validate(const ScenarioSpec& spec) {
  const Checker c(spec);
  if (spec.version != 1) {
    c.Fail("version", "unsupported format version " + std::to_string(spec.version) +
                          "; only version 1 exists");
  }
  if (spec.name.empty()) c.Fail("name", "must be a non-empty string (got '')");
  ValidateText(c, spec);
  CheckRobots(c, spec.robots);
  CheckObjects(c, spec.objects);
  CheckTask(c, spec.task);
  CheckPhysics(c, spec.physics);
  CheckSolverLimits(c, spec);
  CheckRobotsNeeded(c, spec);
  CheckLayout(c, spec);
  CheckInitial(c, spec);
}

}  // namespace model
