// RolloutReader, ReadRollout and ReadRolloutFile (format: analysis/trace/format.md).
//
// Input is treated as hostile: lines are length-capped while they are read (never getline into
// an unbounded string), bracket depth is checked before nlohmann builds a document, every array
// size is checked against the header before anything is sized from it, and every exception from
// below (nlohmann, allocation, the stream) leaves as a RolloutError.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "analysis/trace/columns.h"
#include "analysis/trace/jsonl.h"

namespace analysis::trace {
namespace {

using json = nlohmann::json;
using Key = std::pair<int, int>;  // (env, episode)

constexpr std::size_t kReadChunkBytes = std::size_t{64} << 10;
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();


std::string KeyName(int env, int episode) {
  return "env=" + std::to_string(env) + " episode=" + std::to_string(episode);
}

// nlohmann messages start with "[json.exception.parse_error.101] parse error at line 1, column
// 7: ..."; the line is always 1 here (one record per line), and the token it quotes can be as
// long as the line, so keep the column onwards and cap the length.
std::string DescribeJsonError(const json::exception& e) {
  std::string m = e.what();
  if (const auto pos = m.find("column "); pos != std::string::npos) {
    m = "at " + m.substr(pos);
  } else if (const auto close = m.find("] "); close != std::string::npos) {
    m = m.substr(close + 2);
  }
  constexpr std::size_t kMaxLen = 200;
  if (m.size() > kMaxLen) m = m.substr(0, kMaxLen) + "...";
  return m;
}

// Type of a value for error messages; a short string is quoted so that "NaN" vs "nan" shows.
std::string Describe(const json& v) {
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    if (s.size() <= 24) return "string " + v.dump();
    return "a string of " + std::to_string(s.size()) + " bytes";
  }
  if (v.is_number_float()) return "float";
  if (v.is_number()) return "integer";
  return v.type_name();
}

// Checks the bracket depth of a line without building anything, so that "[[[[..." is rejected
// in O(length) before nlohmann turns it into one heap node per level.
bool DepthWithin(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

// A field path such as robots[3][4] (vy), formatted only when an error message needs it: the
// success path reads millions of numbers and must not build a string for each.
struct Path {
  Path(const char* b) : base(b) {}  // NOLINT(google-explicit-constructor): plain field names.
  Path(const char* b, std::size_t i, const char* s = "", std::size_t j = kNone,
       const char* col = nullptr)
      : base(b), index(i), sub(s), sub_index(j), column(col) {}

  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  const char* base;
  std::size_t index = kNone;
  const char* sub = "";
  std::size_t sub_index = kNone;
  const char* column = nullptr;

  std::string str() const {
    std::string s = base;
    if (index != kNone) s += "[" + std::to_string(index) + "]";
    s += sub;
    if (sub_index != kNone) s += "[" + std::to_string(sub_index) + "]";
    if (column != nullptr) s += std::string(" (") + column + ")";
    return s;
  }
};

// Decodes the fields of one record; every failure names the record type and the field.
class Fields {
 public:
  Fields(const std::string& source, std::int64_t line, const char* record)
      : source_(source), line_(line), record_(record) {}
  /// The same line, another record name (a nested object such as "header.team").
  Fields(const Fields& other, const char* record)
      : source_(other.source_), line_(other.line_), record_(record) {}

  [[noreturn]] void Fail(const std::string& reason) const {
    throw RolloutError(source_, line_, std::string(record_) + ": " + reason);
  }
  [[noreturn]] void FailField(const Path& field, const std::string& reason) const {
    Fail("field \"" + field.str() + "\": " + reason);
  }

  const json& Get(const json& obj, const char* name) const {
    const auto it = obj.find(name);
    if (it == obj.end()) Fail(std::string("missing field \"") + name + "\"");
    return *it;
  }

  std::int64_t AsInt(const json& v, const Path& field, std::int64_t lo, std::int64_t hi) const {
    std::int64_t x = 0;
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi))
        FailField(field, OutOfRange(std::to_string(u), lo, hi));
      x = static_cast<std::int64_t>(u);
    } else if (v.is_number_integer()) {
      x = v.get<std::int64_t>();
    } else {
      FailField(field, "expected an integer, got " + Describe(v));
    }
    if (x < lo || x > hi) FailField(field, OutOfRange(std::to_string(x), lo, hi));
    return x;
  }
  int Int(const json& obj, const char* name, std::int64_t lo, std::int64_t hi) const {
    return static_cast<int>(AsInt(Get(obj, name), name, lo, hi));
  }

  std::uint64_t U64(const json& obj, const char* name) const {
    const json& v = Get(obj, name);
    if (v.is_number_unsigned()) return v.get<std::uint64_t>();
    if (v.is_number_integer()) FailField(name, "expected an unsigned 64-bit integer, got negative");
    FailField(name, "expected an unsigned 64-bit integer, got " + Describe(v));
  }

  // Any JSON number, or one of the strings that encode non-finite values (read back as such:
  // a NaN that a simulator produced must reach the monitors).
  double AsDouble(const json& v, const Path& field) const {
    if (v.is_number_float()) return v.get<double>();
    if (v.is_number_unsigned()) return static_cast<double>(v.get<std::uint64_t>());
    if (v.is_number_integer()) return static_cast<double>(v.get<std::int64_t>());
    if (v.is_string()) {
      const auto& s = v.get_ref<const std::string&>();
      if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
      if (s == "inf") return std::numeric_limits<double>::infinity();
      if (s == "-inf") return -std::numeric_limits<double>::infinity();
    }
    FailField(field, "expected a number or \"nan\", \"inf\", \"-inf\", got " + Describe(v));
  }
  double Double(const json& obj, const char* name) const { return AsDouble(Get(obj, name), name); }

  // A nested object field (null is "expected an object" here; callers that allow null check it
  // first).
  const json& Object(const json& obj, const char* name) const {
    const json& v = Get(obj, name);
    if (!v.is_object()) FailField(name, "expected an object, got " + Describe(v));
    return v;
  }
  bool Bool(const json& obj, const char* name) const {
    const json& v = Get(obj, name);
    if (!v.is_boolean()) FailField(name, "expected true or false, got " + Describe(v));
    return v.get<bool>();
  }

  std::string AsString(const json& v, const Path& field) const {
    if (!v.is_string()) FailField(field, "expected a string, got " + Describe(v));
    return v.get<std::string>();
  }
  std::string String(const json& obj, const char* name) const {
    return AsString(Get(obj, name), name);
  }

  // An array of exactly `want` entries; `what_want` says where `want` comes from.
  const json::array_t& Array(const json& v, const Path& field, std::size_t want,
                             const char* what_want) const {
    const json::array_t& a = AnyArray(v, field);
    if (a.size() != want) {
      FailField(field, "has " + std::to_string(a.size()) + " entries, expected " +
                           std::to_string(want) + " (" + what_want + ")");
    }
    return a;
  }
  const json::array_t& AnyArray(const json& v, const Path& field) const {
    if (!v.is_array()) FailField(field, "expected an array, got " + Describe(v));
    return v.get_ref<const json::array_t&>();
  }

 private:
  static std::string OutOfRange(const std::string& x, std::int64_t lo, std::int64_t hi) {
    return x + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }

  const std::string& source_;
  std::int64_t line_;
  const char* record_;
};

}  // namespace

struct RolloutReader::Impl {
  struct EpisodeState {
    int env = 0;
    int episode = 0;
    std::int64_t start_line = 0;
    std::int64_t last_step_line = 0;
    int last_t = -1;
    int count = 0;
    bool ended = false;
    std::int64_t end_line = 0;
  };

  std::streambuf* in = nullptr;
  std::string source;
  RolloutReaderOptions options;
  RolloutHeader header;

  // Bytes read from the stream: [pos, size) are not yet returned; [pos, scanned) are known to
  // hold no '\n'.
  std::string data;
  std::size_t pos = 0;
  std::size_t scanned = 0;
  std::int64_t line = 0;  // Complete lines consumed.

  std::map<Key, int> ordinal;  // (env, episode) -> index into `episodes`.
  std::vector<EpisodeState> episodes;

  // Next complete line (without '\n'), valid until the next call; false if none is buffered and
  // the stream has no more bytes for now.
  bool ReadLine(std::string_view* out) {
    for (;;) {
      const void* nl = std::memchr(data.data() + scanned, '\n', data.size() - scanned);
      if (nl != nullptr) {
        const std::size_t end = static_cast<const char*>(nl) - data.data();
        CheckLength(end - pos);
        *out = std::string_view(data).substr(pos, end - pos);
        pos = end + 1;
        scanned = pos;
        ++line;
        return true;
      }
      scanned = data.size();
      CheckLength(data.size() - pos);
      if (pos > 0) {  // Drop returned lines before growing the buffer.
        data.erase(0, pos);
        scanned -= pos;
        pos = 0;
      }
      const std::size_t old = data.size();
      data.resize(old + kReadChunkBytes);
      const std::streamsize n = in->sgetn(data.data() + old, kReadChunkBytes);
      data.resize(old + static_cast<std::size_t>(n > 0 ? n : 0));
      if (n <= 0) return false;
    }
  }

  void CheckLength(std::size_t n) const {
    if (n > options.max_line_bytes) {
      throw RolloutError(
          source, line + 1,
          "line longer than the limit of " + std::to_string(options.max_line_bytes) + " bytes");
    }
  }

  json Parse(std::string_view text) const {
    if (text.find_first_not_of(" \t\r") == std::string_view::npos) {
      throw RolloutError(source, line, "blank line (every line must hold one JSON record)");
    }
    if (!DepthWithin(text, options.max_nesting_depth)) {
      throw RolloutError(
          source, line,
          "nesting deeper than " + std::to_string(options.max_nesting_depth) + " levels");
    }
    json j;
    try {
      j = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
      throw RolloutError(source, line, "invalid JSON " + DescribeJsonError(e));
    }
    if (!j.is_object()) {
      throw RolloutError(source, line, std::string("expected a JSON object, got ") + j.type_name());
    }
    return j;
  }

  static std::string Type(const json& j, const Fields& f) {
    const auto it = j.find("type");
    if (it == j.end()) f.Fail("missing field \"type\"");
    if (!it->is_string()) f.FailField("type", "expected a string, got " + Describe(*it));
    return it->get<std::string>();
  }

  void ReadHeader() {
    std::string_view text;
    if (!ReadLine(&text)) {
      if (data.size() > pos) {
        throw RolloutError(source, 1, "truncated: header line incomplete (no '\\n'), no header");
      }
      throw RolloutError(source, 1, "empty file, no header");
    }
    const json j = Parse(text);
    Fields f(source, line, "header");
    const std::string type = Type(j, f);
    if (type != "header") {
      throw RolloutError(
          source, line, "header missing: the first record has type \"" + type.substr(0, 64) + "\"");
    }
    const std::string format = f.String(j, "format");
    if (format != kRolloutFormatName) {
      f.FailField("format", "expected \"" + std::string(kRolloutFormatName) + "\", got \"" +
                                format.substr(0, 64) + "\"");
    }
    // The version is checked before any other field: another version may lay them out
    // differently, and "unsupported version" is the useful message then.
    const json& version = f.Get(j, "version");
    if (!version.is_number_integer() || version < kOldestReadableRolloutVersion ||
        version > kRolloutFormatVersion) {
      const std::string got = version.is_number() ? version.dump() : Describe(version);
      f.FailField("version", "unsupported version " + got + " (this reader supports versions " +
                                 std::to_string(kOldestReadableRolloutVersion) + " to " +
                                 std::to_string(kRolloutFormatVersion) + ")");
    }
    RolloutHeader& h = header;
    h.version = version.get<int>();
    h.scenario_name = f.String(j, "scenario_name");
    h.scenario_yaml = f.String(j, "scenario_yaml");
    h.seed = f.U64(j, "seed");
    if (h.version == 1) {
      // Version 1 recorded the team's name, the run seed and the priority variant only.
      h.team = policy::TeamSpec{};
      h.team.name = f.String(j, "team");
      h.team.seed = h.seed;
      h.team_priority = RecordedPriority{};
      const std::string variant = f.String(j, "priority_variant");
      if (!variant.empty()) {
        h.team.priority.variant = ReadVariant(variant, f, "priority_variant");
        h.team_priority.layer = true;
      }
      h.producer = sim::Provenance{};
    } else {
      ReadTeam(f.Object(j, "team"), Fields(source, line, "header.team"), &h.team, &h.team_priority);
      const json& p = f.Object(j, "producer");
      const Fields fp(source, line, "header.producer");
      h.producer.tool = fp.String(p, "tool");
      h.producer.commit = fp.String(p, "commit");
      h.producer.build_type = fp.String(p, "build_type");
      h.producer.cpu = fp.String(p, "cpu");
    }
    h.num_robots = f.Int(j, "num_robots", 0, kMaxRolloutRobots);
    h.num_objects = f.Int(j, "num_objects", 0, kMaxRolloutObjects);
    h.control_period_s = f.Double(j, "control_period_s");
    h.goal_radius_m = f.Double(j, "goal_radius_m");
    h.robot_radius_m = f.Double(j, "robot_radius_m");
    h.object_radius_m = f.Double(j, "object_radius_m");
    h.arena_half_extent_m = f.Double(j, "arena_half_extent_m");
  }

  static policy::PriorityVariant ReadVariant(const std::string& text, const Fields& f,
                                             const char* field) {
    try {
      return policy::ParsePriorityVariant(text);
    } catch (const std::invalid_argument&) {
      f.FailField(field, "expected \"paper\" or \"projected\", got \"" + text.substr(0, 64) + "\"");
    }
  }

  static void ReadTeam(const json& j, const Fields& f, policy::TeamSpec* team,
                       RecordedPriority* recorded) {
    *team = policy::TeamSpec{};
    *recorded = RecordedPriority{};
    team->name = f.String(j, "name");
    team->seed = f.U64(j, "seed");
    team->policy_file = f.String(j, "policy_file");
    if (const auto sh = j.find("shield"); sh != j.end() && !sh->is_null()) {
      const json& obj = f.Object(j, "shield");
      const Fields fs(f, "header.team.shield");
      policy::ShieldConfig& c = team->shield;
      c.enabled = true;
      c.sensing_radius_m = fs.Double(obj, "sensing_radius_m");
      c.gamma = fs.Double(obj, "gamma");
      c.clearance_robot_m = fs.Double(obj, "clearance_robot_m");
      c.clearance_object_m = fs.Double(obj, "clearance_object_m");
      c.clearance_wall_m = fs.Double(obj, "clearance_wall_m");
      c.push_contact_m = fs.Double(obj, "push_contact_m");
      c.release_gap_m = fs.Double(obj, "release_gap_m");
      c.impact_band_m = fs.Double(obj, "impact_band_m");
      c.max_impact_speed_mps = fs.Double(obj, "max_impact_speed_mps");
      try {
        policy::ValidateShieldConfig(c);
      } catch (const std::invalid_argument& e) {
        fs.Fail(e.what());
      }
    }
    const json& p = f.Get(j, "priority");
    if (p.is_null()) return;
    const json& obj = f.Object(j, "priority");
    const Fields fp(f, "header.team.priority");
    team->priority.variant = ReadVariant(fp.String(obj, "variant"), fp, "variant");
    recorded->layer = true;
    // null: not recorded (a file converted from version 1 or another source).
    if (!fp.Get(obj, "k_phi").is_null()) {
      team->priority.k_phi = fp.Double(obj, "k_phi");
      recorded->k_phi = true;
    }
    if (!fp.Get(obj, "communication").is_null()) {
      team->priority.communication = fp.Bool(obj, "communication");
      recorded->communication = true;
    }
  }

  void ReadEpisode(const json& j, const Fields& f, RolloutRecord* out) {
    const std::size_t m = static_cast<std::size_t>(header.num_objects);
    EpisodeInfo& info = out->info;
    info.env = out->env;
    info.episode = out->episode;
    info.seed = f.U64(j, "seed");
    const json::array_t& classes = f.Array(f.Get(j, "classes"), "classes", m, "num_objects");
    info.classes.resize(m);
    for (std::size_t l = 0; l < m; ++l) info.classes[l] = f.AsString(classes[l], {"classes", l});
    const json::array_t& masses = f.Array(f.Get(j, "masses_kg"), "masses_kg", m, "num_objects");
    info.masses_kg.resize(m);
    for (std::size_t l = 0; l < m; ++l) {
      info.masses_kg[l] = f.AsDouble(masses[l], {"masses_kg", l});
    }
    const json::array_t& goals = f.Array(f.Get(j, "goals"), "goals", m, "num_objects");
    info.goal_x.resize(m);
    info.goal_y.resize(m);
    for (std::size_t l = 0; l < m; ++l) {
      const json::array_t& g = f.Array(goals[l], {"goals", l}, 2, "[x, y]");
      info.goal_x[l] = f.AsDouble(g[0], {"goals", l, "", 0, "x"});
      info.goal_y[l] = f.AsDouble(g[1], {"goals", l, "", 1, "y"});
    }

    const auto [it, inserted] =
        ordinal.emplace(Key{out->env, out->episode}, static_cast<int>(episodes.size()));
    if (!inserted) {
      f.Fail("duplicate start of episode " + KeyName(out->env, out->episode) +
             " (first started at line " + std::to_string(episodes[it->second].start_line) + ")");
    }
    EpisodeState st;
    st.env = out->env;
    st.episode = out->episode;
    st.start_line = line;
    episodes.push_back(st);
    out->episode_ordinal = it->second;
  }

  // The open episode a step or an end refers to.
  EpisodeState& OpenEpisode(const RolloutRecord& r, const Fields& f) {
    const auto it = ordinal.find({r.env, r.episode});
    if (it == ordinal.end()) {
      f.Fail("episode " + KeyName(r.env, r.episode) +
             " was never started (no \"episode\" record before this one)");
    }
    EpisodeState& st = episodes[it->second];
    if (st.ended) {
      f.Fail("episode " + KeyName(r.env, r.episode) + " already ended (episode_end at line " +
             std::to_string(st.end_line) + ")");
    }
    return st;
  }

  // One frame array, column by column as the table (sim/rollout_columns.h) says.
  template <typename Frame, std::size_t K>
  static void ReadFrame(const Fields& f, const json& v, const char* what, std::size_t index,
                        const FrameColumn<Frame> (&columns)[K], Frame* out) {
    static const std::string layout = ColumnLayout<Frame>(columns);
    const json::array_t& a = f.Array(v, {what, index}, K, layout.c_str());
    for (std::size_t k = 0; k < K; ++k) {
      const FrameColumn<Frame>& c = columns[k];
      const Path col(what, index, "", k, c.name.data());
      switch (c.kind) {
        case ColumnKind::kReal: out->*c.real = f.AsDouble(a[k], col); break;
        case ColumnKind::kInt:
          out->*c.integer = static_cast<int>(f.AsInt(a[k], col, kIntMin, kIntMax));
          break;
        case ColumnKind::kFlag:
          if (!a[k].is_number_integer() || (a[k] != 0 && a[k] != 1)) {
            f.FailField(col, "expected 0 or 1, got " +
                                 (a[k].is_number_integer() ? a[k].dump() : Describe(a[k])));
          }
          out->*c.flag = a[k] == 1;
          break;
      }
    }
  }

  void ReadStep(const json& j, const Fields& f, RolloutRecord* out) {
    EpisodeState& st = OpenEpisode(*out, f);
    StepRecord& step = out->step;
    step.t = f.Int(j, "t", 0, kIntMax);
    if (st.count > 0 && step.t <= st.last_t) {
      f.FailField("t", std::to_string(step.t) + " does not increase (the previous step of " +
                           KeyName(st.env, st.episode) + " has t = " + std::to_string(st.last_t) +
                           ", line " + std::to_string(st.last_step_line) + ")");
    }
    if (st.count == kIntMax) f.Fail("too many steps in episode " + KeyName(st.env, st.episode));
    const std::size_t n = static_cast<std::size_t>(header.num_robots);
    const std::size_t m = static_cast<std::size_t>(header.num_objects);

    const json::array_t& robots = f.Array(f.Get(j, "robots"), "robots", n, "num_robots");
    step.robots.resize(n);
    for (std::size_t i = 0; i < n; ++i) ReadFrame(f, robots[i], "robots", i, kRobotColumns, &step.robots[i]);
    const json::array_t& objects = f.Array(f.Get(j, "objects"), "objects", m, "num_objects");
    step.objects.resize(m);
    for (std::size_t l = 0; l < m; ++l) {
      ReadFrame(f, objects[l], "objects", l, kObjectColumns, &step.objects[l]);
    }

    const auto internals = j.find("internals");
    if (internals == j.end()) {
      step.internals.clear();
    } else {
      ReadInternals(*internals, f, &step);
    }
    st.last_t = step.t;
    st.last_step_line = line;
    ++st.count;
  }

  void ReadInternals(const json& v, const Fields& f, StepRecord* step) const {
    const std::size_t n = static_cast<std::size_t>(header.num_robots);
    const std::size_t m = static_cast<std::size_t>(header.num_objects);
    const json::array_t& all = f.Array(v, "internals", n, "num_robots, or omit the field");
    step->internals.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const json& o = all[i];
      if (!o.is_object()) f.FailField({"internals", i}, "expected an object, got " + Describe(o));
      policy::RobotInternals& in = step->internals[i];
      const auto get = [&](const char* name) -> const json& {
        const auto it = o.find(name);
        if (it == o.end()) {
          f.Fail("missing field \"" + Path("internals", i, ".").str() + name + "\"");
        }
        return *it;
      };
      const json::array_t& prio = f.AnyArray(get("priority"), {"internals", i, ".priority"});
      if (!prio.empty() && prio.size() != m) {
        f.FailField({"internals", i, ".priority"}, "has " + std::to_string(prio.size()) +
                                                       " entries, expected 0 or " +
                                                       std::to_string(m) + " (num_objects)");
      }
      in.priority.resize(prio.size());
      for (std::size_t l = 0; l < prio.size(); ++l) {
        in.priority[l] = f.AsDouble(prio[l], {"internals", i, ".priority", l});
      }
      // Only the integer range is checked, not {0,1} or [-1, M): a policy bug that emits
      // alpha = 2 must reach the monitors, not be rejected as a corrupt file.
      in.target =
          static_cast<int>(f.AsInt(get("target"), {"internals", i, ".target"}, kIntMin, kIntMax));
      in.alpha =
          static_cast<int>(f.AsInt(get("alpha"), {"internals", i, ".alpha"}, kIntMin, kIntMax));
      in.beta = static_cast<int>(f.AsInt(get("beta"), {"internals", i, ".beta"}, kIntMin, kIntMax));
      const json::array_t& c = f.AnyArray(get("c"), {"internals", i, ".c"});
      if (c.size() > static_cast<std::size_t>(kMaxRolloutPriorityCommands)) {
        f.FailField({"internals", i, ".c"}, "has " + std::to_string(c.size()) +
                                                " entries, more than " +
                                                std::to_string(kMaxRolloutPriorityCommands));
      }
      in.c.resize(c.size());
      for (std::size_t k = 0; k < c.size(); ++k) {
        in.c[k] = static_cast<int>(f.AsInt(c[k], {"internals", i, ".c", k}, kIntMin, kIntMax));
      }
      in.shield.reset();
      if (const auto sh = o.find("shield"); sh != o.end() && !sh->is_null()) {
        const Path at{"internals", i, ".shield"};
        const json::array_t& a = f.AnyArray(*sh, at);
        if (a.size() != 7) {
          f.FailField(at, "has " + std::to_string(a.size()) +
                              " entries, expected 7 (chosen v, chosen omega, chosen discrete, "
                              "sent v, sent omega, action, condition)");
        }
        policy::ShieldDecision d;
        const auto num = [&](std::size_t k) {
          return static_cast<float>(f.AsDouble(a[k], {"internals", i, ".shield", k}));
        };
        d.chosen = {num(0), num(1)};
        d.chosen_discrete =
            static_cast<int>(f.AsInt(a[2], {"internals", i, ".shield", 2}, -1, 8));
        d.sent = {num(3), num(4)};
        d.action = static_cast<policy::ShieldAction>(
            f.AsInt(a[5], {"internals", i, ".shield", 5}, 0, 2));
        d.condition = static_cast<policy::ShieldCondition>(f.AsInt(
            a[6], {"internals", i, ".shield", 6}, 0, policy::kNumShieldConditions - 1));
        in.shield = d;
      }
    }
  }

  void ReadEnd(const json& j, const Fields& f, RolloutRecord* out) {
    EpisodeState& st = OpenEpisode(*out, f);
    out->steps = f.Int(j, "steps", 0, kIntMax);
    if (out->steps != st.count) {
      f.FailField("steps", std::to_string(out->steps) + " but episode " +
                               KeyName(st.env, st.episode) + " has " + std::to_string(st.count) +
                               " step records");
    }
    st.ended = true;
    st.end_line = line;
  }

  bool Next(RolloutRecord* out) {
    std::string_view text;
    if (!ReadLine(&text)) return false;
    const json j = Parse(text);
    const std::string type = Type(j, Fields(source, line, "record"));
    RolloutRecord::Kind kind;
    if (type == "episode") {
      kind = RolloutRecord::Kind::kEpisodeBegin;
    } else if (type == "step") {
      kind = RolloutRecord::Kind::kStep;
    } else if (type == "episode_end") {
      kind = RolloutRecord::Kind::kEpisodeEnd;
    } else if (type == "header") {
      throw RolloutError(source, line, "unexpected second header record");
    } else {
      throw RolloutError(source, line, "unknown record type \"" + type.substr(0, 64) + "\"");
    }
    const Fields f(source, line, type.c_str());
    out->kind = kind;
    out->line = line;
    out->env = f.Int(j, "env", 0, kIntMax);
    out->episode = f.Int(j, "episode", 0, kIntMax);
    switch (kind) {
      case RolloutRecord::Kind::kEpisodeBegin:
        ReadEpisode(j, f, out);
        break;
      case RolloutRecord::Kind::kStep:
        ReadStep(j, f, out);
        out->episode_ordinal = ordinal.at({out->env, out->episode});
        break;
      case RolloutRecord::Kind::kEpisodeEnd:
        ReadEnd(j, f, out);
        out->episode_ordinal = ordinal.at({out->env, out->episode});
        break;
    }
    return true;
  }
};

namespace {

// Runs `body`, turning anything but RolloutError into one: the reader API promises that no other
// exception escapes (std::bad_alloc on a huge but legal file, a throwing stream buffer, ...).
// `line` is a callable so that the line reported is the one being read when it failed.
template <typename L, typename F>
auto Guard(const std::string& source, L&& line, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const RolloutError&) {
    throw;
  } catch (const std::exception& e) {
    throw RolloutError(source, line(), std::string("read failed: ") + e.what());
  } catch (...) {
    throw RolloutError(source, line(), "read failed: unknown exception");
  }
}

}  // namespace

RolloutReader::RolloutReader(std::istream& in, std::string source_name,
                             RolloutReaderOptions options) {
  Guard(
      source_name, [] { return std::int64_t{1}; },
      [&] {
        impl_ = std::make_unique<Impl>();
        impl_->in = in.rdbuf();
        impl_->source = source_name;
        impl_->options = options;
        if (impl_->in == nullptr) throw RolloutError(source_name, 0, "stream has no buffer");
        impl_->ReadHeader();
      });
}

RolloutReader::~RolloutReader() = default;
RolloutReader::RolloutReader(RolloutReader&&) noexcept = default;
RolloutReader& RolloutReader::operator=(RolloutReader&&) noexcept = default;

const RolloutHeader& RolloutReader::header() const { return impl_->header; }
const std::string& RolloutReader::source_name() const { return impl_->source; }
std::int64_t RolloutReader::lines_read() const { return impl_->line; }
bool RolloutReader::has_partial_line() const { return impl_->data.size() > impl_->pos; }

bool RolloutReader::Next(RolloutRecord* out) {
  return Guard(
      impl_->source, [&] { return impl_->line + 1; }, [&] { return impl_->Next(out); });
}

std::vector<std::string> RolloutReader::EndOfInputWarnings() const {
  std::vector<std::string> w;
  const std::string& src = impl_->source;
  if (has_partial_line()) {
    w.push_back(src + ":" + std::to_string(impl_->line + 1) +
                ": truncated: last line incomplete, ignored");
  }
  for (const Impl::EpisodeState& st : impl_->episodes) {
    if (st.ended) continue;
    w.push_back(src + ":" + std::to_string(st.start_line) + ": episode " +
                KeyName(st.env, st.episode) + " incomplete: no episode_end record (" +
                std::to_string(st.count) + " steps read), complete=false");
  }
  return w;
}

Rollout ReadRollout(std::istream& in, const std::string& source_name,
                    const RolloutReaderOptions& options) {
  RolloutReader reader(in, source_name, options);
  return Guard(
      source_name, [&] { return reader.lines_read(); },
      [&] {
        Rollout rollout;
        rollout.header = reader.header();
        RolloutRecord rec;
        while (reader.Next(&rec)) {
          switch (rec.kind) {
            case RolloutRecord::Kind::kEpisodeBegin:
              rollout.episodes.push_back(Episode{std::move(rec.info), {}, false});
              break;
            case RolloutRecord::Kind::kStep:
              rollout.episodes[rec.episode_ordinal].steps.push_back(std::move(rec.step));
              break;
            case RolloutRecord::Kind::kEpisodeEnd:
              rollout.episodes[rec.episode_ordinal].complete = true;
              break;
          }
        }
        rollout.warnings = reader.EndOfInputWarnings();
        return rollout;
      });
}

Rollout ReadRolloutFile(const std::string& path, const RolloutReaderOptions& options) {
  return Guard(
      path, [] { return std::int64_t{0}; },
      [&] {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) {
          throw RolloutError(path, 0, "cannot open file: is a directory");
        }
        std::ifstream f(path, std::ios::binary);
        if (!f)
          throw RolloutError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
        return ReadRollout(f, path, options);
      });
}

}  // namespace analysis::trace
