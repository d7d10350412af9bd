#pragma once
// What the report's numbers mean, once for report.json, report.md and report.html.
#include <string>

namespace report {

std::string metric_definitions_text();      // plain text (report.json)
std::string metric_definitions_markdown();  // the short table's columns (report.md)
std::string metric_definitions_html();      // a definition list (report.html)

}  // namespace report
