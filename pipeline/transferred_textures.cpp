#include "pipeline/transferred_textures.h"

#include <algorithm>
#include <map>
#include <set>

#include "seams/mesh/errors.h"
#include "texture/bake/bake.h"
#include "texture/bake/dilate.h"

namespace pipeline {
namespace {

using io::Image;
using io::TextureReference;
using io::TextureSlot;

// `in` widened to `channels` (>= in.channels): grey fills RGB, a missing alpha is 1.
Image with_channels(const Image& in, int channels) {
  if (in.channels == channels) return in;
  Image out(in.width, in.height, channels, 1.0f);
  const bool grey = in.channels <= 2;
  const bool in_alpha = in.channels == 2 || in.channels == 4;
  const int colors = channels >= 3 ? 3 : 1;
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x) {
      for (int c = 0; c < colors; ++c) out.at(x, y, c) = in.at(x, y, grey ? 0 : c);
      if (colors < channels && in_alpha) out.at(x, y, channels - 1) = in.at(x, y, in.channels - 1);
    }
  return out;
}

struct Job {
  int material = -1;
  TextureReference ref;
};

std::string material_name(const io::Model& model, int m) {
  const std::string& name = model.materials[m];
  return "material " + std::to_string(m) + (name.empty() ? "" : " '" + name + "'");
}

}  // namespace

TransferTexturesResult transferred_textures(const io::Model& model, const io::UvLayout& layout,
                                            const mesh::TriMesh& layout_mesh, const bake::RasterResult& raster,
                                            const TransferTexturesOptions& options) {
  TransferTexturesResult result;
  const std::vector<io::MaterialTextures> refs = io::material_textures(model);
  const int nf = static_cast<int>(layout.F.rows());
  const int nm = static_cast<int>(model.materials.size());
  Eigen::VectorXi face_material(nf);
  std::vector<bool> used(nm, false), lacks_texcoord0(nm, false);
  for (int f = 0; f < nf; ++f) {
    const io::PrimitiveInfo& p = model.primitives[layout.face_primitive(f)];
    face_material(f) = p.material;
    if (p.material >= 0 && p.material < nm) {
      used[p.material] = true;
      if (!p.has_texcoord0) lacks_texcoord0[p.material] = true;
    }
  }

  // Which (material, texture info) to bake per slot; images decoded once.
  std::vector<Job> jobs[io::kTextureSlotCount];
  std::map<int, Image> images;
  std::set<int> failed_images;
  const int nv = model.mesh.num_vertices();
  for (int m = 0; m < nm; ++m) {
    if (!used[m]) continue;
    for (const std::string& other : refs[m].others)
      result.warnings.push_back(material_name(model, m) + " " + other + ": not transferred (only the core slots are); it keeps the old image, which the new UVs do not fit");
    for (const TextureReference& ref : refs[m].slots) {
      const std::string where = material_name(model, m) + " " + io::to_string(ref.slot);
      const int set = ref.texcoord;
      if (ref.image < 0) {
        result.warnings.push_back(where + ": texture " + std::to_string(ref.texture) +
                                  " has no PNG/JPEG source; not transferred");
        continue;
      }
      if (set < 0 || set >= static_cast<int>(model.mesh.UV.size()) || model.mesh.UV[set].rows() != nv) {
        result.warnings.push_back(where + ": reads TEXCOORD_" + std::to_string(set) +
                                  ", which the model does not have; not transferred");
        continue;
      }
      if (set == 0 && lacks_texcoord0[m])
        result.warnings.push_back(where + ": some primitives have no TEXCOORD_0; their faces sample the texture at (0, 0)");
      if (!images.count(ref.image) && !failed_images.count(ref.image)) {
        try {
          images.emplace(ref.image, io::material_image(model, ref.image));
        } catch (const mesh::IoError& e) {
          failed_images.insert(ref.image);
          result.warnings.push_back(std::string(e.what()) + "; its slots are not transferred");
        }
      }
      if (failed_images.count(ref.image)) continue;
      jobs[static_cast<int>(ref.slot)].push_back({m, ref});
    }
  }

  // Frame normals for normal maps: the model's normals at each layout vertex.
  mesh::TriMesh mesh = layout_mesh;
  if (model.mesh.N.rows() == nv && nv > 0) {
    mesh.N.resize(layout.source_vertex.size(), 3);
    for (Eigen::Index v = 0; v < layout.source_vertex.size(); ++v) mesh.N.row(v) = model.mesh.N.row(layout.source_vertex(v));
  }
  std::map<int, Eigen::MatrixXd> old_uv;  // per TEXCOORD set, 3F x 2 (row 3f+k: corner k of layout face f)
  auto old_uv_of = [&](int set) -> const Eigen::MatrixXd& {
    auto [it, inserted] = old_uv.try_emplace(set);
    if (inserted) {
      it->second.resize(3 * nf, 2);
      for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) it->second.row(3 * f + k) = model.mesh.UV[set].row(layout.source_vertex(layout.F(f, k)));
    }
    return it->second;
  };

  bake::RasterResult work = raster;  // face ids masked to one material at a time
  const Eigen::Index texels = raster.face.size();
  for (TextureSlot slot : io::kTextureSlots) {
    const std::vector<Job>& list = jobs[static_cast<int>(slot)];
    if (list.empty()) continue;
    int channels = slot == TextureSlot::kNormal ? 3 : 1;
    for (const Job& j : list) channels = std::max(channels, images.at(j.ref.image).channels);
    Image out(raster.width, raster.height, channels, 0.0f);
    Eigen::VectorXi mask = Eigen::VectorXi::Constant(texels, -1);
    TransferredTexture t;
    t.slot = slot;
    for (const Job& j : list) {
      for (Eigen::Index i = 0; i < texels; ++i) {
        const int f = raster.face(i);
        work.face(i) = f >= 0 && face_material(f) == j.material ? f : -1;
      }
      bake::TransferOptions transfer;
      transfer.wrap_u = j.ref.wrap_u;
      transfer.wrap_v = j.ref.wrap_v;
      transfer.transform = j.ref.transform;
      transfer.tangent_space_normals = slot == TextureSlot::kNormal;
      const Image baked = bake::bake_transfer(mesh, layout.uv, old_uv_of(j.ref.texcoord),
                                                 with_channels(images.at(j.ref.image), channels), work, transfer);
      for (Eigen::Index i = 0; i < texels; ++i) {
        if (work.face(i) < 0) continue;
        mask(i) = work.face(i);
        std::copy_n(baked.pixels.begin() + i * channels, channels, out.pixels.begin() + i * channels);
      }
      t.materials.push_back(j.material);
    }
    bake::DilateOptions dilate_options;
    dilate_options.rings = options.dilate_rings;
    t.image = bake::dilate(out, mask, dilate_options).image;
    result.textures.push_back(std::move(t));
  }
  return result;
}

}  // namespace pipeline
