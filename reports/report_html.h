#pragma once
// The self-contained HTML of the report (reports/html/: the page, its script and the pinned
// Vega, Vega-Lite and vega-embed builds that scripts/setup_web.sh installs): one file that
// opens offline, the data inlined (reports/html/SCHEMA.md says how).

#include <string>

namespace reports {

/// The folder of report_template.html, report.js and node_modules/ in the source tree
/// (compiled in), or $TIHDP_WEB_DIR if set.
std::string DefaultWebDir();

/// Checks that every file the page needs is in `web_dir`. @return "" or the reason, naming
/// the missing file and the command that installs it.
std::string CheckWebDir(const std::string& web_dir);

/// The page with `report_json` inlined (every '<' written as \u003c, which keeps it valid JSON
/// and unable to close its script tag). @throws std::runtime_error naming a missing or
/// unreadable file, or a template without its markers.
std::string AssembleReportHtml(const std::string& report_json, const std::string& web_dir);

}  // namespace reports
