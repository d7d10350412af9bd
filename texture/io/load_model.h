#pragma once
// Loading glTF 2.0 (.gltf, .glb), OBJ, PLY and OFF into one unwelded triangle mesh.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"

namespace io {

struct LoadOptions {
  bool draco = true;  // decode KHR_draco_mesh_compression primitives with libdraco; when off,
                      // a file that requires the extension is refused
  int max_json_depth = 128;  // glTF: deeper nesting of arrays/objects is refused (the JSON
                             // converters recurse, so depth costs stack)
  // false: a model that names another file (a glTF buffer or image URI other than data:, an
  // OBJ mtllib) is refused; a model read from a stream has no folder to find them in.
  bool side_files = true;
};

// One loaded triangle primitive: a glTF mesh primitive, or an OBJ group/material, or the
// whole PLY/OFF mesh. Its faces and vertices are contiguous ranges of Model::mesh.
struct PrimitiveInfo {
  int mesh = -1, primitive = -1;  // glTF meshes[mesh].primitives[primitive]; OBJ/PLY/OFF: 0, i
  int node = -1;                  // first node of the scene that instances the mesh (-1: none)
  std::string name;               // glTF mesh name, OBJ group name
  int material = -1;              // index into Model::materials, -1 for the default material
  int first_face = 0, num_faces = 0;
  int first_vertex = 0, num_vertices = 0;
  bool has_texcoord0 = false;     // the input gave this primitive a TEXCOORD_0 / OBJ vt / PLY uv
};

struct Model {
  // Every triangle primitive of the default scene concatenated, UNWELDED (vertices as the file
  // splits them), in the primitive's local space: node transforms are NOT applied, and a mesh
  // instanced by several nodes is loaded once. face_primitive(f) indexes `primitives`.
  // Attributes present in any primitive are filled with zeros where a primitive lacks them:
  // N (NORMAL), UV[k] (TEXCOORD_k, glTF convention: origin top-left, v down; OBJ/PLY v is
  // flipped to it), C (COLOR_0 as linear RGBA, alpha 1 when the input has RGB only).
  mesh::TriMesh mesh;
  std::vector<PrimitiveInfo> primitives;
  std::vector<std::string> materials;  // names (glTF materials[i].name, OBJ usemtl names)
  std::vector<std::string> warnings;   // e.g. "mesh 0 primitive 1: mode LINES skipped"
  std::filesystem::path source;
  // The input file and every file it named that was read (glTF buffers and images, OBJ .mtl):
  // outputs never overwrite these (texture/io/safe_output.h).
  std::vector<std::filesystem::path> input_files;
  // Opaque parsed glTF (a const tinygltf::Model, images kept encoded with as_is = true);
  // null for OBJ/PLY/OFF.
  std::shared_ptr<const void> document;
  // Opaque data write_gltf needs (raw JSON, attributes in their stored formats, and for
  // OBJ/PLY/OFF a synthesized document); set for every format.
  std::shared_ptr<const void> writer_data;
};

// Loads `file` by its extension (.gltf, .glb, .obj, .ply, .off; case-insensitive).
// glTF: all primitives of the meshes reachable from the default scene (scene 0 when "scene"
// is absent; every mesh when the file has no scenes). TRIANGLES, TRIANGLE_STRIP and
// TRIANGLE_FAN are loaded (strips and fans as triangle lists); POINTS and LINES* are skipped
// with a warning. All accessor component types, normalized integers, byte strides, sparse
// accessors, KHR_mesh_quantization and (options.draco) KHR_draco_mesh_compression. Buffer and
// image URIs must stay inside the file's folder (no "..", no absolute path, no scheme such as
// http:); nothing outside the folder is read. The JSON is type-checked strictly.
// OBJ: n-gons triangulated by ear clipping in their plane, negative indices, groups (g/o) and
// materials (usemtl) as primitives, .mtl via tinyobjloader, UTF-16 files with a BOM decoded.
// PLY: ascii, binary little and big endian, vertex normals, colours and uv. OFF: OFF, COFF,
// NOFF, CNOFF, STOFF headers.
// Throws mesh::IoError when the file (or a buffer/image it names) cannot be read, and
// mesh::InvalidInput for malformed input, out-of-range indices, non-finite coordinates of a
// vertex a face uses, or no faces at all. Every message starts with the file name and names
// the element (JSON path, line, primitive, index). Degenerate faces are kept (mesh::repair).
Model load_model(const std::filesystem::path& file, const LoadOptions& options = {});

// A whole model already in memory (e.g. read from stdin), parsed as load_model parses a file
// of that format: `format` is "gltf", "glb", "obj", "ply" or "off" (.gltf and .glb are told
// apart by their bytes), `name` stands for the file in messages and in Model::source. The
// files it names are read from the current folder unless options.side_files is off. Throws
// mesh::InvalidInput for an unknown format, no bytes, and whatever load_model refuses.
Model load_model_from_bytes(const std::vector<unsigned char>& bytes, const std::string& format, const std::string& name,
                            const LoadOptions& options = {});

// A generated mesh (V, F and any of N, UV, C) as a one-primitive model, writable by
// write_gltf; `name` names the mesh and stands for the file in messages.
Model model_from_mesh(const mesh::TriMesh& mesh, const std::string& name);

}  // namespace io
