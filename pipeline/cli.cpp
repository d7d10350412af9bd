#include "pipeline/cli.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "pipeline/describe.h"
#include "pipeline/prepare.h"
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

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"texflat: spanning-tree seams, angle based flattening and texture baking for triangle meshes"};
  app.require_subcommand(1);
  add_info(app);
  add_convert(app);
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
