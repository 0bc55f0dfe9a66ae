#include "reports/report_html.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace reports {
namespace {

constexpr const char* kVendor[] = {"node_modules/vega/build/vega.min.js",
                                   "node_modules/vega-lite/build/vega-lite.min.js",
                                   "node_modules/vega-embed/build/vega-embed.min.js"};

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read (run scripts/setup_web.sh)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Replace(std::string& text, const std::string& marker, const std::string& with,
             const std::string& source) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) throw std::runtime_error(source + ": has no marker " + marker);
  text.replace(at, marker.size(), with);
}

}  // namespace

std::string DefaultWebDir() {
  if (const char* env = std::getenv("TIHDP_WEB_DIR"); env != nullptr && *env != '\0') return env;
  return std::string(TIHDP_SOURCE_DIR) + "/reports/html";
}

std::string CheckWebDir(const std::string& dir) {
  std::vector<std::string> files = {"report_template.html", "report.js"};
  for (const char* v : kVendor) files.emplace_back(v);
  for (const std::string& f : files) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dir + "/" + f, ec)) {
      return dir + "/" + f + ": missing (the report's page needs it; scripts/setup_web.sh "
                             "installs the pinned Vega builds)";
    }
  }
  return "";
}

std::string AssembleReportHtml(const std::string& report_json, const std::string& dir) {
  const std::string template_path = dir + "/report_template.html";
  std::string page = Read(template_path);
  std::string vendor;
  for (const char* v : kVendor) vendor += Read(dir + "/" + v) + "\n";
  std::string data;
  data.reserve(report_json.size());
  for (char c : report_json) {
    if (c == '<') {
      data += "\\u003c";
    } else {
      data += c;
    }
  }
  // Replace the data last: it is the largest and must not be searched for markers.
  Replace(page, "/*@@VENDOR_JS@@*/", "/*@@VENDOR_SLOT@@*/", template_path);
  Replace(page, "/*@@REPORT_JS@@*/", Read(dir + "/report.js"), template_path);
  Replace(page, "/*@@VENDOR_SLOT@@*/", vendor, template_path);
  Replace(page, "@@REPORT_DATA@@", data, template_path);
  return page;
}

}  // namespace reports
