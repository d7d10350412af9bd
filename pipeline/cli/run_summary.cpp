#include "pipeline/cli/run_summary.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pipeline/cli/progress.h"

namespace cli {
namespace {

// The run's stages, plus the command's own: startup (before main), load and write, as timed.
nlohmann::json seconds_json(const pipeline::RunSummary& s, const CommandSeconds& command) {
  nlohmann::json times = nlohmann::json::object();
  double total = std::max(command.load, 0.0) + std::max(command.write, 0.0);
  if (command.startup >= 0) times["startup"] = command.startup;
  if (command.load >= 0) times["load"] = command.load;
  for (const auto& t : s.times) {
    times[t.stage] = t.seconds;
    total += t.seconds;
  }
  if (command.write >= 0) times["write"] = command.write;
  const double process = command.total >= 0 ? command.total : seconds_since_process_start();
  times["total"] = process >= 0 ? process : total;
  return times;
}

// " (baseColorTexture, normalTexture)": the transferred slots, for the summary.
std::string bake_detail(const pipeline::RunSummary& s) {
  if (s.transferred_slots.empty()) return "";
  std::string slots;
  for (const std::string& slot : s.transferred_slots) slots += (slots.empty() ? "" : ", ") + slot;
  return " (" + slots + ")";
}

}  // namespace

double seconds_since_process_start() {
  std::ifstream stat("/proc/self/stat"), uptime("/proc/uptime");
  std::string line;
  double now = 0.0;
  if (!std::getline(stat, line) || !(uptime >> now)) return -1.0;
  std::istringstream fields(line.substr(line.rfind(')') + 2));  // after "pid (name) "
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i)
    if (i == 22) return now - std::stod(field) / static_cast<double>(sysconf(_SC_CLK_TCK));
  return -1.0;
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string seconds_text(double seconds) {
  if (seconds >= 0 && seconds < 0.995) return fixed(seconds, 2) + " s";
  return format_duration(seconds);
}

nlohmann::json summary_json(const pipeline::RunSummary& s, const CommandSeconds& seconds) {
  const nlohmann::json times = seconds_json(s, seconds);
  const auto& m = s.metrics;
  nlohmann::json rounds = nlohmann::json::array();
  for (const pipeline::SeamRound& round : s.rounds)
    rounds.push_back({{"predicted_E_d", round.predicted}, {"target_predicted_E_d", round.target},
                      {"E_d", round.layout}, {"seam_edges", round.seam_edges}, {"solves", round.solves}});
  return {{"file", s.file},
          {"faces", s.faces},
          {"selected_nodes", s.selected_nodes},
          {"seam_edges", s.seam_edges},
          {"seam_length", s.seam_length},
          {"seam_length_normalized", s.seam_length_normalized},
          {"visible_seam_length", s.visible_seam_length},
          {"neck_cut_length", s.neck_cut_length},
          {"paper_seam_edges", s.paper_seam_edges},
          {"max_distortion", s.max_distortion},
          {"E_d", s.E_d},
          {"predicted_E_d", s.predicted_E_d},
          {"layout_E_d", s.layout_E_d},
          {"bound_met", s.bound_met},
          {"charts", s.charts},
          {"atlas_cut_edges", s.atlas_cut_edges},
          {"neck_pieces", s.neck_pieces},
          {"overlap_pieces", s.overlap_pieces},
          {"uv_float_repairs", s.uv_float_repairs},
          {"added_branches", s.added_branches},
          {"pruned_branches", s.pruned_branches},
          {"shortened_paths", s.shortened_paths},
          {"split_failed_charts", s.split_failed_charts},
          {"predictions", s.predictions},
          {"flatten_rounds", s.flatten_rounds},
          {"flatten_solves", s.flatten_solves},
          {"seam_start", s.seam_start},
          {"rounds", rounds},
          {"reused_charts", s.reused_charts},
          {"method", s.method},
          {"bake", pipeline::to_string(s.bake)},
          {"flipped_triangles", m.flipped_triangles},
          {"angle_distortion_mean", m.angle_distortion_mean},
          {"area_distortion_mean", m.area_distortion_mean},
          {"stretch_l2", m.stretch_l2},
          {"symmetric_dirichlet_mean", m.symmetric_dirichlet_mean},
          {"utilization", s.utilization},
          {"pages", s.pages},
          {"atlas_resolution", s.atlas_resolution},
          {"seconds", times},
          {"seconds_total", times["total"]},
          {"warnings", s.warnings}};
}

std::string summary_text(const std::string& in, const std::string& out, const pipeline::RunSummary& s,
                         const CommandSeconds& seconds) {
  const auto& m = s.metrics;
  std::ostringstream text;
  text << "texflat: " << in << " -> " << out << "\n"
       << "  faces " << s.faces << ", selected nodes " << s.selected_nodes << ", seam edges " << s.seam_edges
       << ", charts " << s.charts << "\n"
       << "  E_d " << fixed(s.E_d, 3) << (s.bound_met ? "" : " (above the bound)") << ", seam "
       << fixed(s.seam_length_normalized, 2) << " \u221Aarea, ABF++ chart solves " << s.flatten_solves << "\n"
       << "  angle error " << fixed(m.angle_distortion_mean, 2) << "\u00B0, area distortion "
       << fixed(m.area_distortion_mean, 3) << ", L2 stretch " << fixed(m.stretch_l2, 3) << ", flips "
       << m.flipped_triangles << ", utilization " << fixed(s.utilization, 2)
       << (s.pages > 1 ? " over " + std::to_string(s.pages) + " pages of " + std::to_string(s.atlas_resolution) + "^2" : "")
       << "\n"
       << "  bake " << pipeline::to_string(s.bake) << bake_detail(s) << "\n"
       << "  time";
  const nlohmann::json times = seconds_json(s, seconds);
  auto stage = [&](const std::string& name) {
    if (times.contains(name)) text << " " << name << " " << seconds_text(times[name].get<double>());
  };
  stage("startup");
  stage("load");
  for (const auto& t : s.times) stage(t.stage);
  stage("write");
  text << ", total " << seconds_text(times["total"].get<double>()) << "\n";
  for (const auto& w : s.warnings) text << "  warning: " << w << "\n";
  return text.str();
}

}  // namespace cli
