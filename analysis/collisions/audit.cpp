#include "analysis/collisions/audit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "analysis/collisions/detail/fcl_world.h"
#include "policy/team_spec.h"

namespace analysis::collisions {

using detail::FclWorld;
using detail::Pose2;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxCrossCheckFindings = 20;
constexpr int kMaxAdvancementSteps = 200;

std::string Where(int env, int episode, int t) {
  return "episode " + std::to_string(episode) + " (env " + std::to_string(env) + "), step " +
         std::to_string(t);
}

double WrapAngle(double a) {
  return std::remainder(a, 2 * M_PI);
}

Pose2 Lerp(const Pose2& p, const Pose2& q, double s) {
  return {p.x + s * (q.x - p.x), p.y + s * (q.y - p.y), p.theta + s * WrapAngle(q.theta - p.theta)};
}

// One pair's intervals in an open episode.
struct PairState {
  int contact = -1;  // index of the open contact event, -2 if dropped, -1 none
  bool in_contact = false;
  int penetration = -1;
  bool penetrating = false;
  bool near_open = false, near_touched = false;
  CollisionEvent near;  // the closest frame so far
  bool outside = false;
  int outside_event = -1;
  /// Robot-object pairs: in contact since the object was the robot's target (a push). Ending a
  /// push is not a collision: the contact stays exempt until the two separate.
  bool held = false;
};

}  // namespace

struct CollisionAuditor::Impl {
  struct Open {
    analysis::trace::EpisodeInfo info;
    std::vector<PairState> pairs;
    int last_t = -1;
    std::vector<Pose2> robots, objects;  // previous frame
    std::vector<int> targets;            // previous frame's, -1: none
    std::vector<double> d;               // previous frame's signed distance per pair
    bool keep_series = false;            // one of the first max_series_episodes episodes
    ClearanceSeries series;
  };

  // The profile (min over episodes per frame), its frames in increasing t.
  void AddToProfile(int t, const std::array<double, kNumPairClasses>& class_min) {
    ClearanceSeries& p = report.profile;
    auto it = std::lower_bound(p.t.begin(), p.t.end(), t);
    const auto k = static_cast<std::size_t>(it - p.t.begin());
    if (it == p.t.end() || *it != t) {
      p.t.insert(it, t);
      for (int c = 0; c < kNumPairClasses; ++c) {
        p.min_clearance_m[c].insert(p.min_clearance_m[c].begin() + static_cast<long>(k), kInf);
      }
    }
    for (int c = 0; c < kNumPairClasses; ++c) {
      p.min_clearance_m[c][k] = std::min(p.min_clearance_m[c][k], class_min[c]);
    }
  }

  const model::Model& model;
  CollisionOptions o;
  int N, M, P, first_wall;
  double dt;
  FclWorld world;
  std::unique_ptr<FclWorld> disc_world;  // box footprint only: the simulator's geometry
  CollisionReport report;
  std::map<std::pair<int, int>, Open> open;
  long long dropped = 0;
  int series_begun = 0;
  bool warned_no_targets = false;
  std::vector<detail::PairDistance> pairs, disc_pairs;

  Impl(const model::Model& m, const CollisionOptions& opt, const detail::WorldGeometry& g)
      : model(m), o(opt), N(m.num_robots), M(m.num_objects), P(N + M + 4), first_wall(N + M),
        dt(m.control_dt_s), world(g) {
    if (g.robot_box) {
      detail::WorldGeometry d = g;
      d.robot_box = false;
      disc_world = std::make_unique<FclWorld>(d);
    }
  }

  std::string Name(int e) const {
    if (e < N) return "robot " + std::to_string(e);
    if (e < first_wall) return "object " + std::to_string(e - N);
    static const char* walls[4] = {"wall +x", "wall -x", "wall +y", "wall -y"};
    return walls[e - first_wall];
  }

  double Radius(int e) const { return e < N ? model.robot_radius_m : model.object_radius_m; }

  PairClass ClassOf(int a, int b) const {
    if (b >= first_wall) return a < N ? PairClass::kRobotWall : PairClass::kObjectWall;
    if (b < N) return PairClass::kRobotRobot;
    return a < N ? PairClass::kRobotObject : PairClass::kObjectObject;
  }

  static EventKind ContactKind(PairClass c) {
    switch (c) {
      case PairClass::kRobotRobot: return EventKind::kRobotRobot;
      case PairClass::kRobotObject: return EventKind::kRobotObject;
      case PairClass::kObjectObject: return EventKind::kObjectObject;
      default: return EventKind::kWall;
    }
  }

  // The simulator's distance: discs against discs and against the arena's edges.
  double SimDistance(int a, int b, const std::vector<Pose2>& r, const std::vector<Pose2>& ob) const {
    const Pose2& pa = a < N ? r[a] : ob[a - N];
    if (b >= first_wall) {
      const double h = model.arena_half_extent_m;
      const double c[4] = {h - pa.x, h + pa.x, h - pa.y, h + pa.y};
      return c[b - first_wall] - Radius(a);
    }
    const Pose2& pb = b < N ? r[b] : ob[b - N];
    return std::hypot(pb.x - pa.x, pb.y - pa.y) - Radius(a) - Radius(b);
  }

  // Closing speed (m/s) along the line of centres, or towards the wall.
  double ClosingSpeed(int a, int b, const analysis::trace::StepRecord& s) const {
    const auto vel = [&](int e) -> std::pair<double, double> {
      if (e < N) return {s.robots[e].vx, s.robots[e].vy};
      return {s.objects[e - N].vx, s.objects[e - N].vy};
    };
    const auto pos = [&](int e) -> std::pair<double, double> {
      if (e < N) return {s.robots[e].x, s.robots[e].y};
      return {s.objects[e - N].x, s.objects[e - N].y};
    };
    const auto [vax, vay] = vel(a);
    if (b >= first_wall) {
      const double v[4] = {vax, -vax, vay, -vay};
      return v[b - first_wall];
    }
    const auto [vbx, vby] = vel(b);
    const auto [ax, ay] = pos(a);
    const auto [bx, by] = pos(b);
    const double n = std::hypot(bx - ax, by - ay);
    if (n < 1e-12) return std::hypot(vax - vbx, vay - vby);
    return ((vax - vbx) * (bx - ax) + (vay - vby) * (by - ay)) / n;
  }

  int AddEvent(const CollisionEvent& e) {
    ++report.summary.events[static_cast<int>(e.kind)];
    ++report.summary.by_severity[static_cast<int>(e.severity)];
    if (static_cast<int>(report.events.size()) >= o.max_events) {
      ++dropped;
      return -2;
    }
    report.events.push_back(e);
    return static_cast<int>(report.events.size()) - 1;
  }

  CollisionEvent MakeEvent(EventKind kind, Severity sev, const Open& ep, int t, int a, int b) const {
    CollisionEvent e;
    e.kind = kind;
    e.severity = sev;
    e.episode = ep.info.episode;
    e.env = ep.info.env;
    e.t = t;
    e.time_s = t * dt;
    e.a = Name(a);
    e.b = Name(b);
    return e;
  }

  void FlushNear(PairState& st) {
    if (st.near_open && !st.near_touched) AddEvent(st.near);
    st.near_open = st.near_touched = false;
  }

  void Validate(const Open& ep, int env, int episode, const analysis::trace::StepRecord& s) const {
    const std::string where = Where(env, episode, s.t);
    if (static_cast<int>(s.robots.size()) != N || static_cast<int>(s.objects.size()) != M) {
      throw std::invalid_argument(where + ": " + std::to_string(s.robots.size()) + " robots and " +
                                  std::to_string(s.objects.size()) + " objects, the scenario has " +
                                  std::to_string(N) + " and " + std::to_string(M));
    }
    if (!s.internals.empty() && static_cast<int>(s.internals.size()) != N) {
      throw std::invalid_argument(where + ": internals for " + std::to_string(s.internals.size()) +
                                  " robots, the scenario has " + std::to_string(N));
    }
    if (s.t <= ep.last_t) {
      throw std::invalid_argument(where + ": t = " + std::to_string(s.t) +
                                  " does not increase (previous record: t = " +
                                  std::to_string(ep.last_t) + ")");
    }
    const auto finite = [&](const std::string& who, double x, double y, double th, double vx,
                            double vy) {
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(th) || !std::isfinite(vx) ||
          !std::isfinite(vy)) {
        throw std::invalid_argument(where + ": " + who + " has a non-finite pose or velocity (x = " +
                                    std::to_string(x) + ", y = " + std::to_string(y) + ")");
      }
    };
    for (int i = 0; i < N; ++i) {
      const analysis::trace::RobotFrame& r = s.robots[i];
      finite(Name(i), r.x, r.y, r.theta, r.vx, r.vy);
    }
    for (int l = 0; l < M; ++l) {
      const analysis::trace::ObjectFrame& b = s.objects[l];
      finite(Name(N + l), b.x, b.y, b.theta, b.vx, b.vy);
    }
    for (int i = 0; i < static_cast<int>(s.internals.size()); ++i) {
      const int target = s.internals[i].target;
      if (target < -1 || target >= M) {
        throw std::invalid_argument(where + ": robot " + std::to_string(i) + " has target " +
                                    std::to_string(target) + ", not in [-1, " + std::to_string(M) +
                                    ")");
      }
    }
  }

  void CompareWithSim(const Open& ep, int t, const std::vector<detail::PairDistance>& ps,
                  const std::vector<Pose2>& r, const std::vector<Pose2>& ob) {
    collisions::CrossCheck& c = report.cross_check;
    for (const detail::PairDistance& p : ps) {
      if (!p.ok) continue;
      const double sim_d = SimDistance(p.a, p.b, r, ob);
      const double diff = std::abs(sim_d - p.distance);
      ++c.pairs;
      c.max_abs_diff_m = std::max(c.max_abs_diff_m, diff);
      if (diff > c.tolerance_m) {
        ++c.over_tolerance;
        if (static_cast<int>(c.findings.size()) < kMaxCrossCheckFindings) {
          const Pose2& pa = p.a < N ? r[p.a] : ob[p.a - N];
          char buf[256];
          std::snprintf(buf, sizeof buf,
                        ": simulator %.9g m, FCL %.9g m (|diff| %.3g m); %s at (%.9g, %.9g, %.9g)",
                        sim_d, p.distance, diff, Name(p.a).c_str(), pa.x, pa.y, pa.theta);
          std::string msg = Where(ep.info.env, ep.info.episode, t) + ": " + Name(p.a) + " / " +
                            Name(p.b) + buf;
          if (p.b < first_wall) {
            const Pose2& pb = p.b < N ? r[p.b] : ob[p.b - N];
            std::snprintf(buf, sizeof buf, ", %s at (%.9g, %.9g, %.9g)", Name(p.b).c_str(), pb.x,
                          pb.y, pb.theta);
            msg += buf;
          }
          c.findings.push_back(std::move(msg));
        }
      }
    }
  }

  void FclError(const Open& ep, int t, int a, int b, const std::string& what) {
    if (static_cast<int>(report.fcl_errors.size()) < o.max_events) {
      report.fcl_errors.push_back({ep.info.episode, t, Name(a), Name(b), what});
    }
  }

  // Conservative advancement of pair (a, b) from the previous frame (s = 0) to this one (s = 1):
  // each step advances by the distance over a bound on how fast the two shapes can approach
  // (|translation| plus, for a turning box, |rotation| times its bounding radius), which can
  // never step over a contact. Returns s at contact (distance <= tolerance) or a value > 1.
  double Advance(FclWorld& w, int a, const Pose2& a0, const Pose2& a1, int b, const Pose2& b0,
                 const Pose2& b1) {
    const auto motion = [&](int e, const Pose2& p, const Pose2& q) {
      double m = std::hypot(q.x - p.x, q.y - p.y);
      if (e < N && o.footprint == Footprint::kBox) {
        m += std::abs(WrapAngle(q.theta - p.theta)) * w.bounding_radius(e);
      }
      return m;
    };
    const double mu = motion(a, a0, a1) + motion(b, b0, b1);
    if (mu <= 0) return 2;
    // Centre distance minus bounding radii bounds the true distance from below.
    const double lb0 = std::hypot(b0.x - a0.x, b0.y - a0.y) - w.bounding_radius(a) - w.bounding_radius(b);
    if (lb0 - mu > o.contact_tolerance_m) return 2;
    double s = 0;
    for (int k = 0; k < kMaxAdvancementSteps && s <= 1; ++k) {
      const double d = w.DistanceAt(a, Lerp(a0, a1, s), b, Lerp(b0, b1, s));
      ++report.summary.ccd_queries;
      if (d <= o.contact_tolerance_m) return s;
      s += d / mu;
    }
    return 2;
  }

  void Frame(Open& ep, int env, const analysis::trace::StepRecord& s);
};

void CollisionAuditor::Impl::Frame(Open& ep, int env, const analysis::trace::StepRecord& s) {
  const int t = s.t;
  std::vector<Pose2> r(N), ob(M);
  for (int i = 0; i < N; ++i) r[i] = {s.robots[i].x, s.robots[i].y, s.robots[i].theta};
  for (int l = 0; l < M; ++l) ob[l] = {s.objects[l].x, s.objects[l].y, s.objects[l].theta};
  std::vector<int> targets(N, -1);
  if (s.internals.empty()) {
    if (!warned_no_targets) {
      report.warnings.push_back(Where(env, ep.info.episode, t) +
                                ": no robot targets recorded: every robot-object contact counts");
      warned_no_targets = true;
    }
  } else {
    for (int i = 0; i < N; ++i) targets[i] = s.internals[i].target;
  }
  const bool has_prev = ep.last_t >= 0;
  const auto is_target = [&](int a, int b) {
    if (a >= N || b < N || b >= first_wall) return false;
    const int l = b - N;
    return targets[a] == l || (has_prev && ep.targets[a] == l);
  };

  // Per frame: broadphase, narrowphase, and the cross-check on the disc geometry.
  world.SetPoses(r, ob);
  world.QueryPairs(o.broadphase_margin_m, pairs);
  std::vector<double> d(static_cast<std::size_t>(P) * P, kInf);
  for (const detail::PairDistance& p : pairs) {
    if (!p.ok) {
      FclError(ep, t, p.a, p.b, p.error);
      if (disc_world) continue;  // no analytic stand-in for the box
      d[p.a * P + p.b] = SimDistance(p.a, p.b, r, ob);
      continue;
    }
    ++report.summary.pair_queries;
    d[p.a * P + p.b] = p.distance;
  }
  if (disc_world) {
    disc_world->SetPoses(r, ob);
    disc_world->QueryPairs(o.broadphase_margin_m, disc_pairs);
    for (const detail::PairDistance& p : disc_pairs) {
      if (!p.ok) FclError(ep, t, p.a, p.b, p.error + " (disc geometry)");
    }
    CompareWithSim(ep, t, disc_pairs, r, ob);
  } else {
    CompareWithSim(ep, t, pairs, r, ob);
  }

  std::array<double, kNumPairClasses> class_min;
  class_min.fill(kInf);
  for (int a = 0; a < first_wall; ++a) {
    for (int b = a + 1; b < P; ++b) {
      const double dist = d[a * P + b];
      const PairClass cls = ClassOf(a, b);
      PairState& st = ep.pairs[a * P + b];
      const bool touching = dist <= o.contact_tolerance_m;
      const bool target = is_target(a, b);
      if (target) st.held = touching;
      if (target || (st.held && touching)) {  // pushing (or ending a push): no event, no clearance
        st.in_contact = st.penetrating = false;
        st.near_open = st.near_touched = false;
        continue;
      }
      st.held = false;
      class_min[static_cast<int>(cls)] = std::min(class_min[static_cast<int>(cls)], dist);
      const double depth = std::max(0.0, -dist);
      // Contact and penetration intervals: an event at the first frame of the interval, its
      // depth the deepest and its end the last frame of the interval.
      const auto interval = [&](bool active, bool& open, auto& index, EventKind kind, Severity severity) {
        if (!active) {
          open = false;
        } else if (!open) {
          CollisionEvent e = MakeEvent(kind, severity, ep, t, a, b);
          e.depth_m = depth;
          e.end_t = t;
          e.relative_speed_mps = ClosingSpeed(a, b, s);
          index = AddEvent(e);
          open = true;
        } else if (index >= 0) {
          CollisionEvent& e = report.events[index];
          e.depth_m = std::max(e.depth_m, depth);
          e.end_t = t;
        }
      };
      interval(dist <= o.contact_tolerance_m, st.in_contact, st.contact, ContactKind(cls), Severity::kWarning);
      interval(depth > o.penetration_tolerance_m, st.penetrating, st.penetration, EventKind::kPenetration,
               Severity::kCritical);
      // Near misses: intervals within near_miss_m that never touched, between bodies.
      if (b < first_wall) {
        if (dist <= o.near_miss_m) {
          if (!st.near_open) {
            st.near_open = true;
            st.near_touched = false;
            st.near = MakeEvent(EventKind::kNearMiss, Severity::kInfo, ep, t, a, b);
            st.near.clearance_m = kInf;
          }
          if (dist <= o.contact_tolerance_m) {
            st.near_touched = true;
          } else if (dist < st.near.clearance_m) {
            st.near.t = t;
            st.near.time_s = t * dt;
            st.near.clearance_m = dist;
            st.near.relative_speed_mps = ClosingSpeed(a, b, s);
          }
        } else {
          FlushNear(st);
        }
      }
    }
  }
  // Outside the arena: a centre beyond a wall's inner face.
  const double h = model.arena_half_extent_m;
  for (int e = 0; e < first_wall; ++e) {
    const Pose2& p = e < N ? r[e] : ob[e - N];
    const double beyond[4] = {p.x - h, -p.x - h, p.y - h, -p.y - h};
    for (int k = 0; k < 4; ++k) {
      PairState& st = ep.pairs[e * P + first_wall + k];
      if (beyond[k] > 0) {
        if (!st.outside) {
          CollisionEvent ev = MakeEvent(EventKind::kOutsideArena, Severity::kCritical, ep, t, e,
                                        first_wall + k);
          ev.depth_m = beyond[k];
          ev.end_t = t;
          ev.relative_speed_mps = ClosingSpeed(e, first_wall + k, s);
          st.outside_event = AddEvent(ev);
          st.outside = true;
        } else if (st.outside_event >= 0) {
          CollisionEvent& ev = report.events[st.outside_event];
          ev.depth_m = std::max(ev.depth_m, beyond[k]);
          ev.end_t = t;
        }
      } else {
        st.outside = false;
      }
    }
  }
  // Between frames: contacts of bodies that neither frame shows.
  if (o.ccd && has_prev) {
    const double span_s = (t - ep.last_t) * dt;
    for (int a = 0; a < first_wall; ++a) {
      for (int b = a + 1; b < first_wall; ++b) {
        if (is_target(a, b)) continue;
        if (d[a * P + b] <= o.contact_tolerance_m || ep.d[a * P + b] <= o.contact_tolerance_m) continue;
        const Pose2& a0 = a < N ? ep.robots[a] : ep.objects[a - N];
        const Pose2& a1 = a < N ? r[a] : ob[a - N];
        const Pose2& b0 = b < N ? ep.robots[b] : ep.objects[b - N];
        const Pose2& b1 = b < N ? r[b] : ob[b - N];
        double toi = 2;
        try {
          toi = Advance(world, a, a0, a1, b, b0, b1);
        } catch (const std::exception& ex) {
          FclError(ep, t, a, b, std::string(ex.what()) + " (continuous collision)");
        }
        if (toi > 1) continue;
        CollisionEvent e = MakeEvent(EventKind::kTunnelling, Severity::kCritical, ep, t, a, b);
        e.time_s = (ep.last_t + toi * (t - ep.last_t)) * dt;
        const Pose2 pa = Lerp(a0, a1, toi), pb = Lerp(b0, b1, toi);
        const double nx = pb.x - pa.x, ny = pb.y - pa.y, n = std::hypot(nx, ny);
        const double vx = ((a1.x - a0.x) - (b1.x - b0.x)) / span_s;
        const double vy = ((a1.y - a0.y) - (b1.y - b0.y)) / span_s;
        e.relative_speed_mps = n > 1e-12 ? (vx * nx + vy * ny) / n : std::hypot(vx, vy);
        AddEvent(e);
      }
    }
  }
  if (ep.keep_series) {
    ep.series.t.push_back(t);
    for (int c = 0; c < kNumPairClasses; ++c) ep.series.min_clearance_m[c].push_back(class_min[c]);
  }
  AddToProfile(t, class_min);
  ep.last_t = t;
  ep.robots = std::move(r);
  ep.objects = std::move(ob);
  ep.targets = std::move(targets);
  ep.d = std::move(d);
  ++report.summary.frames;
}

namespace {

void CheckOptions(const CollisionOptions& o) {
  const auto bad = [](const std::string& field, double v, const std::string& why) {
    throw std::invalid_argument("collision options: " + field + " = " + std::to_string(v) + ": " + why);
  };
  if (!(o.contact_tolerance_m >= 0)) bad("contact_tolerance_m", o.contact_tolerance_m, "must be >= 0");
  if (!(o.penetration_tolerance_m >= 0)) {
    bad("penetration_tolerance_m", o.penetration_tolerance_m, "must be >= 0");
  }
  if (!(o.near_miss_m >= o.contact_tolerance_m)) {
    bad("near_miss_m", o.near_miss_m, "must be >= contact_tolerance_m");
  }
  if (!(o.broadphase_margin_m >= o.near_miss_m) || !std::isfinite(o.broadphase_margin_m)) {
    bad("broadphase_margin_m", o.broadphase_margin_m, "must be finite and >= near_miss_m");
  }
  if (o.max_events < 0) bad("max_events", o.max_events, "must be >= 0");
  if (o.max_series_episodes < 0) bad("max_series_episodes", o.max_series_episodes, "must be >= 0");
}

detail::WorldGeometry Geometry(const model::Model& m, const CollisionOptions& o) {
  detail::WorldGeometry g;
  g.robots = m.num_robots;
  g.objects = m.num_objects;
  g.robot_radius_m = m.robot_radius_m;
  g.object_radius_m = m.object_radius_m;
  g.robot_box = o.footprint == Footprint::kBox;
  g.box_length_m = m.spec.robots.footprint_length_m;
  g.box_width_m = m.spec.robots.footprint_width_m;
  g.arena_half_extent_m = m.arena_half_extent_m;
  return g;
}

}  // namespace

CollisionAuditor::CollisionAuditor(CollisionOptions options) : options_(options) {
  CheckOptions(options_);
}

CollisionAuditor::~CollisionAuditor() = default;

void CollisionAuditor::BeginTrace(const trace::RolloutHeader& header, const model::Model& model,
                                  const std::string& source) {
  impl_ = std::make_unique<Impl>(model, options_, Geometry(model, options_));
  CollisionReport& r = impl_->report;
  r.scenario = model.spec.name;
  r.team = policy::Describe(header.team);
  r.source = source;
  r.footprint = options_.footprint;
  r.options = options_;
  r.summary.min_clearance_m.fill(kInf);
  has_result_ = false;
}

CollisionAuditor::Impl& CollisionAuditor::Active(const char* what) {
  if (!impl_) throw std::logic_error(std::string("CollisionAuditor::") + what + " outside a trace");
  return *impl_;
}

void CollisionAuditor::BeginEpisode(const analysis::trace::EpisodeInfo& info, std::int64_t) {
  Impl& w = Active("BeginEpisode");
  if (w.open.count({info.env, info.episode})) {
    throw std::invalid_argument("episode " + std::to_string(info.episode) + " (env " +
                                std::to_string(info.env) + "): begun twice");
  }
  Impl::Open ep;
  ep.info = info;
  ep.pairs.resize(static_cast<std::size_t>(w.P) * w.P);
  ep.keep_series = w.series_begun < w.o.max_series_episodes;
  w.series_begun += ep.keep_series;
  ep.series.episode = info.episode;
  ep.series.env = info.env;
  w.open[{info.env, info.episode}] = std::move(ep);
}

void CollisionAuditor::Step(int env, int episode, const analysis::trace::StepRecord& step,
                            std::int64_t) {
  Impl& w = Active("Step");
  const auto it = w.open.find({env, episode});
  if (it == w.open.end()) {
    throw std::invalid_argument(Where(env, episode, step.t) + ": step of an episode never begun");
  }
  w.Validate(it->second, env, episode, step);
  w.Frame(it->second, env, step);
}

void CollisionAuditor::EndEpisode(int env, int episode, int, std::int64_t) {
  Impl& w = Active("EndEpisode");
  const auto it = w.open.find({env, episode});
  if (it == w.open.end()) {
    throw std::invalid_argument("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                "): ended but never begun");
  }
  for (PairState& st : it->second.pairs) w.FlushNear(st);
  if (it->second.keep_series) w.report.series.push_back(std::move(it->second.series));
  ++w.report.summary.episodes;
  w.open.erase(it);
}

void CollisionAuditor::EndTrace(const trace::TraceEnd& end) {
  Impl& w = Active("EndTrace");
  while (!w.open.empty()) {
    const auto [env, episode] = w.open.begin()->first;
    w.report.warnings.push_back("episode " + std::to_string(episode) + " (env " + std::to_string(env) +
                                ") incomplete: audited up to its last record");
    EndEpisode(env, episode, 0, 0);
  }
  CollisionReport& r = w.report;
  r.warnings.insert(r.warnings.begin(), end.warnings.begin(), end.warnings.end());
  r.error = end.error;
  if (w.dropped > 0) {
    r.warnings.push_back(std::to_string(w.dropped) + " events beyond max_events = " +
                         std::to_string(w.o.max_events) + " not kept (counted in the summary)");
  }
  if (r.summary.episodes > static_cast<int>(r.series.size())) {
    r.warnings.push_back("clearance series kept for the first " + std::to_string(r.series.size()) +
                         " of " + std::to_string(r.summary.episodes) +
                         " episodes (max_series_episodes); the profile and the summary cover all");
  }
  std::stable_sort(r.events.begin(), r.events.end(), [](const CollisionEvent& a, const CollisionEvent& b) {
    if (a.episode != b.episode) return a.episode < b.episode;
    return a.time_s < b.time_s;
  });
  std::stable_sort(r.series.begin(), r.series.end(),
                   [](const ClearanceSeries& a, const ClearanceSeries& b) { return a.episode < b.episode; });
  r.summary.min_clearance_m.fill(kInf);
  for (int c = 0; c < kNumPairClasses; ++c) {
    for (double v : r.profile.min_clearance_m[c]) {
      r.summary.min_clearance_m[c] = std::min(r.summary.min_clearance_m[c], v);
    }
  }
  result_ = std::move(r);
  has_result_ = true;
  impl_.reset();
}

const CollisionReport& CollisionAuditor::Result() const {
  if (!has_result_) throw std::logic_error("CollisionAuditor::Result before a trace ended");
  return result_;
}

}  // namespace analysis::collisions
