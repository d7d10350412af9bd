#include "pipeline/cli/cli.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iomanip>
#include <memory>
#include <sstream>
#include <chrono>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "pipeline/cli/batch_command.h"
#include "pipeline/cli/batch_manifest_command.h"
#include "pipeline/cli/cli_flags.h"
#include "pipeline/cli/model_io.h"
#include "pipeline/cut_surface.h"
#include "pipeline/describe.h"
#include "pipeline/prepare.h"
#include "pipeline/cli/progress.h"
#include "pipeline/cli/run_summary.h"
#include "pipeline/summary.h"
#include "pipeline/report/report.h"
#include "pipeline/run.h"
#include "pipeline/uv_layout.h"
#include "texture/io/image_io.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"
#include "seams/mesh/shapes.h"
#include "texture/io/load_model.h"
#include "texture/io/write_gltf.h"

namespace cli {
namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 1;

double startup_seconds = -1.0;  // seconds_since_process_start() when run_cli began

void add_info(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print vertices, faces, components, boundary loops, genus and defects");
  static std::string file;
  static bool json = false;
  static InputFlags input;
  cmd->add_option("FILE", file, "Model: .glb .gltf .obj .ply .off, or - (stdin, with --input-format)")->required();
  input.add(cmd);
  cmd->add_flag("--json", json, "Print JSON instead of text");
  cmd->callback([] {
    const io::Model model = load_input(file, input.format);
    const pipeline::PreparedSurface prepared = pipeline::prepare_surface(model);
    const pipeline::ModelDescription d = pipeline::describe(model, prepared);
    std::cout << (json ? pipeline::to_json(d) + "\n" : pipeline::to_text(d));
  });
}

void add_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand("convert", "Convert a model to .glb or .gltf, keeping what it has");
  static std::string in, out;
  static bool force = false;
  static InputFlags input;
  cmd->add_option("IN", in, "Input model, or - (stdin, with --input-format)")->required();
  cmd->add_option("OUT", out, "Output .glb or .gltf, or - (GLB on stdout)")->required();
  input.add(cmd);
  cmd->add_flag("--force", force, "Replace an existing output (never the input)");
  cmd->callback([] {
    const io::Model model = load_input(in, input.format);
    io::WriteOptions options;
    options.replace = force;
    if (out == kStream) write_glb_to_stdout([&](const std::filesystem::path& glb) { io::write_gltf(model, nullptr, glb, options); });
    else io::write_gltf(model, nullptr, out, options);
  });
}


void add_seams(CLI::App& app) {
  auto* cmd = app.add_subcommand("seams", "Cut spanning-tree seams (Sheffer 2002) and print the paper's counts");
  static std::string file, out;
  static bool json = false, force = false;
  static SeamFlags flags;
  static InputFlags input;
  cmd->add_option("IN", file, "Model, or - (stdin, with --input-format)")->required();
  input.add(cmd);
  cmd->add_option("-o,--output", out, "Also write the surface with its seam vertices coloured blue (.glb/.gltf)");
  cmd->add_flag("--force", force, "Replace an existing output");
  cmd->add_flag("--json", json, "Print JSON (faces, selected_nodes, seam_edges, seam_length, seconds)");
  flags.add(cmd);
  cmd->callback([] {
    const io::Model model = load_input(file, input.format);
    if (!out.empty()) io::check_gltf_output(model, out, force);
    const pipeline::PreparedSurface prepared = pipeline::prepare_surface(model);
    pipeline::CutOptions options;
    options.seams = flags.options();
    const pipeline::CutSurface cut = pipeline::cut_surface(prepared, options);
    const auto& s = cut.seams;
    if (!out.empty()) {
      // A coloured edge strip: vertices on seams blue, the rest light grey (COLOR_0).
      mesh::TriMesh shown;
      shown.V = prepared.surface.V;
      shown.F = prepared.surface.F;
      shown.C = Eigen::MatrixXd::Constant(shown.num_vertices(), 4, 0.8);
      shown.C.col(3).setOnes();
      for (int e : s.edges)
        for (int k = 0; k < 2; ++k) shown.C.row(prepared.topology.EV(e, k)) << 0.02, 0.1, 0.9, 1.0;
      io::WriteOptions write;
      write.replace = force;
      io::Model seams_model = io::model_from_mesh(shown, "seams");
      seams_model.input_files = model.input_files;
      io::write_gltf(seams_model, nullptr, out, write);
    }
    nlohmann::json j = {{"file", model.source.string()},
                        {"faces", prepared.surface.num_faces()},
                        {"selected_nodes", s.selected_nodes},
                        {"terminals", s.terminals},
                        {"seam_edges", s.seam_edges},
                        {"seam_length", s.total_length},
                        {"genus_loop_edges", s.genus_loop_edges},
                        {"charts", static_cast<int>(mesh::component_stats(
                                       mesh::build_edge_topology(cut.cut.mesh.F, cut.cut.mesh.num_vertices()),
                                       cut.cut.mesh.F).size())},
                        {"seconds", s.seconds_total}};
    if (json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << model.source.string() << ": " << j["faces"] << " faces, " << s.selected_nodes << " selected nodes, " << s.seam_edges
                << " seam edges, seam length " << s.total_length << ", " << j["charts"] << " charts, "
                << s.seconds_total << " s\n";
    }
  });
}

// texflat flatten --max-distortion B: run's seams to the bound, ABF++ and refinement, the
// charts side by side as flatten writes them.
void flatten_within_bound(const io::Model& model, const std::string& out, const pipeline::CutOptions& cut,
                          double length_weight, double max_distortion, bool json, bool force, Progress& progress) {
  pipeline::RunOptions options;
  options.cut = cut;
  options.max_distortion = max_distortion;
  options.refine_options.length_weight = length_weight;
  show_progress(progress, options);
  const pipeline::RunResult r = pipeline::flatten_to_bound(model, options);
  progress.start("write");
  const io::UvLayout layout = pipeline::uv_layout(model, r.prepared, r.cut.cut, pipeline::unit_square_uv(r.flat_uv));
  io::WriteOptions write;
  write.replace = force;
  io::write_gltf(model, &layout, out, write);
  progress.finish();
  const nlohmann::json j = {{"file", model.source.string()}, {"output", out},
                            {"faces", r.prepared.surface.num_faces()}, {"seam_edges", r.cut.seams.seam_edges},
                            {"charts", r.flattening.components}, {"method", abf::to_string(r.flattening.method_used)},
                            {"max_distortion", max_distortion}, {"E_d", r.layout_distortion},
                            {"bound_met", r.bound_met}, {"flatten_solves", r.flatten_solves},
                            {"flatten_rounds", r.flatten_rounds}, {"warnings", r.warnings}};
  if (json)
    std::cout << j.dump(2) << "\n";
  else
    std::cout << model.source.string() << " -> " << out << ": " << r.flattening.components << " charts, E_d "
              << r.layout_distortion << (r.bound_met ? "" : " (above the bound)") << "\n";
}

void add_flatten(CLI::App& app) {
  auto* cmd = app.add_subcommand("flatten", "Cut seams where needed, flatten by ABF++ (or LSCM), write TEXCOORD_0");
  static std::string in, out, method = "abf";
  static bool refine = false, no_refine = false, always_cut = false, json = false, force = false;
  static double length_weight = 0.7, max_distortion = 0.0;
  static SeamFlags flags;
  static ProgressFlags progress_flags;
  static InputFlags input;
  cmd->add_option("IN", in, "Input model, or - (stdin, with --input-format)")->required();
  cmd->add_option("-o,--output", out, "Output .glb or .gltf")->required();
  input.add(cmd);
  cmd->add_option("--method", method, "abf (ABF++, LSCM fallback) or lscm")->check(CLI::IsMember({"abf", "lscm"}));
  cmd->add_flag("--refine", refine, "Refine lengths after flattening (Ceres)");
  cmd->add_flag("--no-refine", no_refine, "Do not refine (default for flatten)");
  cmd->add_option("--length-weight", length_weight, "Refinement: 1 = lengths only, 0 = angles only")->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--cut", always_cut, "Cut spanning-tree seams even where the input is already a disk");
  cmd->add_option("--max-distortion", max_distortion,
                  "Seams to this bound on the refined E_d instead (as texflat run; implies --refine); 0: off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", json, "Print a JSON summary");
  cmd->add_flag("--force", force, "Replace an existing output");
  flags.add(cmd);
  progress_flags.add(cmd);
  cmd->callback([] {
    if (!force && std::filesystem::exists(out)) throw mesh::InvalidInput(out + ": exists (use --force to replace it)");
    pipeline::CutOptions cut_options;
    cut_options.seams = flags.options();
    cut_options.skip_if_disks = !always_cut;
    const auto progress = progress_flags.make();
    progress->start("load");
    const io::Model model = load_input(in, input.format);
    io::check_gltf_output(model, out, force);
    progress->start("prepare");
    const pipeline::PreparedSurface prepared = pipeline::prepare_surface(model);
    check_max_distortion(max_distortion);
    if (max_distortion > 0) {
      flatten_within_bound(model, out, cut_options, length_weight, max_distortion, json, force, *progress);
      return;
    }
    progress->start("seams");
    const pipeline::CutSurface cut = pipeline::cut_surface(prepared, cut_options);
    abf::AbfOptions abf_options;
    abf_options.method = method == "lscm" ? abf::Method::lscm : abf::Method::abf;
    if (progress->enabled()) abf_options.progress = progress->callback();
    progress->start("flatten");
    const abf::Flattening flat = abf::flatten(cut.cut.mesh, abf_options);
    Eigen::MatrixXd uv = flat.UV;
    nlohmann::json j = {{"file", model.source.string()}, {"output", out}, {"faces", prepared.surface.num_faces()},
                        {"seam_edges", cut.seams.seam_edges}, {"charts", flat.components},
                        {"method", abf::to_string(flat.method_used)}, {"flipped_triangles", flat.flipped_triangles},
                        {"seconds_solve", flat.seconds_solve}, {"seconds_layout", flat.seconds_layout},
                        {"warnings", flat.warnings}};
    if (refine && !no_refine) {
      abf::RefineOptions refine_options;
      refine_options.length_weight = length_weight;
      if (progress->enabled()) refine_options.progress = progress->callback();
      progress->start("refine");
      const abf::RefineResult refined = abf::refine_lengths(cut.cut.mesh, uv, refine_options, flat.vertex_rank);
      uv = refined.UV;
      j["refine"] = {{"energy_before", refined.energy_before}, {"energy_after", refined.energy_after},
                     {"iterations", refined.iterations}, {"seconds", refined.seconds},
                     {"flipped_after", refined.flipped_after}, {"termination", abf::to_string(refined.termination)}};
    }
    progress->start("write");
    const io::UvLayout layout = pipeline::uv_layout(model, prepared, cut.cut, pipeline::unit_square_uv(uv));
    io::WriteOptions write;
    write.replace = force;
    io::write_gltf(model, &layout, out, write);
    progress->finish();
    if (json) std::cout << j.dump(2) << "\n";
    else std::cout << model.source.string() << " -> " << out << ": " << flat.components << " charts, " << j["method"] << ", "
                   << flat.flipped_triangles << " flipped\n";
  });
}

std::vector<double> parse_radii(const std::string& text) {
  std::vector<double> radii;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      const double r = std::stod(item, &used);
      if (used != item.size() || !(r >= 0)) throw std::invalid_argument(item);
      radii.push_back(r);
    } catch (const std::exception&) {
      throw mesh::InvalidInput("--r: '" + item + "' is not a non-negative number");
    }
  }
  if (radii.empty()) throw mesh::InvalidInput("--r: no radius given");
  return radii;
}

void add_report(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Distortion before and after cutting: report.json, report.md, report.html");
  static std::string in, dir, radii = "1";
  static bool no_pictures = false, force = false;
  static double max_distortion = pipeline::RunOptions{}.max_distortion;
  static ProgressFlags progress_flags;
  static InputFlags input;
  static HideFlags hide;
  cmd->add_option("IN", in, "Input model, or - (stdin, with --input-format)")->required();
  cmd->add_option("-o,--output", dir, "Output folder")->required();
  input.add(cmd);
  cmd->add_option("--max-distortion", max_distortion,
                  "The final run's seams: the shortest found with E_d at most this; 0: no such run")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  hide.add(cmd);
  cmd->add_option("--r", radii, "Comma-separated region radii of the spanning-tree runs, e.g. 1,2");
  cmd->add_flag("--no-pictures", no_pictures, "Skip the rendered panels");
  cmd->add_flag("--force", force, "Replace an existing report");
  progress_flags.add(cmd);
  cmd->callback([] {
    report::ReportOptions options;
    check_max_distortion(max_distortion);
    options.run.max_distortion = max_distortion;
    options.run.hide = hide.options();
    options.radii = parse_radii(radii);
    options.pictures = !no_pictures;
    options.replace = force;
    report::check_report_folder(dir, force);
    const auto progress = progress_flags.make();
    progress->start("load");
    const io::Model model = load_input(in, input.format);
    report_with_progress(*progress, model, options, dir);
    std::cout << "texflat: report in " << dir << "/report.html\n";
  });
}

void add_sample(CLI::App& app) {
  auto* cmd = app.add_subcommand("sample", "Write a built-in model: the default, a closed sphere with six sharp horns, or a bumpy sphere");
  static std::string out, shape = "spiky";
  static int subdivisions = 4, faces = 100000;
  static bool force = false;
  cmd->add_option("OUT", out, "Output .glb or .gltf")->required();
  cmd->add_option("--shape", shape, "spiky: a sphere with six horns; bumpy: a sphere with many small bumps")
      ->check(CLI::IsMember({"spiky", "bumpy"}))
      ->capture_default_str();
  cmd->add_option("--subdivisions", subdivisions, "spiky: icosphere subdivisions (20 * 4^n faces)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--faces", faces, "bumpy: about this many faces")->check(CLI::Range(100, 20000000))->capture_default_str();
  cmd->add_flag("--force", force, "Replace an existing output");
  cmd->callback([] {
    if (!force && std::filesystem::exists(out)) throw mesh::InvalidInput(out + ": exists (use --force to replace it)");
    const bool bumpy = shape == "bumpy";
    const mesh::TriMesh mesh = bumpy ? mesh::make_bumpy_sphere(faces) : mesh::make_spiky_sphere(subdivisions);
    io::WriteOptions write;
    write.replace = force;
    io::write_gltf(io::model_from_mesh(mesh, bumpy ? "bumpy_sphere" : "spiky_sphere"), nullptr, out, write);
  });
}

// texflat run's checks before any work: the output (a file, or "-": stdout, which then takes
// the GLB alone) and the report folder.
void check_run_output(const io::Model& model, const std::string& out, const std::string& report_dir, bool json,
                      bool force) {
  if (out == kStream) {
    if (json) throw mesh::InvalidInput("-o - writes the model on stdout: --json cannot share it (the summary goes to stderr)");
  } else {
    io::check_gltf_output(model, out, force);
  }
  if (!report_dir.empty()) report::check_report_folder(report_dir, force);
}

void write_run_output(const io::Model& model, const pipeline::RunResult& r, const std::string& out,
                      pipeline::WriteResultOptions options, bool force) {
  options.replace = force;
  if (out == kStream)
    write_glb_to_stdout([&](const std::filesystem::path& glb) { pipeline::write_result(model, r, glb, options); });
  else
    pipeline::write_result(model, r, out, options);
}

void add_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "The whole pipeline (also: texflat IN -o OUT): seams, ABF++, refine, atlas, bake, glTF");
  static std::string in, out, report_dir;
  static bool json = false, force = false;
  static RunFlags run_flags;
  static ProgressFlags progress_flags;
  static InputFlags input;
  cmd->add_option("IN", in, "Input model, or - (stdin, with --input-format)")->required();
  cmd->add_option("-o,--output", out, "Output .glb (images embedded) or .gltf, or - (GLB on stdout)")->required();
  input.add(cmd);
  run_flags.add(cmd);
  cmd->add_flag("--json", json, "Print the summary as JSON on stdout (not with -o -)");
  cmd->add_flag("--force", force, "Replace an existing output");
  progress_flags.add(cmd, "No progress and no summary on stderr");
  cmd->add_option("--report", report_dir, "Also write the distortion report into this folder");
  cmd->callback([] {
    if (!force && out != kStream && std::filesystem::exists(out))
      throw mesh::InvalidInput(out + ": exists (use --force to replace it)");
    const pipeline::RunOptions options = run_flags.run_options();
    const auto progress = progress_flags.make();
    progress->start("load");
    const auto load_start = std::chrono::steady_clock::now();
    const io::Model model = load_input(in, input.format);
    check_run_output(model, out, report_dir, json, force);
    const double load_seconds = mesh::seconds_since(load_start);
    pipeline::RunOptions shown = options;
    show_progress(*progress, shown);
    const pipeline::RunResult r = pipeline::run(model, shown);
    progress->start("write");
    const auto write_start = std::chrono::steady_clock::now();
    write_run_output(model, r, out, run_flags.write_options(), force);
    const double write_seconds = mesh::seconds_since(write_start);
    if (!report_dir.empty()) {
      report::ReportOptions report_options;
      report_options.run = options;
      report_options.radii = {run_flags.seams.r};
      report_options.replace = force;
      report_with_progress(*progress, model, report_options, report_dir);
    }
    progress->finish();
    const pipeline::RunSummary summary = pipeline::summarize(model, r);
    const CommandSeconds seconds{startup_seconds, load_seconds, write_seconds};
    if (json) std::cout << summary_json(summary, seconds).dump(2) << "\n";
    else if (!progress_flags.quiet)
      std::cerr << summary_text(summary.file, out == kStream ? "<stdout>" : out, summary, seconds);
  });
}

}  // namespace

int run_cli(int argc, char** argv) {
  if (startup_seconds < 0) startup_seconds = seconds_since_process_start();
  CLI::App app{"texflat: spanning-tree seams, angle based flattening and texture baking for triangle meshes",
               "texflat"};
  app.set_version_flag("--version", std::string("texflat ") + TEXFLAT_VERSION);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();
  add_info(app);
  add_convert(app);
  add_seams(app);
  add_flatten(app);
  add_run(app);
  add_sample(app);
  add_report(app);
  add_batch(app);
  // `texflat IN -o OUT` is `texflat run IN -o OUT`.
  std::vector<std::string> args(argv + 1, argv + argc);
  const auto is_subcommand = [&](const std::string& name) {
    for (const CLI::App* sub : app.get_subcommands({}))
      if (sub->get_name() == name) return true;
    return false;
  };
  if (!args.empty() && (args[0] == kStream || (!args[0].empty() && args[0][0] != '-' && !is_subcommand(args[0]))))
    args.insert(args.begin(), "run");
  remember_command_line(args);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const BatchFailed&) {
    return kExitBadInput;
  } catch (const mesh::InvalidInput& e) {
    std::cerr << "texflat: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const mesh::IoError& e) {
    std::cerr << "texflat: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "texflat: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}

}  // namespace cli
