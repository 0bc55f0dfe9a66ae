#include "analysis/specifications/spec_file.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

namespace analysis::specifications {
namespace {

constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20;

std::string Format(const std::string& source, int line, const std::string& field,
                   const std::string& reason) {
  std::string out = source.empty() ? std::string("<specifications>") : source;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!field.empty()) out += field + ": ";
  return out + reason;
}

std::string Shown(std::string_view s) {
  std::string out;
  for (char ch : s.substr(0, 60)) {
    const auto c = static_cast<unsigned char>(ch);
    out += (c < 0x20 || c == 0x7f) ? '?' : ch;
  }
  if (s.size() > 60) out += "...";
  return out;
}

int LineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() || m.line < 0 ? 0 : m.line + 1;
}

const char* KindName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "a scalar";
    default: return "empty";
  }
}

bool ValidName(std::string_view s) {
  if (s.empty() || s.size() > 100) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(int line, const std::string& field, const std::string& reason) const {
    throw SpecFileError(source_, line, field, reason);
  }

  /// The map's entries; unknown or repeated keys are errors.
  std::vector<std::pair<std::string, YAML::Node>> Entries(const YAML::Node& map, const std::string& field,
                                                          std::initializer_list<std::string_view> known) const {
    if (!map.IsMap()) Fail(LineOf(map), field, std::string("expected a map, got ") + KindName(map));
    std::vector<std::pair<std::string, YAML::Node>> out;
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      const std::string path = field.empty() ? key : field + "." + key;
      bool ok = false;
      std::string list;
      for (std::string_view k : known) {
        ok = ok || k == key;
        list += (list.empty() ? "" : ", ") + std::string(k);
      }
      if (!ok) Fail(LineOf(kv.first), path, "unknown key '" + Shown(key) + "' (known: " + list + ")");
      if (!seen.insert(key).second) Fail(LineOf(kv.first), path, "duplicate key");
      out.emplace_back(key, kv.second);
    }
    return out;
  }

  std::string String(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) Fail(LineOf(n), field, std::string("expected a string, got ") + KindName(n));
    return n.Scalar();
  }

 private:
  const std::string& source_;
};

}  // namespace

SpecFileError::SpecFileError(const std::string& source, int line, const std::string& field,
                             const std::string& reason)
    : std::invalid_argument(Format(source, line, field, reason)), line_(line) {}

SpecificationSet LoadSpecificationsFromString(std::string_view yaml, const std::string& source) {
  const Reader r(source);
  if (yaml.size() > kMaxInputBytes) r.Fail(0, "", "input is larger than the limit of 1 MiB");
  if (yaml.find('\0') != std::string_view::npos) r.Fail(0, "", "NUL byte in the file");
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    r.Fail(e.mark.is_null() || e.mark.line < 0 ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) {
    r.Fail(0, "", "empty document: expected 'version' and 'specifications'");
  }
  SpecificationSet set;
  set.source = source;
  bool has_version = false, has_specs = false;
  for (const auto& [key, value] : r.Entries(root, "", {"version", "specifications"})) {
    if (key == "version") {
      has_version = true;
      const std::string v = value.IsScalar() ? value.Scalar() : std::string(KindName(value));
      if (v != "1") r.Fail(LineOf(value), "version", "unsupported version '" + Shown(v) + "' (supported: 1)");
      continue;
    }
    has_specs = true;
    if (!value.IsSequence()) {
      r.Fail(LineOf(value), "specifications", std::string("expected a list, got ") + KindName(value));
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < value.size(); ++i) {
      const YAML::Node item = value[i];
      const std::string field = "specifications[" + std::to_string(i) + "]";
      Specification spec;
      bool has_name = false, has_formula = false;
      int name_line = LineOf(item);
      std::string formula_text;
      YAML::Node formula_node;
      for (const auto& [k, v] : r.Entries(item, field, {"name", "formula", "description"})) {
        const std::string path = field + "." + k;
        if (k == "name") {
          has_name = true;
          spec.name = r.String(v, path);
          name_line = LineOf(v);
          if (!ValidName(spec.name)) {
            r.Fail(name_line, path, "name '" + Shown(spec.name) +
                                        "' must be 1 to 100 characters of A-Z a-z 0-9 _ -");
          }
        } else if (k == "formula") {
          has_formula = true;
          formula_text = r.String(v, path);
          formula_node = v;
        } else {
          spec.description = r.String(v, path);
        }
      }
      if (!has_name) r.Fail(LineOf(item), field, "missing field 'name'");
      if (!has_formula) r.Fail(LineOf(item), field, "missing field 'formula'");
      if (!names.insert(spec.name).second) {
        r.Fail(name_line, field + ".name", "duplicate specification name '" + spec.name + "'");
      }
      spec.line = LineOf(formula_node);
      try {
        spec.formula = ParseFormula(formula_text);
      } catch (const FormulaError& e) {
        r.Fail(spec.line, field + ".formula", e.what());
      }
      set.specs.push_back(std::move(spec));
    }
    if (set.specs.empty()) r.Fail(LineOf(value), "specifications", "empty list: expected at least one");
  }
  if (!has_version) r.Fail(LineOf(root), "version", "missing field (expected 'version: 1')");
  if (!has_specs) r.Fail(LineOf(root), "specifications", "missing field");
  return set;
}

SpecificationSet LoadSpecifications(const std::string& name_or_path) {
  if (name_or_path == "default") {
    return LoadSpecificationsFromString(DefaultSpecificationsYaml(), "default_specs.yaml");
  }
  if (name_or_path == "performance") {
    return LoadSpecificationsFromString(PerformanceSpecificationsYaml(), "performance_specs.yaml");
  }
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) {
    throw SpecFileError(name_or_path, 0, "", "cannot open the file (known names: default, performance)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadSpecificationsFromString(text.str(), name_or_path);
}

}  // namespace analysis::specifications
