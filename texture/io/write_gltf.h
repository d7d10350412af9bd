#pragma once
// Writing a loaded model, optionally with a new UV layout, as .glb or .gltf + .bin.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "texture/io/load_model.h"
#include "texture/io/material_textures.h"

namespace io {

// The mesh to write, after cutting: vertices split along seams.
struct UvLayout {
  Eigen::VectorXi source_vertex;   // #V' -> vertex of Model::mesh whose attributes it copies
  Eigen::MatrixXd uv;              // #V' x 2 new TEXCOORD_0, glTF convention (origin top-left, v down)
  Eigen::MatrixXi F;               // #F' x 3 into V'
  Eigen::VectorXi face_primitive;  // #F' -> primitive of Model (faces dropped by repair are simply absent)
  // Optional, #F' -> face of Model::mesh the face came from (e.g. mesh::repair's to_input_face
  // carried through cutting). When given, each corner copies the attributes (normals, colours,
  // old UVs, skin weights, ...) of the original corner at the same position, so hard edges and
  // other attribute splits of the input survive welding. When empty, source_vertex is used
  // (a vertex of another primitive is matched by exact position within the face's primitive).
  Eigen::VectorXi source_face;
  // Optional, #F': the atlas page of each face (uv is per page in [0,1]^2); empty: one page.
  // The faces of a primitive on each further page become a primitive of their own in the same
  // mesh (same attributes, morph targets and extras), with a copy of its material for that
  // page ("<name> page k"; "texflat_baked page k" for primitives without one), which
  // BakedTexture::page k points at.
  Eigen::VectorXi face_page;
};

// An encoded image (PNG/JPEG bytes) to embed as a texture of a material.
struct BakedTexture {
  int material = -1;              // index into Model::materials; -1: primitives without a material
                                  // get a new material "texflat_baked" with this texture
  std::string mime_type = "image/png";
  std::vector<unsigned char> bytes;
  std::string name;               // image name in the output (optional)
  std::string slot = kBaseColorSlot;  // the material's texture info to point at it (texture/io/material_textures.h)
  TextureKind kind = TextureKind::kColor;  // normal and direction maps: the TANGENTs are dropped
  int mag_filter = -1;            // the texture's sampler: these filters (glTF enums; -1: unset)
  int min_filter = -1;            // and CLAMP_TO_EDGE (an atlas does not tile)
  int page = 0;                   // the atlas page (UvLayout::face_page) whose material gets it
};

// A texture info of the input that keeps its texture and reads the input's UVs.
struct OldUvTexture {
  int material = -1;
  std::string slot;
};

struct WriteOptions {
  bool keep_old_uv_as_texcoord1 = false;  // layout given: the input TEXCOORD_n become TEXCOORD_n+1
                                          // (else the old TEXCOORD_0 is dropped, others kept)
  // Point these materials' slots at the images (texCoord 0; the texture info keeps its other
  // fields, drops KHR_texture_transform). Equal images (bytes and filters) are embedded once
  // and shared. With any baked texture, textures, images and samplers no material uses any
  // more are dropped; with a baked normal or direction map, TANGENT attributes are dropped
  // (they belong to the old UVs; viewers derive tangents from the new TEXCOORD_0).
  std::vector<BakedTexture> baked;
  // Lightmap mode (> 0, layout given): the layout's UVs are written as TEXCOORD_<uv_set>, in
  // place of the input's set of that number if there is one; every other set, material and
  // texture stays as it is. Every primitive must have TEXCOORD_0 .. uv_set - 1.
  int uv_set = 0;
  // With keep_old_uv_as_texcoord1: these texture infos read TEXCOORD_n+1 where they read n.
  std::vector<OldUvTexture> old_uv_textures;
  bool replace = false;  // an existing output (and its .bin) may be replaced (--force); the
                         // model's input files (Model::input_files) never are
};

// Writes .glb (binary, one embedded buffer) or .gltf (+ "<stem>.bin" beside it) by the
// extension of `out`, atomically: temporary files in the same folder, then renamed, so a
// failure leaves no partial output. A .gltf and its .bin are replaced as one unit: the new
// .bin takes a name the old .gltf does not use ("<stem>-1.bin", ...) when needed, and the
// .gltf is renamed last (texture/io/gltf_files.cpp). Without options.replace an existing output
// or .bin is refused, also when it appears while texflat runs; the input's own files are
// refused always (texture/io/safe_output.h). A glTF input keeps its scenes, nodes, transforms,
// materials, textures, samplers, cameras, skins, animations, extensions and extras; images are
// embedded into the buffer (so the output is self-contained); every loaded primitive is
// rewritten as indexed TRIANGLES from Model::mesh (strips/fans converted, Draco decoded) with
// all its attributes and morph targets in their stored component types; primitives that were
// not loaded (points, lines, meshes outside the scene) are kept as they were. OBJ/PLY/OFF build
// a new document: one node, one mesh, one primitive per group/material, materials from the
// names (and OBJ Kd colours). Non-unit or zero float normals are renormalized or recomputed
// from the faces (glTF requires unit normals).
// layout == nullptr writes the model unchanged (texflat convert).
// Throws mesh::InvalidInput for an inconsistent layout (sizes, indices, non-finite UVs) and
// mesh::IoError when the files cannot be written.
void write_gltf(const Model& model, const UvLayout* layout, const std::filesystem::path& out,
                const WriteOptions& options = {});

// What write_gltf checks before writing, for callers that want to fail before the work:
// mesh::InvalidInput when `out` is one of the model's input files (any spelling), or when
// it (or, for .gltf, "<stem>.bin") exists and replace is off.
void check_gltf_output(const Model& model, const std::filesystem::path& out, bool replace);

}  // namespace io
