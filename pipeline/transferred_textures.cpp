#include "pipeline/transferred_textures.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/bake/bake.h"
#include "texture/bake/dilate.h"

namespace pipeline {
namespace {

using io::Image;
using io::TextureKind;
using io::TextureReference;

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

// Whether the model has TEXCOORD_set for every vertex, as a slot that reads it needs.
bool has_texcoord(const io::Model& model, int set) {
  return set >= 0 && set < static_cast<int>(model.mesh.UV.size()) &&
         model.mesh.UV[set].rows() == model.mesh.num_vertices();
}

// The faces' materials, and which materials the faces use.
struct FaceMaterials {
  Eigen::VectorXi of_face;               // #F of the layout
  std::vector<bool> used, lacks_texcoord0;  // per material
};

FaceMaterials face_materials(const io::Model& model, const io::UvLayout& layout) {
  const int nf = static_cast<int>(layout.F.rows()), nm = static_cast<int>(model.materials.size());
  FaceMaterials r{Eigen::VectorXi(nf), std::vector<bool>(nm, false), std::vector<bool>(nm, false)};
  for (int f = 0; f < nf; ++f) {
    const io::PrimitiveInfo& p = model.primitives[layout.face_primitive(f)];
    r.of_face(f) = p.material;
    if (p.material < 0 || p.material >= nm) continue;
    r.used[p.material] = true;
    if (!p.has_texcoord0) r.lacks_texcoord0[p.material] = true;
  }
  return r;
}

// What to bake per slot (slots in io::slot_less order), the images decoded once, and
// the texture infos that stay.
struct Plan {
  std::vector<std::string> slots;
  std::map<std::string, std::vector<Job>> jobs;
  std::map<int, Image> images;
  std::map<int, double> file_texels;  // per image, its texels in the file (before any box filter)
  std::map<int, int> sources_left;    // per image, the transfer sources still to be built from it
};

// Old texels (transform applied) and atlas texels the faces of one slot's jobs cover, summed.
struct TexelDensity {
  double old_texels = 0.0, atlas_texels = 0.0, old_uv_area = 0.0;
};

// Layout face f's UV areas: in the old texture (ref's transform applied) and in the atlas (both in UV units).
struct FaceUvAreas {
  double old_uv = 0.0, atlas_uv = 0.0;
};

FaceUvAreas face_uv_areas(const TextureReference& ref, const Eigen::MatrixXd& old_uv, const io::UvLayout& layout, int f) {
  Eigen::Vector2d o[3], n[3];
  for (int k = 0; k < 3; ++k) {
    o[k] = bake::apply_texture_transform(ref.transform, old_uv.row(3 * f + k).transpose());
    n[k] = layout.uv.row(layout.F(f, k)).transpose();
  }
  return {std::abs(mesh::signed_area_2d(o[0], o[1], o[2])), std::abs(mesh::signed_area_2d(n[0], n[1], n[2]))};
}

void add_density(const Job& job, double file_texels, const Eigen::MatrixXd& old_uv, const io::UvLayout& layout,
                 const Eigen::VectorXi& face_material, const bake::RasterResult& raster, TexelDensity& d) {
  for (int f = 0; f < layout.F.rows(); ++f) {
    if (face_material(f) != job.material) continue;
    const FaceUvAreas a = face_uv_areas(job.ref, old_uv, layout, f);
    if (!std::isfinite(a.old_uv)) continue;
    d.old_uv_area += a.old_uv;
    // The file's texels, not the decoded ones: the warning tells what the atlas would need.
    d.old_texels += a.old_uv * file_texels;
    d.atlas_texels += a.atlas_uv * raster.width * raster.height;
  }
}

// "baseColorTexture repeats 30.0x: 8192^2 keeps its texel density (the atlas is 2048^2)", or
// nothing when the atlas keeps enough of it.
std::string density_warning(const std::string& slot, const TexelDensity& d, const bake::RasterResult& raster,
                            double warning_ratio) {
  if (!(d.atlas_texels > 0.0) || !(d.old_texels > 0.0)) return "";
  const double ratio = std::sqrt(d.old_texels / d.atlas_texels);
  if (!(ratio > warning_ratio)) return "";
  const double needed = ratio * std::max(raster.width, raster.height);
  long long size = 1;
  while (size < needed && size < (1LL << 20)) size *= 2;
  const double repeats = std::sqrt(d.old_uv_area);
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << io::slot_name(slot);
  if (repeats >= 1.5) text << " repeats " << repeats << "x";
  else text << " is minified " << ratio << "x into the atlas";
  text << ": " << size << "^2 keeps its texel density (the atlas is " << raster.width << "^2; the bake is prefiltered)";
  return text.str();
}

// What the slots' bakes share: the mesh with frame normals, the old UVs per corner.
struct BakeInputs {
  const io::Model& model;
  const io::UvLayout& layout;
  const bake::RasterResult& raster;
  const FaceMaterials& faces;
  mesh::TriMesh mesh;                    // layout_mesh with the model's normals per layout vertex
  std::map<int, Eigen::MatrixXd> old_uv;  // per TEXCOORD set, 3F x 2 (row 3f+k: corner k of layout face f)

  const Eigen::MatrixXd& old_uv_of(int set) {
    auto [it, inserted] = old_uv.try_emplace(set);
    if (inserted) {
      const int nf = static_cast<int>(layout.F.rows());
      it->second.resize(3 * nf, 2);
      for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) it->second.row(3 * f + k) = model.mesh.UV[set].row(layout.source_vertex(layout.F(f, k)));
    }
    return it->second;
  }
};

// Per image, the texels its bake can use: the atlas keeps at most one texel of it per atlas
// texel, so an image needs no more than (atlas texels / old UV area) x atlas UV area of its
// most magnified face. A face without old UV area sets no bound (it reads one point, which a
// filtered image would blur into its neighbours): an image only such faces read is decoded
// whole, as is one a face reads at no finite ratio.
std::map<int, long long> usable_texels(const std::vector<io::MaterialTextures>& refs, BakeInputs& in) {
  std::map<int, double> need;
  const double atlas_texels = static_cast<double>(in.raster.width) * in.raster.height;
  const int nf = static_cast<int>(in.layout.F.rows());
  for (int m = 0; m < static_cast<int>(refs.size()); ++m) {
    if (!in.faces.used[m]) continue;
    for (const TextureReference& ref : refs[m].slots) {
      if (ref.image < 0 || !has_texcoord(in.model, ref.texcoord)) continue;
      const Eigen::MatrixXd& old_uv = in.old_uv_of(ref.texcoord);
      double& n = need[ref.image];
      for (int f = 0; f < nf; ++f) {
        if (in.faces.of_face(f) != m) continue;
        const FaceUvAreas a = face_uv_areas(ref, old_uv, in.layout, f);
        if (!(a.old_uv > 0.0) || !(a.atlas_uv > 0.0)) continue;
        const double texels = atlas_texels * a.atlas_uv / a.old_uv;
        n = std::isfinite(texels) ? std::max(n, texels) : HUGE_VAL;
      }
    }
  }
  std::map<int, long long> keep;
  for (const auto& [image, texels] : need)
    keep[image] = texels < 1e18 ? static_cast<long long>(std::ceil(texels)) : 0;  // 0: every texel
  return keep;
}

// An image decoded ahead of the plan, or why it could not be.
struct Decoded {
  Image image;
  std::exception_ptr error;
};

// Every image the plan will decode (each referenced by a used material's slot through a
// TEXCOORD set the model has), side by side: the decodes are independent, and a material
// with several maps has as many. Errors are kept for decode to report in the plan's order.
std::map<int, Decoded> decode_images(const io::Model& model, const std::vector<io::MaterialTextures>& refs,
                                     const FaceMaterials& faces, const std::map<int, long long>& keep) {
  std::map<int, Decoded> out;
  for (int m = 0; m < static_cast<int>(refs.size()); ++m) {
    if (!faces.used[m]) continue;
    for (const TextureReference& ref : refs[m].slots)
      if (ref.image >= 0 && has_texcoord(model, ref.texcoord)) out.try_emplace(ref.image);
  }
  std::vector<std::pair<const int, Decoded>*> jobs;
  for (auto& entry : out) jobs.push_back(&entry);
  tbb::parallel_for(size_t{0}, jobs.size(), [&](size_t i) {
    const int image = jobs[i]->first;
    io::DecodeOptions options;
    const auto kept = keep.find(image);
    options.keep_texels = kept == keep.end() ? 0 : kept->second;
    try {
      jobs[i]->second.image = io::material_image(model, image, options);
    } catch (...) {
      jobs[i]->second.error = std::current_exception();
    }
  });
  return out;
}

// Moves ref's decoded image into plan.images once; false (and a kept texture) when it
// could not be decoded.
bool decode(const TextureReference& ref, int m, const std::string& where, std::map<int, Decoded>& decoded, Plan& plan,
            TransferTexturesResult& result) {
  const std::string keep = "; kept, reading the input's TEXCOORD_" + std::to_string(ref.texcoord) +
                           " (written as TEXCOORD_" + std::to_string(ref.texcoord + 1) + ")";
  if (ref.image < 0) {
    result.warnings.push_back(where + ": texture " + std::to_string(ref.texture) + " has no PNG/JPEG source" + keep);
    result.kept.push_back({m, ref.slot});
    return false;
  }
  if (plan.images.count(ref.image)) return true;
  Decoded& d = decoded.at(ref.image);
  try {
    if (d.error) std::rethrow_exception(d.error);
  } catch (const mesh::IoError& e) {
    result.warnings.push_back(where + ": " + e.what() + keep);
    result.kept.push_back({m, ref.slot});
    return false;
  }
  const Image& image = plan.images.emplace(ref.image, std::move(d.image)).first->second;
  plan.file_texels[ref.image] = static_cast<double>(image.width) * image.height * image.source_scale * image.source_scale;
  return true;
}

// A slot reads one source per image and wrap modes (bake_slot); the last one built from an
// image takes its pixels rather than a copy.
void count_sources(Plan& plan) {
  for (const auto& [slot, list] : plan.jobs) {
    std::set<std::tuple<int, io::WrapMode, io::WrapMode>> keys;
    for (const Job& j : list) keys.insert({j.ref.image, j.ref.wrap_u, j.ref.wrap_v});
    for (const auto& key : keys) ++plan.sources_left[std::get<0>(key)];
  }
}

Plan plan_jobs(BakeInputs& in, TransferTexturesResult& result) {
  const io::Model& model = in.model;
  const FaceMaterials& faces = in.faces;
  Plan plan;
  const std::vector<io::MaterialTextures> refs = io::material_textures(model);
  const std::map<int, long long> keep = usable_texels(refs, in);
  std::map<int, Decoded> decoded = decode_images(model, refs, faces, keep);
  for (int m = 0; m < static_cast<int>(refs.size()); ++m) {
    if (!faces.used[m]) continue;
    for (const TextureReference& ref : refs[m].slots) {
      const std::string where = material_name(model, m) + " " + io::slot_name(ref.slot);
      const int set = ref.texcoord;
      if (!has_texcoord(model, set)) {
        result.warnings.push_back(where + ": reads TEXCOORD_" + std::to_string(set) +
                                  ", which the model does not have; not transferred");
        continue;
      }
      if (set == 0 && faces.lacks_texcoord0[m])
        result.warnings.push_back(where + ": some primitives have no TEXCOORD_0; their faces sample the texture at (0, 0)");
      if (!decode(ref, m, where, decoded, plan, result)) continue;
      if (!plan.jobs.count(ref.slot)) plan.slots.push_back(ref.slot);
      plan.jobs[ref.slot].push_back({m, ref});
    }
  }
  std::sort(plan.slots.begin(), plan.slots.end(), io::slot_less);
  count_sources(plan);
  return plan;
}

bake::TransferValues transfer_values(TextureKind kind) {
  switch (kind) {
    case TextureKind::kNormal: return bake::TransferValues::kTangentNormal;
    case TextureKind::kDirection: return bake::TransferValues::kTangentDirection;
    case TextureKind::kColor:
    case TextureKind::kData: return bake::TransferValues::kPlain;
  }
  return bake::TransferValues::kPlain;
}

// The colours of palette not in colours yet, appended in order; an empty palette (an image
// that has none) ends the union.
void add_palette(const std::vector<io::Rgba8>& palette, bool& all, std::vector<io::Rgba8>& colours) {
  all = all && !palette.empty();
  for (const io::Rgba8& c : palette)
    if (all && std::find(colours.begin(), colours.end(), c) == colours.end()) colours.push_back(c);
}

// One slot's atlas: each job's faces baked from its own old texture, then the gutter and the rest filled.
TransferredTexture bake_slot(const std::string& slot, const std::vector<Job>& list, Plan& plan, BakeInputs& in,
                             const TransferTexturesOptions& options, std::vector<std::string>& warnings) {
  const bake::RasterResult& raster = in.raster;
  const TextureKind kind = list.front().ref.kind;
  int channels = kind == TextureKind::kNormal ? 3 : 1;
  for (const Job& j : list) channels = std::max(channels, plan.images.at(j.ref.image).channels);
  Image out(raster.width, raster.height, channels);  // every job's texels
  std::vector<uint8_t> slot_faces(in.faces.of_face.size(), 0);  // the faces some job bakes
  TransferredTexture t{slot, kind, {}, {}, list.front().ref.mag_filter, list.front().ref.min_filter, true, {}, {}};
  TexelDensity density;
  bool all_palettes = true;
  // Materials that share a texture and its wrap modes read one source (its mip levels built once).
  std::map<std::tuple<int, io::WrapMode, io::WrapMode>, bake::TransferSource> sources;
  for (const Job& j : list) {
    bake::TransferOptions transfer;
    transfer.faces.resize(in.faces.of_face.size());
    for (size_t f = 0; f < transfer.faces.size(); ++f) transfer.faces[f] = in.faces.of_face(f) == j.material;
    transfer.wrap_u = j.ref.wrap_u;
    transfer.wrap_v = j.ref.wrap_v;
    transfer.transform = j.ref.transform;
    transfer.values = transfer_values(kind);
    transfer.max_samples = options.max_samples;
    const Eigen::MatrixXd& old_uv = in.old_uv_of(j.ref.texcoord);
    const auto key = std::make_tuple(j.ref.image, j.ref.wrap_u, j.ref.wrap_v);
    auto source = sources.find(key);
    if (source == sources.end()) {
      Image& old_image = plan.images.at(j.ref.image);
      const bool last = --plan.sources_left.at(j.ref.image) == 0;
      Image pixels = last && old_image.channels == channels ? std::move(old_image) : with_channels(old_image, channels);
      if (last) old_image = Image();
      source = sources.emplace(key, bake::transfer_source(std::move(pixels), transfer)).first;
    }
    bake::bake_transfer_into(in.mesh, in.layout.uv, old_uv, source->second, raster, transfer, out);
    for (size_t f = 0; f < slot_faces.size(); ++f) slot_faces[f] |= transfer.faces[f];
    add_density(j, plan.file_texels.at(j.ref.image), old_uv, in.layout, in.faces.of_face, raster, density);
    t.materials.push_back(j.material);
    t.from_jpeg = t.from_jpeg && io::is_jpeg_image(in.model, j.ref.image);
    add_palette(io::image_palette(in.model, j.ref.image), all_palettes, t.palette);
  }
  if (!all_palettes || t.palette.size() > 256 || transfer_values(kind) != bake::TransferValues::kPlain) t.palette.clear();
  const std::string warning = density_warning(slot, density, raster, options.density_warning_ratio);
  if (!warning.empty()) warnings.push_back(warning);
  std::vector<uint8_t> mask = bake::chart_texels(raster.face, &slot_faces);  // the baked texels
  bake::DilateOptions dilate_options;
  dilate_options.rings = options.dilate_rings;
  dilate_options.push_pull = true;
  if (!t.palette.empty()) t.chart_texels = mask;
  t.image = bake::dilate(std::move(out), std::move(mask), dilate_options).image;
  return t;
}

}  // namespace

TransferTexturesResult transferred_textures(const io::Model& model, const io::UvLayout& layout,
                                            const mesh::TriMesh& layout_mesh, const bake::RasterResult& raster,
                                            const TransferTexturesOptions& options) {
  TransferTexturesResult result;
  const FaceMaterials faces = face_materials(model, layout);
  BakeInputs in{model, layout, raster, faces, layout_mesh, {}};
  Plan plan = plan_jobs(in, result);
  // Frame normals for normal maps: the model's normals at each layout vertex.
  const int nv = model.mesh.num_vertices();
  if (model.mesh.N.rows() == nv && nv > 0) {
    in.mesh.N.resize(layout.source_vertex.size(), 3);
    for (Eigen::Index v = 0; v < layout.source_vertex.size(); ++v) in.mesh.N.row(v) = model.mesh.N.row(layout.source_vertex(v));
  }
  for (const std::string& slot : plan.slots)
    result.textures.push_back(bake_slot(slot, plan.jobs.at(slot), plan, in, options, result.warnings));
  return result;
}

}  // namespace pipeline
