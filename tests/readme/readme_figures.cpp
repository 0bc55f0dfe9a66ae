// readme_figures: the README's figures table, generated from a `tihdp eval` results.json.
//
//   readme_figures RESULTS_JSON README_MD --print   print the table
//   readme_figures RESULTS_JSON README_MD --write   replace the table between the markers
//   readme_figures RESULTS_JSON README_MD --check   exit 1 (with a diff) if the README differs
//
// The table sits between a line starting with "<!-- figures:begin" and the line
// "<!-- figures:end -->". scripts/readme_figures.sh runs the default `build/apps/tihdp eval`
// and calls this program; the ctest `readme_figures` runs the script with --check, so the
// README's figures cannot drift from what the code produces.
//
// Format (stable on purpose: a diff shows only changed numbers): one row per scenario in the
// order of results.json, one "COR / TOCR" column per team except `random`, values to three
// decimals. The README's sentence before the table says the random team delivers nothing;
// --check and --write fail when that is no longer true, so the prose cannot drift either.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr const char* kBeginPrefix = "<!-- figures:begin";
constexpr const char* kEnd = "<!-- figures:end -->";
constexpr const char* kSkippedTeam = "random";

struct Cell {
  double cor = 0, tocr = 0;
};

struct Figures {
  std::vector<std::string> scenarios, teams;   // First-appearance order.
  std::map<std::string, std::string> label;    // Scenario -> "2L 1M 1H, 3 robots".
  std::map<std::pair<std::string, std::string>, Cell> cell;
  std::vector<std::string> random_delivered;   // Scenarios where `random` scored above 0.
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <typename T>
T Get(const nlohmann::json& row, const char* key, const std::string& where) {
  if (!row.contains(key)) throw std::runtime_error(where + ": missing \"" + key + "\"");
  return row.at(key).get<T>();
}

Figures ReadFigures(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  if (!j.contains("rows") || !j["rows"].is_array() || j["rows"].empty()) {
    throw std::runtime_error(path + ": no \"rows\" array");
  }
  Figures f;
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const nlohmann::json& r = j["rows"][i];
    const std::string where = path + ": rows[" + std::to_string(i) + "]";
    const auto scenario = Get<std::string>(r, "scenario", where);
    const auto team = Get<std::string>(r, "team", where);
    const Cell c{Get<double>(Get<nlohmann::json>(r, "cor", where), "value", where + ".cor"),
                 Get<double>(Get<nlohmann::json>(r, "tocr", where), "value", where + ".tocr")};
    if (!f.label.count(scenario)) {
      f.scenarios.push_back(scenario);
      f.label[scenario] = std::to_string(Get<int>(r, "light", where)) + "L " +
                          std::to_string(Get<int>(r, "medium", where)) + "M " +
                          std::to_string(Get<int>(r, "heavy", where)) + "H, " +
                          std::to_string(Get<int>(r, "robots", where)) + " robots";
    }
    if (team == kSkippedTeam) {
      if (c.cor > 0 || c.tocr > 0) f.random_delivered.push_back(scenario);
      continue;
    }
    if (std::find(f.teams.begin(), f.teams.end(), team) == f.teams.end()) f.teams.push_back(team);
    f.cell[{scenario, team}] = c;
  }
  return f;
}

std::string Fixed3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string Table(const Figures& f) {
  std::string out = "| scenario |";
  for (const std::string& t : f.teams) out += " " + t + " COR / TOCR |";
  out += "\n|---|";
  for (std::size_t i = 0; i < f.teams.size(); ++i) out += "---|";
  out += "\n";
  for (const std::string& s : f.scenarios) {
    out += "| " + f.label.at(s) + " |";
    for (const std::string& t : f.teams) {
      const auto it = f.cell.find({s, t});
      out += it == f.cell.end() ? " - |"
                                : " " + Fixed3(it->second.cor) + " / " + Fixed3(it->second.tocr) +
                                      " |";
    }
    out += "\n";
  }
  return out;
}

/// The README split around the generated block: [0, begin) ++ block ++ [end, size).
struct Split {
  std::size_t begin = 0;  ///< First byte after the begin marker's line.
  std::size_t end = 0;    ///< First byte of the end marker's line.
};

Split FindBlock(const std::string& text, const std::string& path) {
  std::vector<std::size_t> begins, ends;
  std::size_t pos = 0;
  int line = 0;
  std::vector<int> begin_lines, end_lines;
  while (pos < text.size()) {
    ++line;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string ln = text.substr(pos, eol - pos);
    if (ln.rfind(kBeginPrefix, 0) == 0) {
      begins.push_back(std::min(eol + 1, text.size()));
      begin_lines.push_back(line);
    } else if (ln == kEnd) {
      ends.push_back(pos);
      end_lines.push_back(line);
    }
    pos = eol + 1;
  }
  if (begins.size() != 1 || ends.size() != 1) {
    throw std::runtime_error(path + ": expected exactly one line starting with '" + kBeginPrefix +
                             "' and one line '" + kEnd + "', found " +
                             std::to_string(begins.size()) + " and " +
                             std::to_string(ends.size()));
  }
  if (ends[0] < begins[0]) {
    throw std::runtime_error(path + ":" + std::to_string(end_lines[0]) +
                             ": the end marker comes before the begin marker (line " +
                             std::to_string(begin_lines[0]) + ")");
  }
  return {begins[0], ends[0]};
}

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

int Run(const std::string& results, const std::string& readme, const std::string& mode) {
  const Figures f = ReadFigures(results);
  const std::string table = Table(f);
  if (mode == "--print") {
    std::cout << table;
    return 0;
  }
  int status = 0;
  if (!f.random_delivered.empty()) {
    std::string list;
    for (const auto& s : f.random_delivered) list += (list.empty() ? "" : ", ") + f.label.at(s);
    std::cerr << readme << ": the text before the figures says the random team delivers "
              << "nothing, but in " << results << " it scores above 0 on " << list
              << "; update that sentence (and this check in tests/readme/readme_figures.cpp)\n";
    status = 1;
  }
  const std::string text = ReadFile(readme);
  const Split b = FindBlock(text, readme);
  const std::string current = text.substr(b.begin, b.end - b.begin);
  // Blank lines around the table: a Markdown table directly next to an HTML comment line is
  // not parsed the same way by every renderer.
  const std::string block = "\n" + table + "\n";
  if (mode == "--write") {
    if (current != block) {
      std::ofstream out(readme + ".tmp", std::ios::binary | std::ios::trunc);
      out << text.substr(0, b.begin) << block << text.substr(b.end);
      out.close();
      if (!out || std::rename((readme + ".tmp").c_str(), readme.c_str()) != 0) {
        throw std::runtime_error(readme + ": cannot write");
      }
      std::cout << readme << ": figures updated\n";
    } else {
      std::cout << readme << ": figures already up to date\n";
    }
    return status;
  }
  if (mode != "--check") throw std::runtime_error("unknown mode '" + mode + "'");
  if (current != block) {
    std::cerr << readme << ": the figures table differs from a fresh `tihdp eval` ("
              << results << "); run scripts/readme_figures.sh to update it.\n";
    const auto old_lines = Lines(current), new_lines = Lines(block);
    for (std::size_t i = 0; i < std::max(old_lines.size(), new_lines.size()); ++i) {
      const std::string o = i < old_lines.size() ? old_lines[i] : "";
      const std::string n = i < new_lines.size() ? new_lines[i] : "";
      if (o == n) {
        std::cerr << "    " << o << "\n";
      } else {
        if (i < old_lines.size()) std::cerr << "  - " << o << "\n";
        if (i < new_lines.size()) std::cerr << "  + " << n << "\n";
      }
    }
    return 1;
  }
  if (status == 0) std::cout << readme << ": figures match " << results << "\n";
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: readme_figures RESULTS_JSON README_MD --print|--write|--check\n";
    return 2;
  }
  try {
    return Run(argv[1], argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::cerr << "readme_figures: " << e.what() << "\n";
    return 2;
  }
}
