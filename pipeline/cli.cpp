#include "pipeline/cli.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "abf/flatten.h"
#include "abf/refine_lengths.h"
#include "pipeline/cut_surface.h"
#include "pipeline/describe.h"
#include "pipeline/prepare.h"
#include "pipeline/uv_layout.h"
#include "seams/errors.h"
#include "texture/load_model.h"
#include "texture/write_gltf.h"

namespace pipeline {
namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 1;

void add_info(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print vertices, faces, components, boundary loops, genus and defects");
  static std::string file;
  static bool json = false;
  cmd->add_option("FILE", file, "Model: .glb .gltf .obj .ply .off")->required();
  cmd->add_flag("--json", json, "Print JSON instead of text");
  cmd->callback([] {
    const texture::Model model = texture::load_model(file);
    const PreparedSurface prepared = prepare_surface(model);
    const ModelDescription d = describe(model, prepared);
    std::cout << (json ? to_json(d) + "\n" : to_text(d));
  });
}

void add_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand("convert", "Convert a model to .glb or .gltf, keeping what it has");
  static std::string in, out;
  cmd->add_option("IN", in, "Input model")->required();
  cmd->add_option("OUT", out, "Output .glb or .gltf")->required();
  cmd->callback([] {
    const texture::Model model = texture::load_model(in);
    texture::write_gltf(model, nullptr, out);
  });
}

// Flags shared by the commands that run the seams stage; range-checked here, once.
struct SeamFlags {
  double r = 1.0, c0 = 0.9, c00 = 0.95, cr = 0.9;
  bool saddles = false, reference = false;
  void add(CLI::App* cmd) {
    cmd->add_option("--r", r, "Region radius magnitude r of Cr (paper section 2); 0 gives C0")->check(CLI::NonNegativeNumber);
    cmd->add_option("--c0", c0, "Threshold C~0: nodes with C0 below it are selected")->check(CLI::Range(0.0, 2.0));
    cmd->add_option("--c00", c00, "Threshold C~00 > C~0: nodes between the two are tested with Cr")->check(CLI::Range(0.0, 2.0));
    cmd->add_option("--cr", cr, "Threshold C~r on the region curvature")->check(CLI::Range(0.0, 2.0));
    cmd->add_flag("--saddles", saddles, "Also select saddle nodes with C0 > 1/C~0 (not in the paper)");
    cmd->add_flag("--reference", reference, "Use the paper's literal all-pairs Dijkstra + Kruskal (slow)");
  }
  seams::SeamOptions options() const {
    if (c00 <= c0) throw seams::InvalidInput("--c00 must be greater than --c0");
    seams::SeamOptions o;
    o.select.r = r;
    o.select.c0_threshold = c0;
    o.select.c00_threshold = c00;
    o.select.cr_threshold = cr;
    o.select.select_saddles = saddles;
    o.reference_algorithm = reference;
    return o;
  }
};

void add_seams(CLI::App& app) {
  auto* cmd = app.add_subcommand("seams", "Cut spanning-tree seams (Sheffer 2002) and print the paper's counts");
  static std::string file;
  static bool json = false;
  static SeamFlags flags;
  cmd->add_option("IN", file, "Model")->required();
  cmd->add_flag("--json", json, "Print JSON (faces, selected_nodes, seam_edges, seam_length, seconds)");
  flags.add(cmd);
  cmd->callback([] {
    const texture::Model model = texture::load_model(file);
    const PreparedSurface prepared = prepare_surface(model);
    CutOptions options;
    options.seams = flags.options();
    const CutSurface cut = cut_surface(prepared, options);
    const auto& s = cut.seams;
    nlohmann::json j = {{"file", file},
                        {"faces", prepared.surface.num_faces()},
                        {"selected_nodes", s.selected_nodes},
                        {"terminals", s.terminals},
                        {"seam_edges", s.seam_edges},
                        {"seam_length", s.total_length},
                        {"genus_loop_edges", s.genus_loop_edges},
                        {"charts", static_cast<int>(seams::component_stats(
                                       seams::build_edge_topology(cut.cut.mesh.F, cut.cut.mesh.num_vertices()),
                                       cut.cut.mesh.F).size())},
                        {"seconds", s.seconds_total}};
    if (json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << file << ": " << j["faces"] << " faces, " << s.selected_nodes << " selected nodes, " << s.seam_edges
                << " seam edges, seam length " << s.total_length << ", " << j["charts"] << " charts, "
                << s.seconds_total << " s\n";
    }
  });
}

void add_flatten(CLI::App& app) {
  auto* cmd = app.add_subcommand("flatten", "Cut seams where needed, flatten by ABF++ (or LSCM), write TEXCOORD_0");
  static std::string in, out, method = "abf";
  static bool refine = false, no_refine = false, always_cut = false, json = false, force = false;
  static double length_weight = 0.7;
  static SeamFlags flags;
  cmd->add_option("IN", in, "Input model")->required();
  cmd->add_option("-o,--output", out, "Output .glb or .gltf")->required();
  cmd->add_option("--method", method, "abf (ABF++, LSCM fallback) or lscm")->check(CLI::IsMember({"abf", "lscm"}));
  cmd->add_flag("--refine", refine, "Refine lengths after flattening (Ceres)");
  cmd->add_flag("--no-refine", no_refine, "Do not refine (default for flatten)");
  cmd->add_option("--length-weight", length_weight, "Refinement: 1 = lengths only, 0 = angles only")->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--cut", always_cut, "Cut spanning-tree seams even where the input is already a disk");
  cmd->add_flag("--json", json, "Print a JSON summary");
  cmd->add_flag("--force", force, "Replace an existing output");
  flags.add(cmd);
  cmd->callback([] {
    if (!force && std::filesystem::exists(out)) throw seams::InvalidInput(out + ": exists (use --force to replace it)");
    const texture::Model model = texture::load_model(in);
    const PreparedSurface prepared = prepare_surface(model);
    CutOptions cut_options;
    cut_options.seams = flags.options();
    cut_options.skip_if_disks = !always_cut;
    const CutSurface cut = cut_surface(prepared, cut_options);
    abf::AbfOptions abf_options;
    abf_options.method = method == "lscm" ? abf::Method::lscm : abf::Method::abf;
    const abf::Flattening flat = abf::flatten(cut.cut.mesh, abf_options);
    Eigen::MatrixXd uv = flat.UV;
    nlohmann::json j = {{"file", in}, {"output", out}, {"faces", prepared.surface.num_faces()},
                        {"seam_edges", cut.seams.seam_edges}, {"charts", flat.components},
                        {"method", abf::to_string(flat.method_used)}, {"flipped_triangles", flat.flipped_triangles},
                        {"seconds_solve", flat.seconds_solve}, {"seconds_layout", flat.seconds_layout},
                        {"warnings", flat.warnings}};
    if (refine && !no_refine) {
      abf::RefineOptions refine_options;
      refine_options.length_weight = length_weight;
      const abf::RefineResult refined = abf::refine_lengths(cut.cut.mesh, uv, refine_options);
      uv = refined.UV;
      j["refine"] = {{"energy_before", refined.energy_before}, {"energy_after", refined.energy_after},
                     {"iterations", refined.iterations}, {"seconds", refined.seconds},
                     {"flipped_after", refined.flipped_after}, {"termination", refined.termination}};
    }
    const texture::UvLayout layout = uv_layout(model, prepared, cut.cut, unit_square_uv(uv));
    texture::write_gltf(model, &layout, out);
    if (json) std::cout << j.dump(2) << "\n";
    else std::cout << in << " -> " << out << ": " << flat.components << " charts, " << j["method"] << ", "
                   << flat.flipped_triangles << " flipped\n";
  });
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"texflat: spanning-tree seams, angle based flattening and texture baking for triangle meshes"};
  app.require_subcommand(1);
  add_info(app);
  add_convert(app);
  add_seams(app);
  add_flatten(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  } catch (const seams::InvalidInput& e) {
    std::cerr << "texflat: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const seams::IoError& e) {
    std::cerr << "texflat: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "texflat: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}

}  // namespace pipeline
