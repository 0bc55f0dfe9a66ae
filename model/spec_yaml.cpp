#include "model/spec_yaml.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

#include "model/error.h"

namespace model {
namespace {

// Limits on untrusted input. A scenario file is a few hundred bytes with two levels of
// nesting and ~50 nodes; these bounds are far above that and far below what could exhaust
// the stack or memory.
constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20;  // 1 MiB.
constexpr int kMaxNesting = 32;
constexpr std::size_t kMaxNodes = 10000;

// ---------------------------------------------------------------------------------------------
// Messages.

/// The offending text as it appears in a message: truncated, control characters replaced.
std::string Shown(std::string_view s) {
  constexpr std::size_t kMaxShown = 60;
  std::string out;
  for (char ch : s.substr(0, kMaxShown)) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c < 0x20 || c == 0x7f) ? '?' : ch;
  }
  if (s.size() > kMaxShown) out += "...";
  return out;
}

/// 1-based line of a yaml-cpp mark (0-based), or 0 if the mark is unknown.
int LineOf(const YAML::Mark& mark) {
  return (mark.is_null() || mark.line < 0) ? 0 : mark.line + 1;
}

// ---------------------------------------------------------------------------------------------
// Pre-scan for nesting depth.
//
// yaml-cpp's parser recurses once per nesting level and its scanner queues tokens while a
// "simple key" is pending, so `[[[[...` (1 MiB of it) costs deep recursion and a large token
// queue before the first event reaches us. This scan runs before yaml-cpp sees the text and
// rejects obviously deep input cheaply. It only approximates YAML (quotes are recognised at
// token starts, block scalars are not), which is fine: the TreeBuilder below enforces the same
// limit exactly on the parser's events, so an underestimate here is still caught, and an
// overestimate needs > 32 unbalanced brackets inside a scalar, which no scenario has.

struct NestingEstimate {
  int depth = 0;
  int line = 0;  ///< 1-based line where the deepest point was reached.
};

NestingEstimate EstimateNesting(std::string_view text) {
  NestingEstimate deepest;
  std::vector<std::size_t> indents;  // Open block levels, by indentation column.
  int block_depth = 0;
  int flow_depth = 0;
  char quote = 0;  // '"' or '\'' while (we think) a quoted scalar is open.
  int line = 0;
  auto note = [&](int depth) {
    if (depth > deepest.depth) deepest = {depth, line};
  };
  std::size_t start = 0;
  while (start < text.size()) {
    ++line;
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view ln = text.substr(start, end - start);
    start = end + 1;

    std::size_t pos = 0;
    if (flow_depth == 0 && quote == 0) {
      const std::size_t indent = ln.find_first_not_of(' ');
      if (indent == std::string_view::npos || ln[indent] == '#' || ln[indent] == '\r') continue;
      while (!indents.empty() && indents.back() > indent) indents.pop_back();
      if (indents.empty() || indents.back() < indent) indents.push_back(indent);
      // Compact block nesting on one line: "- - x", "? - x", "- ? x".
      int compact = 0;
      pos = indent;
      while (pos < ln.size() && (ln[pos] == '-' || ln[pos] == '?' || ln[pos] == ':') &&
             (pos + 1 == ln.size() || ln[pos + 1] == ' ' || ln[pos + 1] == '\t')) {
        ++compact;
        ++pos;
        while (pos < ln.size() && (ln[pos] == ' ' || ln[pos] == '\t')) ++pos;
      }
      block_depth = static_cast<int>(indents.size()) + compact;
      note(block_depth);
    }
    for (; pos < ln.size(); ++pos) {
      const char c = ln[pos];
      if (quote != 0) {
        if (quote == '"' && c == '\\') {
          ++pos;  // Skip the escaped character.
        } else if (c == quote) {
          if (quote == '\'' && pos + 1 < ln.size() && ln[pos + 1] == '\'') {
            ++pos;  // '' is an escaped quote inside a single-quoted scalar.
          } else {
            quote = 0;
          }
        }
        continue;
      }
      const char prev = pos == 0 ? ' ' : ln[pos - 1];
      const bool token_start = prev == ' ' || prev == '\t' || prev == '[' || prev == '{' ||
                               prev == ',' || prev == ':';
      if (c == '#' && (prev == ' ' || prev == '\t')) break;  // Comment to end of line.
      if ((c == '"' || c == '\'') && token_start) {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++flow_depth;
        note(block_depth + flow_depth);
      } else if ((c == ']' || c == '}') && flow_depth > 0) {
        --flow_depth;
      }
    }
  }
  return deepest;
}

// ---------------------------------------------------------------------------------------------
// A small YAML tree built from yaml-cpp's parser events.
//
// Why not YAML::Load? Its node graph follows aliases (`&a [*a]` builds a cycle), it keeps
// duplicate keys silently, it does not tell a quoted "3" from a plain 3 through the API we
// need, and it recurses as deep as the input nests. Building our own tree from events lets us
// stop at kMaxNesting while yaml-cpp is still shallow (it emits the start event of a
// collection before descending into it), bound the node count, and keep each node's line.

struct YamlNode {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  bool quoted = false;        ///< Scalar written in quotes: always a string, never a number.
  int line = 0;               ///< 1-based, 0 if unknown.
  std::string value;          ///< Scalars only.
  std::vector<int> children;  ///< Map: key, value, key, value, ...; sequence: the items.
};

struct YamlTree {
  std::vector<YamlNode> nodes;
  int root = -1;
  int document_line = 0;  ///< Line where the document started.
};

class TreeBuilder final : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& source, YamlTree& tree) : source_(source), tree_(tree) {}

  void OnDocumentStart(const YAML::Mark& mark) override { tree_.document_line = LineOf(mark); }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t /*anchor*/) override {
    const int id = Add(YamlNode::Kind::kNull, mark);
    // yaml-cpp marks an empty value ("count:" then a newline) with the position of the *next*
    // token, which can be lines further down (or the end of the file). The missing value
    // belongs to its key, so a null map value takes the key's line.
    if (const int key = KeyOf(id); key >= 0) {
      tree_.nodes[static_cast<std::size_t>(id)].line =
          tree_.nodes[static_cast<std::size_t>(key)].line;
    }
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t /*anchor*/) override {
    throw SpecError(source_, LineOf(mark), "",
                    "YAML aliases (*name) are not supported in scenario files");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                const std::string& value) override {
    CheckTag(mark, tag);
    const int id = Add(YamlNode::Kind::kScalar, mark);
    YamlNode& node = tree_.nodes[static_cast<std::size_t>(id)];
    node.value = value;
    node.quoted = tag == "!";  // yaml-cpp's non-specific tag for quoted scalars.
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                       YAML::EmitterStyle::value /*style*/) override {
    CheckTag(mark, tag);
    Open(Add(YamlNode::Kind::kSequence, mark), mark);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                  YAML::EmitterStyle::value /*style*/) override {
    CheckTag(mark, tag);
    Open(Add(YamlNode::Kind::kMap, mark), mark);
  }
  void OnMapEnd() override { Close(); }

 private:
  void CheckTag(const YAML::Mark& mark, const std::string& tag) const {
    if (tag.empty() || tag == "?" || tag == "!") return;
    throw SpecError(source_, LineOf(mark), "",
                    "explicit YAML tags are not supported in scenario files, got '" +
                        Shown(tag) + "'");
  }

  int Add(YamlNode::Kind kind, const YAML::Mark& mark) {
    if (tree_.nodes.size() >= kMaxNodes) {
      throw SpecError(source_, LineOf(mark), "",
                      "more than " + std::to_string(kMaxNodes) + " YAML nodes");
    }
    const int id = static_cast<int>(tree_.nodes.size());
    YamlNode node;
    node.kind = kind;
    node.line = LineOf(mark);
    tree_.nodes.push_back(std::move(node));
    if (stack_.empty()) {
      tree_.root = id;
    } else {
      tree_.nodes[static_cast<std::size_t>(stack_.back())].children.push_back(id);
    }
    return id;
  }

  /// The key node of `id` if `id` was just added as a map value, else -1.
  int KeyOf(int id) const {
    if (stack_.empty()) return -1;
    const YamlNode& parent = tree_.nodes[static_cast<std::size_t>(stack_.back())];
    const std::size_t n = parent.children.size();
    if (parent.kind != YamlNode::Kind::kMap || n < 2 || n % 2 != 0 || parent.children.back() != id) {
      return -1;
    }
    return parent.children[n - 2];
  }

  void Open(int id, const YAML::Mark& mark) {
    if (static_cast<int>(stack_.size()) >= kMaxNesting) {
      throw SpecError(source_, LineOf(mark), "",
                      "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
    }
    stack_.push_back(id);
  }

  void Close() {
    if (!stack_.empty()) stack_.pop_back();
  }

  const std::string& source_;
  YamlTree& tree_;
  std::vector<int> stack_;  // Open collections.
};

/// YAML forbids NUL in a stream, and yaml-cpp 0.7 does not reject it: in a plain scalar it
/// reads a raw NUL as the start of an escape sequence (plain scalars have escape character 0),
/// so "a<NUL>b" loads as "a<BS>" (backspace) and "a<NUL> b" silently as "a b". Refuse such input
/// before yaml-cpp sees it; an intended NUL can still be written as "\0" in double quotes (and
/// Validate then rejects it in the text fields).
void RejectNulBytes(std::string_view text, const std::string& source) {
  const std::size_t at = text.find('\0');
  if (at == std::string_view::npos) return;
  const std::string_view before = text.substr(0, at);
  const int line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
  const std::size_t line_start = before.rfind('\n');
  const std::size_t column = at - (line_start == std::string_view::npos ? 0 : line_start + 1) + 1;
  throw SpecError(source, line, "",
                  "NUL byte at byte offset " + std::to_string(at) + " (column " +
                      std::to_string(column) +
                      "): YAML does not allow NUL characters in a file (scenario files are "
                      "UTF-8, not UTF-16 or UTF-32)");
}

/// Parses exactly one YAML document into a tree. Every failure is a SpecError.
YamlTree ParseYaml(std::string_view text, const std::string& source) {
  if (text.size() > kMaxInputBytes) {
    throw SpecError(source, 0, "",
                    "input is larger than the limit of 1 MiB (" + std::to_string(kMaxInputBytes) +
                        " bytes)");
  }
  RejectNulBytes(text, source);
  const NestingEstimate nesting = EstimateNesting(text);
  if (nesting.depth > kMaxNesting) {
    throw SpecError(source, nesting.line, "",
                    "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
  }
  YamlTree tree;
  try {
    std::istringstream in{std::string(text)};
    YAML::Parser parser(in);
    TreeBuilder builder(source, tree);
    if (!parser.HandleNextDocument(builder) || tree.root < 0 ||
        tree.nodes[static_cast<std::size_t>(tree.root)].kind == YamlNode::Kind::kNull) {
      throw SpecError(source, 0, "", "empty document: expected a map of scenario fields");
    }
    YamlTree extra;
    TreeBuilder extra_builder(source, extra);
    if (parser.HandleNextDocument(extra_builder)) {
      throw SpecError(source, extra.document_line, "",
                      "more than one YAML document; a scenario file holds exactly one");
    }
  } catch (const SpecError&) {
    throw;
  } catch (const YAML::Exception& e) {
    throw SpecError(source, LineOf(e.mark), "", "YAML syntax error: " + e.msg);
  } catch (const std::bad_alloc&) {
    throw SpecError(source, 0, "", "out of memory while parsing YAML");
  } catch (const std::exception& e) {
    throw SpecError(source, 0, "", std::string("cannot parse YAML: ") + e.what());
  }
  return tree;
}

// ---------------------------------------------------------------------------------------------
// The field table: YAML layout = struct layout. Shared by the reader and the writer so the two
// cannot disagree about names or order.

using FieldTarget = std::variant<int*, double*, bool*>;

struct Field {
  std::string_view key;
  FieldTarget target;
};

struct Section {
  std::string_view key;
  std::vector<Field> fields;
};

std::vector<Section> Sections(ScenarioSpec& s) {
  RobotSpec& r = s.robots;
  ObjectSpec& o = s.objects;
  TaskSpec& t = s.task;
  LayoutSpec& l = s.layout;
  PhysicsSpec& p = s.physics;
  return {
      {"robots",
       {{"count", &r.count},
        {"max_speed_mps", &r.max_speed_mps},
        {"max_yaw_rate_radps", &r.max_yaw_rate_radps},
        {"mass_kg", &r.mass_kg},
        {"footprint_length_m", &r.footprint_length_m},
        {"footprint_width_m", &r.footprint_width_m},
        {"collision_radius_m", &r.collision_radius_m},
        {"wheel_track_m", &r.wheel_track_m},
        {"max_push_force_n", &r.max_push_force_n}}},
      {"objects",
       {{"light", &o.light},
        {"medium", &o.medium},
        {"heavy", &o.heavy},
        {"radius_m", &o.radius_m},
        {"light_mass_kg", &o.light_mass_kg},
        {"medium_mass_kg", &o.medium_mass_kg},
        {"heavy_mass_kg", &o.heavy_mass_kg},
        {"ground_friction", &o.ground_friction}}},
      {"task",
       {{"goal_radius_m", &t.goal_radius_m},
        {"episode_steps", &t.episode_steps},
        {"control_period_s", &t.control_period_s}}},
      {"layout",
       {{"robot_ring_radius_m", &l.robot_ring_radius_m},
        {"robot_offset_max_m", &l.robot_offset_max_m},
        {"object_ring_radius_m", &l.object_ring_radius_m},
        {"object_offset_max_m", &l.object_offset_max_m},
        {"goal_ring_radius_m", &l.goal_ring_radius_m},
        {"arena_half_extent_m", &l.arena_half_extent_m},
        {"random_ring_phase", &l.random_ring_phase},
        {"random_heading", &l.random_heading},
        {"shuffle_classes", &l.shuffle_classes}}},
      {"physics",
       {{"substeps", &p.substeps},
        {"solver_iterations", &p.solver_iterations},
        {"relax_iterations", &p.relax_iterations},
        {"gravity_mps2", &p.gravity_mps2},
        {"contact_friction", &p.contact_friction},
        {"contact_slop_m", &p.contact_slop_m},
        {"position_correction", &p.position_correction},
        {"max_correction_speed_mps", &p.max_correction_speed_mps},
        {"speculative_margin_m", &p.speculative_margin_m}}},
  };
}

constexpr std::string_view kTopLevelKeys[] = {"version", "name",   "description", "robots",
                                              "objects", "task",   "layout",      "physics",
                                              "initial"};
constexpr std::string_view kInitialKeys[] = {"robots", "objects"};
constexpr std::string_view kInitialRobotKeys[] = {"x_m", "y_m", "theta_rad"};
constexpr std::string_view kInitialObjectKeys[] = {"x_m", "y_m", "goal_x_m", "goal_y_m", "class"};

// ---------------------------------------------------------------------------------------------
// Scalar syntax. Numbers follow YAML 1.2's core schema in decimal form; we parse them ourselves
// (std::from_chars, locale-independent) rather than through yaml-cpp's stream conversions, which
// accept trailing garbage in some versions and cannot say *why* a value was rejected.

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

/// [-+]?[0-9]+
bool IsIntegerSyntax(std::string_view s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), IsDigit);
}

/// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
bool IsFloatSyntax(std::string_view s) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < s.size() && IsDigit(s[i])) ++i;
    return i - from;
  };
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  std::size_t mantissa = digits();
  if (i < s.size() && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

/// .inf, -.Inf, .NAN, and the spellings std::from_chars would take (inf, nan, infinity).
bool IsNonFiniteSyntax(std::string_view s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  if (!s.empty() && s[0] == '.') s.remove_prefix(1);
  std::string lower;
  for (char c : s) lower += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  return lower == "inf" || lower == "infinity" || lower == "nan";
}

/// Shortest text that reads back to exactly `v` (std::to_chars guarantees the round trip).
std::string FormatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string out(buf, res.ptr);
  // Keep a visible decimal point on integral values ("4.0"), so a reader sees a real number.
  if (out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}

/// A YAML double-quoted scalar that yaml-cpp reads back to exactly `s`.
std::string QuoteString(std::string_view s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    auto next = [&](std::size_t k) {
      return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : 0u;
    };
    if (c == '"') {
      out += "\\\"";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    } else if (c == 0xc2 && next(1) == 0x85) {
      // U+0085, U+2028, U+2029 are YAML line breaks and U+FEFF a byte order mark; escape them
      // so that no reader folds or drops them.
      out += "\\u0085";
      i += 1;
    } else if (c == 0xe2 && next(1) == 0x80 && (next(2) == 0xa8 || next(2) == 0xa9)) {
      out += next(2) == 0xa8 ? "\\u2028" : "\\u2029";
      i += 2;
    } else if (c == 0xef && next(1) == 0xbb && next(2) == 0xbf) {
      out += "\\uFEFF";
      i += 2;
    } else {
      out += static_cast<char>(c);
    }
  }
  out += '"';
  return out;
}

/// Edit distance, for "did you mean" on unknown keys.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---------------------------------------------------------------------------------------------
// Tree -> ScenarioSpec.

class SpecReader {
 public:
  SpecReader(const YamlTree& tree, const std::string& source, ScenarioSpec& spec)
      : tree_(tree), source_(source), spec_(spec) {}

  void Read() {
    const YamlNode& root = Node(tree_.root);
    if (root.kind != YamlNode::Kind::kMap) {
      Fail(root.line, "", "the top level must be a map of scenario fields, got " + Describe(root));
    }
    std::vector<Section> sections = Sections(spec_);
    for (const Entry& e : Entries(tree_.root, "", KeyList(kTopLevelKeys))) {
      const std::string key(e.key);
      const YamlNode& value = Node(e.value);
      Record(key, e);
      if (key == "version") {
        spec_.version = ReadInt(key, value);
        if (spec_.version != 1) {
          Fail(value.line, key,
               "unsupported format version " + std::to_string(spec_.version) +
                   "; only version 1 exists");
        }
      } else if (key == "name") {
        spec_.name = ReadString(key, value);
        if (spec_.name.empty()) Fail(value.line, key, "must be a non-empty string (got '')");
      } else if (key == "description") {
        spec_.description = value.kind == YamlNode::Kind::kNull ? "" : ReadString(key, value);
      } else if (key == "initial") {
        ReadInitial(e.value);
      } else {
        auto section = std::find_if(sections.begin(), sections.end(),
                                    [&](const Section& s) { return s.key == key; });
        ReadSection(*section, e.value);
      }
    }
    const auto& lines = spec_.source.line_of;
    if (!lines.contains("name")) Fail(0, "name", "required field is missing");
    if (!lines.contains("robots")) {
      Fail(0, "robots.count", "required field is missing (there is no robots section)");
    }
    if (!lines.contains("robots.count")) {
      Fail(lines.at("robots"), "robots.count", "required field is missing");
    }
    if (!lines.contains("objects")) {
      Fail(0, "objects", "required section is missing (give at least one of light, medium, heavy)");
    }
  }

 private:
  struct Entry {
    std::string_view key;
    int key_line;
    int value;
  };

  const YamlNode& Node(int id) const { return tree_.nodes[static_cast<std::size_t>(id)]; }

  [[noreturn]] void Fail(int line, const std::string& field, const std::string& reason) const {
    throw SpecError(source_, line, field, reason);
  }

  static std::string Join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }

  template <std::size_t N>
  static std::vector<std::string_view> KeyList(const std::string_view (&keys)[N]) {
    return {keys, keys + N};
  }

  static std::string Describe(const YamlNode& n) {
    switch (n.kind) {
      case YamlNode::Kind::kNull: return "nothing (null)";
      case YamlNode::Kind::kMap: return "a map";
      case YamlNode::Kind::kSequence: return "a list";
      case YamlNode::Kind::kScalar: break;
    }
    return n.quoted ? "the quoted string '" + Shown(n.value) + "'" : "'" + Shown(n.value) + "'";
  }

  void Record(const std::string& path, const Entry& e) {
    const int value_line = Node(e.value).line;
    spec_.source.line_of[path] = e.key_line > 0 ? e.key_line : value_line;
  }

  /// The key/value pairs of map `id` at `path`, in file order. Rejects non-scalar, duplicate
  /// and unknown keys.
  std::vector<Entry> Entries(int id, const std::string& path,
                             const std::vector<std::string_view>& valid) const {
    const YamlNode& map = Node(id);
    std::vector<Entry> entries;
    std::map<std::string_view, int> first_line;
    for (std::size_t i = 0; i + 1 < map.children.size(); i += 2) {
      const YamlNode& key = Node(map.children[i]);
      if (key.kind != YamlNode::Kind::kScalar) {
        Fail(key.line, path, "keys must be strings, got " + Describe(key) + " as a key");
      }
      const std::string_view name = key.value;
      if (std::find(valid.begin(), valid.end(), name) == valid.end()) {
        Fail(key.line, Join(path, Shown(name)), UnknownKeyReason(name, valid));
      }
      if (auto [it, inserted] = first_line.emplace(name, key.line); !inserted) {
        Fail(key.line, Join(path, name),
             "duplicate key '" + std::string(name) + "' (first given on line " +
                 std::to_string(it->second) + ")");
      }
      entries.push_back({name, key.line, map.children[i + 1]});
    }
    return entries;
  }

  static std::string UnknownKeyReason(std::string_view name,
                                      const std::vector<std::string_view>& valid) {
    std::string reason = "unknown key '" + Shown(name) + "'";
    std::string_view best;
    std::size_t best_distance = std::max<std::size_t>(2, name.size() / 3) + 1;
    for (std::string_view v : valid) {
      const std::size_t d = EditDistance(name.substr(0, 64), v);
      if (d < best_distance) {
        best_distance = d;
        best = v;
      }
    }
    if (!best.empty()) reason += " (did you mean '" + std::string(best) + "'?)";
    reason += "; valid keys: ";
    for (std::size_t i = 0; i < valid.size(); ++i) {
      reason += (i == 0 ? "" : ", ") + std::string(valid[i]);
    }
    return reason;
  }

  void ReadSection(const Section& section, int id) {
    const std::string path(section.key);
    const YamlNode& node = Node(id);
    // An empty section ("physics:" with every field commented out) means "all defaults".
    if (node.kind == YamlNode::Kind::kNull) return;
    if (node.kind != YamlNode::Kind::kMap) {
      Fail(node.line, path, "expected a map of " + path + " fields, got " + Describe(node));
    }
    std::vector<std::string_view> valid;
    for (const Field& f : section.fields) valid.push_back(f.key);
    for (const Entry& e : Entries(id, path, valid)) {
      const std::string field = Join(path, e.key);
      const Field& f = *std::find_if(section.fields.begin(), section.fields.end(),
                                     [&](const Field& x) { return x.key == e.key; });
      Record(field, e);
      const YamlNode& value = Node(e.value);
      if (auto* i = std::get_if<int*>(&f.target)) {
        **i = ReadInt(field, value);
      } else if (auto* d = std::get_if<double*>(&f.target)) {
        **d = ReadDouble(field, value);
      } else {
        *std::get<bool*>(f.target) = ReadBool(field, value);
      }
    }
  }

  /// The optional explicit initial configuration (model/spec.h, InitialSpec).
  void ReadInitial(int id) {
    const YamlNode& node = Node(id);
    if (node.kind != YamlNode::Kind::kMap) {
      Fail(node.line, "initial", "expected a map with robots and objects, got " + Describe(node));
    }
    InitialSpec init;
    bool robots = false, objects = false;
    for (const Entry& e : Entries(id, "initial", KeyList(kInitialKeys))) {
      const std::string field = Join("initial", e.key);
      Record(field, e);
      const bool is_robots = e.key == "robots";
      (is_robots ? robots : objects) = true;
      const YamlNode& list = Node(e.value);
      if (list.kind != YamlNode::Kind::kSequence) {
        Fail(list.line, field, "expected a list (one entry per " +
                                   std::string(is_robots ? "robot" : "object") + "), got " +
                                   Describe(list));
      }
      for (std::size_t k = 0; k < list.children.size(); ++k) {
        const std::string item = field + "[" + std::to_string(k) + "]";
        const int child = list.children[k];
        const YamlNode& map = Node(child);
        if (map.kind != YamlNode::Kind::kMap) {
          Fail(map.line, item, "expected a map of " +
                                   std::string(is_robots ? "x_m, y_m, theta_rad"
                                                         : "x_m, y_m, goal_x_m, goal_y_m, class") +
                                   ", got " + Describe(map));
        }
        spec_.source.line_of[item] = map.line;
        if (is_robots) {
          init.robots.push_back(ReadInitialRobot(child, item));
        } else {
          init.objects.push_back(ReadInitialObject(child, item));
        }
      }
    }
    if (!robots) Fail(node.line, "initial.robots", "required field is missing");
    if (!objects) Fail(node.line, "initial.objects", "required field is missing");
    spec_.initial = std::move(init);
  }

  /// Reads every key of map `id` at `item` (all of `keys` are required) through `read`.
  template <std::size_t N, typename Read>
  void ReadAll(int id, const std::string& item, const std::string_view (&keys)[N], Read read) {
    std::vector<std::string_view> seen;
    for (const Entry& e : Entries(id, item, KeyList(keys))) {
      const std::string field = Join(item, e.key);
      Record(field, e);
      read(e.key, field, Node(e.value));
      seen.push_back(e.key);
    }
    for (std::string_view k : keys) {
      if (std::find(seen.begin(), seen.end(), k) == seen.end()) {
        Fail(Node(id).line, Join(item, k), "required field is missing");
      }
    }
  }

  InitialRobot ReadInitialRobot(int id, const std::string& item) {
    InitialRobot r;
    ReadAll(id, item, kInitialRobotKeys,
            [&](std::string_view key, const std::string& field, const YamlNode& v) {
              const double d = ReadDouble(field, v);
              (key == "x_m" ? r.x_m : key == "y_m" ? r.y_m : r.theta_rad) = d;
            });
    return r;
  }

  InitialObject ReadInitialObject(int id, const std::string& item) {
    InitialObject o;
    ReadAll(id, item, kInitialObjectKeys,
            [&](std::string_view key, const std::string& field, const YamlNode& v) {
              if (key == "class") {
                o.weight_class = ReadString(field, v);
                return;
              }
              const double d = ReadDouble(field, v);
              (key == "x_m" ? o.x_m : key == "y_m" ? o.y_m : key == "goal_x_m" ? o.goal_x_m
                                                                                : o.goal_y_m) = d;
            });
    return o;
  }

  /// A plain (unquoted) scalar's text; anything else is a type error naming `expected`.
  const std::string& PlainScalar(const std::string& field, const YamlNode& n,
                                 const char* expected) const {
    if (n.kind == YamlNode::Kind::kNull) {
      Fail(n.line, field, std::string("has no value (expected ") + expected + ")");
    }
    if (n.kind != YamlNode::Kind::kScalar || n.quoted) {
      Fail(n.line, field, std::string("expected ") + expected + ", got " + Describe(n));
    }
    return n.value;
  }

  int ReadInt(const std::string& field, const YamlNode& n) const {
    const std::string& s = PlainScalar(field, n, "an integer");
    if (!IsIntegerSyntax(s)) Fail(n.line, field, "expected an integer, got '" + Shown(s) + "'");
    const char* first = s.data() + (s[0] == '+' ? 1 : 0);
    int v = 0;
    const auto res = std::from_chars(first, s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) {
      Fail(n.line, field, "integer out of range, got '" + Shown(s) + "'");
    }
    return v;
  }

  double ReadDouble(const std::string& field, const YamlNode& n) const {
    const std::string& s = PlainScalar(field, n, "a number");
    if (IsNonFiniteSyntax(s)) {
      Fail(n.line, field, "must be a finite number, got '" + Shown(s) + "'");
    }
    if (!IsFloatSyntax(s)) Fail(n.line, field, "expected a number, got '" + Shown(s) + "'");
    const char* first = s.data() + (s[0] == '+' ? 1 : 0);
    double v = 0.0;
    const auto res = std::from_chars(first, s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) {
      Fail(n.line, field,
           "number out of range (too large or too small for a double), got '" + Shown(s) + "'");
    }
    return v;
  }

  bool ReadBool(const std::string& field, const YamlNode& n) const {
    const std::string& s = PlainScalar(field, n, "true or false");
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    Fail(n.line, field, "expected true or false, got '" + Shown(s) + "'");
  }

  std::string ReadString(const std::string& field, const YamlNode& n) const {
    if (n.kind == YamlNode::Kind::kNull) Fail(n.line, field, "has no value (expected a string)");
    if (n.kind != YamlNode::Kind::kScalar) {
      Fail(n.line, field, "expected a string, got " + Describe(n));
    }
    return n.value;
  }

  const YamlTree& tree_;
  const std::string& source_;
  ScenarioSpec& spec_;
};

ScenarioSpec LoadSpec(std::string_view yaml, const std::string& source_name) {
  const YamlTree tree = ParseYaml(yaml, source_name);
  ScenarioSpec spec;
  spec.source.name = source_name;
  SpecReader(tree, source_name, spec).Read();
  return spec;
}

}  // namespace

ScenarioSpec LoadSpecFromString(std::string_view yaml, const std::string& source_name) {
  // Nothing but SpecError may leave: callers (the CLI, the fuzzer) rely on that contract.
  try {
    return LoadSpec(yaml, source_name);
  } catch (const SpecError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw SpecError(source_name, 0, "", "out of memory while reading the scenario");
  } catch (const std::exception& e) {
    throw SpecError(source_name, 0, "", std::string("cannot read the scenario: ") + e.what());
  } catch (...) {
    throw SpecError(source_name, 0, "", "cannot read the scenario: unknown error");
  }
}

ScenarioSpec LoadSpecFromFile(const std::string& path) {
  // The OS reason ("No such file or directory", "Is a directory") from errno, if it set one.
  const auto os_reason = [] {
    return errno == 0 ? std::string() : " (" + std::generic_category().message(errno) + ")";
  };
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, 0, "", "cannot open the file for reading" + os_reason());
  // Read at most one byte past the limit: enough for ParseYaml to report an oversized file
  // without first pulling a huge (or endless, e.g. /dev/zero) file into memory.
  std::string text(kMaxInputBytes + 1, '\0');
  errno = 0;
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw SpecError(path, 0, "", "error while reading the file" + os_reason());
  text.resize(static_cast<std::size_t>(in.gcount()));
  return LoadSpecFromString(text, path);
}

std::string SaveSpecToString(const ScenarioSpec& spec) {
  ScenarioSpec copy = spec;  // The field table holds mutable pointers; write from a copy.
  std::string out;
  out += "version: " + std::to_string(copy.version) + "\n";
  out += "name: " + QuoteString(copy.name) + "\n";
  out += "description: " + QuoteString(copy.description) + "\n";
  for (const Section& section : Sections(copy)) {
    out += std::string(section.key) + ":\n";
    for (const Field& f : section.fields) {
      out += "  " + std::string(f.key) + ": ";
      if (auto* i = std::get_if<int*>(&f.target)) {
        out += std::to_string(**i);
      } else if (auto* d = std::get_if<double*>(&f.target)) {
        out += FormatDouble(**d);
      } else {
        out += *std::get<bool*>(f.target) ? "true" : "false";
      }
      out += "\n";
    }
  }
  if (copy.initial) {
    out += "initial:\n  robots:\n";
    for (const InitialRobot& r : copy.initial->robots) {
      out += "    - {x_m: " + FormatDouble(r.x_m) + ", y_m: " + FormatDouble(r.y_m) +
             ", theta_rad: " + FormatDouble(r.theta_rad) + "}\n";
    }
    if (copy.initial->robots.empty()) out += "    []\n";
    out += "  objects:\n";
    for (const InitialObject& o : copy.initial->objects) {
      out += "    - {x_m: " + FormatDouble(o.x_m) + ", y_m: " + FormatDouble(o.y_m) +
             ", goal_x_m: " + FormatDouble(o.goal_x_m) + ", goal_y_m: " +
             FormatDouble(o.goal_y_m) + ", class: " + QuoteString(o.weight_class) + "}\n";
    }
    if (copy.initial->objects.empty()) out += "    []\n";
  }
  return out;
}

}  // namespace model
