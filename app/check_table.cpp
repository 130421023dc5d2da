#include "check_table.hpp"

#include <cmath>
#include <cstdio>

namespace kinefit::cli {
namespace {

// Millimetres and degrees read better in a table than metres and radians.
double displayScale(const std::string& unit, std::string* shown) {
  if (unit == "m") return *shown = "mm", 1000.0;
  if (unit == "m/frame") return *shown = "mm/frame", 1000.0;
  if (unit == "rad") return *shown = "deg", 180.0 / M_PI;
  *shown = unit;
  return 1.0;
}

std::string number(double value, const char* format = "%.3f") {
  if (!std::isfinite(value)) return "-";
  char text[48];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

void printCheckTable(const std::vector<CheckSummary>& summaries, std::ostream& out) {
  char line[320];
  std::snprintf(line, sizeof line, "%-18s %-9s %10s %6s %10s %10s %-18s %-6s %s\n", "check", "unit", "worst",
                "frame", "mean", "value", "threshold", "result", "detail");
  out << line;
  for (const CheckSummary& s : summaries) {
    std::string unit;
    const double k = displayScale(s.unit, &unit);
    const bool ratio = s.tested == "ratio";
    const std::string threshold = s.tested + (s.at_most ? " <= " : " >= ") +
                                  number(ratio ? s.threshold : s.threshold * k, ratio ? "%.3f" : "%.4g");
    std::snprintf(line, sizeof line, "%-18s %-9s %10s %6s %10s %10s %-18s %-6s %s\n", s.name.c_str(), unit.c_str(),
                  number(s.worst * k).c_str(), s.worst_frame >= 0 ? std::to_string(s.worst_frame).c_str() : "-",
                  number(s.mean * k).c_str(), number(ratio ? s.value : s.value * k).c_str(), threshold.c_str(),
                  s.pass ? "pass" : "FAIL", s.detail.c_str());
    out << line;
  }
}

void printCheckFailures(const std::vector<CheckSummary>& summaries, std::ostream& out) {
  for (const CheckSummary& s : summaries) {
    if (s.pass) continue;
    std::string unit;
    const double k = displayScale(s.unit, &unit);
    out << "FAIL " << s.name << ": worst " << number(s.worst * k) << " " << unit << " at frame " << s.worst_frame;
    if (!s.detail.empty()) out << " (" << s.detail << ")";
    if (s.tested == "ratio") {
      out << "; ratio " << number(s.value) << (s.at_most ? " > " : " < ") << number(s.threshold);
    } else {
      out << "; " << s.tested << " " << number(s.value * k) << " " << unit << (s.at_most ? " > " : " < ")
          << number(s.threshold * k, "%.4g");
    }
    out << "\n";
  }
}

}  // namespace kinefit::cli
