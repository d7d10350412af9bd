#include "pipeline/cli/run_summary.h"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "abf/flatten.h"
#include "seams/mesh/geometry.h"
#include "texture/io/material_textures.h"

namespace cli {
namespace {

// The run's stages, plus the command's own: startup (before main), load and write.
nlohmann::json seconds_json(const pipeline::RunResult& r, const CommandSeconds& command) {
  nlohmann::json times = nlohmann::json::object();
  double total = command.load + command.write;
  if (command.startup >= 0) times["startup"] = command.startup;
  times["load"] = command.load;
  for (const auto& t : r.times) {
    times[t.stage] = t.seconds;
    total += t.seconds;
  }
  times["write"] = command.write;
  const double process = seconds_since_process_start();
  times["total"] = process >= 0 ? process : total;
  return times;
}

// " (baseColorTexture, normalTexture)": the transferred slots, for the summary.
std::string bake_detail(const pipeline::RunResult& r) {
  if (r.transferred.empty()) return "";
  std::string slots;
  for (const pipeline::TransferredTexture& t : r.transferred) slots += (slots.empty() ? "" : ", ") + io::slot_name(t.slot);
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

nlohmann::json summary_json(const io::Model& model, const pipeline::RunResult& r, const CommandSeconds& seconds) {
  const nlohmann::json times = seconds_json(r, seconds);
  const auto& m = r.metrics;
  const double seam_length = r.cut.seams.total_length + r.packing.added_seam_length;
  const double area = mesh::face_areas(r.prepared.surface).sum();
  nlohmann::json rounds = nlohmann::json::array();
  for (const pipeline::SeamRound& round : r.rounds)
    rounds.push_back({{"predicted_E_d", round.predicted}, {"target_predicted_E_d", round.target},
                      {"E_d", round.layout}, {"seam_edges", round.seam_edges}, {"solves", round.solves}});
  return {{"file", model.source.string()},
          {"faces", r.prepared.surface.num_faces()},
          {"selected_nodes", r.cut.seams.selected_nodes},
          {"seam_edges", r.cut.seams.seam_edges + r.packing.added_seam_edges},
          {"seam_length", seam_length},
          {"seam_length_normalized", area > 0 ? seam_length / std::sqrt(area) : 0.0},
          {"neck_cut_length", r.packing.added_seam_length},
          {"paper_seam_edges", r.paper_seam_edges},
          {"max_distortion", r.max_distortion},
          {"E_d", 4.0 * m.symmetric_dirichlet_mean},
          {"predicted_E_d", r.seam_search.predicted_energy},
          {"layout_E_d", r.layout_distortion},
          {"bound_met", r.bound_met},
          {"charts", r.packing.charts},
          {"atlas_cut_edges", r.packing.added_seam_edges},
          {"neck_pieces", r.packing.neck_pieces},
          {"overlap_pieces", r.packing.overlap_pieces},
          {"uv_float_repairs", r.packing.float_repairs},
          {"added_branches", r.added_branches},
          {"pruned_branches", r.pruned_branches},
          {"predictions", r.predictions},
          {"flatten_rounds", r.flatten_rounds},
          {"flatten_solves", r.flatten_solves},
          {"seam_start", r.seam_start},
          {"rounds", rounds},
          {"reused_charts", r.reused_charts},
          {"method", abf::to_string(r.flattening.method_used)},
          {"bake", to_string(r.bake)},
          {"flipped_triangles", m.flipped_triangles},
          {"angle_distortion_mean", m.angle_distortion_mean},
          {"area_distortion_mean", m.area_distortion_mean},
          {"stretch_l2", m.stretch_l2},
          {"symmetric_dirichlet_mean", m.symmetric_dirichlet_mean},
          {"utilization", r.packing.utilization},
          {"seconds", times},
          {"seconds_total", times["total"]},
          {"warnings", r.warnings}};
}

std::string summary_text(const std::string& in, const std::string& out, const pipeline::RunResult& r,
                         const nlohmann::json& summary) {
  const auto& m = r.metrics;
  std::ostringstream text;
  text << std::fixed << std::setprecision(3) << "texflat: " << in << " -> " << out << "\n"
       << "  faces " << summary["faces"] << ", selected nodes " << summary["selected_nodes"] << ", seam edges "
       << summary["seam_edges"] << ", charts " << summary["charts"] << "\n"
       << "  E_d " << summary["E_d"].get<double>() << (r.bound_met ? "" : " (above the bound)") << ", seam / sqrt(area) "
       << summary["seam_length_normalized"].get<double>() << ", ABF++ chart solves " << r.flatten_solves << "\n"
       << "  angle error " << m.angle_distortion_mean << " deg, area distortion " << m.area_distortion_mean
       << ", L2 stretch " << m.stretch_l2 << ", flips " << m.flipped_triangles << ", utilization "
       << r.packing.utilization << "\n"
       << "  bake " << pipeline::to_string(r.bake) << bake_detail(r) << "\n"
       << std::setprecision(2) << "  time";
  const nlohmann::json& seconds = summary["seconds"];
  auto stage = [&](const std::string& name) {
    if (seconds.contains(name)) text << " " << name << " " << seconds[name].get<double>() << " s";
  };
  stage("startup");
  stage("load");
  for (const auto& t : r.times) stage(t.stage);
  stage("write");
  text << ", total " << seconds["total"].get<double>() << " s\n";
  for (const auto& w : r.warnings) text << "  warning: " << w << "\n";
  return text.str();
}

}  // namespace cli
