#pragma once
// Internal to texture/ (load_model, the readers, write_gltf): not a public header.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "seams/mesh/errors.h"
#include "texture/io/load_model.h"
#include "texture/io/safe_output.h"

namespace tinygltf {
class Model;
}

namespace io::detail {

// Strict type and reference checks of a parsed glTF document (texture/io/gltf_check.cpp).
// Throws mesh::InvalidInput naming the file and the JSON path.
void check_gltf_json(const std::filesystem::path& file, const nlohmann::json& doc);

// Refuses (mesh::InvalidInput naming the file and the JSON pointer) a JSON text whose arrays
// and objects nest deeper than max_depth; runs on the text, before anything parses it.
void check_json_depth(const std::filesystem::path& file, const std::string& text, int max_depth);

// Repairs in the raw JSON before tinygltf reads it (texture/gltf_repair.cpp), each with a
// warning: `normalized` on FLOAT or UNSIGNED_INT accessors dropped; node rotations that are
// not unit quaternions normalized, zero (or non-finite) ones replaced by the identity.
// Returns whether anything was repaired.
bool repair_gltf_json(nlohmann::json& doc, std::vector<std::string>& warnings);

struct AttributeData;
// An attribute stored in a type core glTF does not allow for its semantic (integer POSITION,
// NORMAL, TANGENT; TEXCOORD/COLOR/WEIGHTS other than FLOAT or normalized unsigned bytes or
// shorts) is converted to FLOAT with a warning, unless the
// file declares KHR_mesh_quantization (`quantization`).
void repair_attribute_type(const std::string& semantic, bool quantization, const std::string& where,
                           AttributeData& a, std::vector<std::string>& warnings);

// glTF component types.
constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
              kUnsignedInt = 5125, kFloat = 5126;
int component_size(int component_type);  // bytes, 0 for an unknown type
int type_components(const std::string& type);  // "VEC3" -> 3, 0 for an unknown type
std::string type_name(int num_components);     // 3 -> "VEC3" (vectors and SCALAR)

// One vertex attribute, de-interleaved and with sparse substitution applied, in the
// component type it is stored in (so that writing it back loses nothing).
struct AttributeData {
  int component_type = kFloat;
  int num_components = 1;
  bool normalized = false;
  std::vector<unsigned char> bytes;  // count() * element_size(), tightly packed

  int element_size() const { return component_size(component_type) * num_components; }
  int count() const { return element_size() ? static_cast<int>(bytes.size()) / element_size() : 0; }
  double value(int i, int c) const;  // as glTF defines it (normalized integers mapped to [-1,1]/[0,1])
};
using AttributeList = std::vector<std::pair<std::string, AttributeData>>;

struct PrimitiveData {
  AttributeList attributes;          // per vertex of the primitive, in input order
  std::vector<AttributeList> targets;// morph targets, same vertices
};

// What write_gltf needs besides Model::mesh. For OBJ/PLY/OFF, `json` is a synthesized
// document (asset, scene, node, mesh with accessor-less primitives, materials).
struct SourceData {
  bool is_gltf = false;
  nlohmann::json json;
  std::shared_ptr<const tinygltf::Model> gltf;  // glTF only: buffers and encoded images
  std::vector<PrimitiveData> primitives;        // per Model::primitives
};

// One primitive as a reader produces it (local vertex indices).
struct PrimitiveGeometry {
  PrimitiveInfo info;                // mesh, primitive, node, name, material
  Eigen::MatrixXd V;                 // #V x 3
  Eigen::MatrixXi F;                 // #F x 3, local
  Eigen::MatrixXd N;                 // #V x 3 or empty
  std::vector<Eigen::MatrixXd> UV;   // UV[k]: #V x 2 or empty (absent)
  Eigen::MatrixXd C;                 // #V x 4 or empty
  std::vector<int> file_vertex;      // #V: the vertex's number in the file, for messages (empty: identity)
  std::string where;                 // "mesh 0 primitive 1", "group 'box'", for messages
  PrimitiveData data;                // glTF: raw attributes; others: filled by load_model
};

struct ReadResult {
  std::vector<PrimitiveGeometry> primitives;
  std::vector<std::string> materials;
  std::vector<Eigen::Vector4d> material_colors;  // OBJ Kd (+ d), for the synthesized document
  std::vector<std::string> warnings;
  std::string no_faces_reason;                   // "point cloud", "lines only", ...
  std::shared_ptr<SourceData> source;            // glTF: filled by read_gltf
  std::shared_ptr<const void> document;          // glTF: the tinygltf::Model
  std::vector<std::filesystem::path> side_files; // files the input named that were read
};

// Each reader parses `bytes`, the whole input; `file` names it in messages and locates the
// files it names (refused when options.side_files is off).
ReadResult read_gltf(const std::filesystem::path& file, const std::vector<unsigned char>& bytes,
                     const LoadOptions& options);
// The shared validation and assembly of every format's ReadResult into a Model.
Model model_from_read(const std::filesystem::path& file, ReadResult& read);
ReadResult read_obj(const std::filesystem::path& file, const std::vector<unsigned char>& bytes,
                    const LoadOptions& options);
ReadResult read_ply(const std::filesystem::path& file, const std::vector<unsigned char>& bytes);
ReadResult read_off(const std::filesystem::path& file, const std::vector<unsigned char>& bytes);

// "name.ext: what", the prefix of every loader message.
std::string message(const std::filesystem::path& file, const std::string& what);
[[noreturn]] void invalid(const std::filesystem::path& file, const std::string& what);
[[noreturn]] void io_error(const std::filesystem::path& file, const std::string& what);

// Whole file as bytes; IoError when it cannot be read.
std::vector<unsigned char> read_file_bytes(const std::filesystem::path& file);

// Polygon triangulation by ear clipping in the polygon's best-fit plane (Newell normal).
// `corners` index V; returns triangles as corner triples into V, counter-clockwise as the
// polygon is wound; n - 2 triangles for n corners. Handles concave outlines and outlines that
// revisit a vertex (a hole joined by a bridge edge); a self-intersecting outline, which has
// no ears, is clipped at its most convex corners. Time about n log n
// (texture/io/triangulate_polygon.cpp): a polygon of a million corners reads like a million
// triangles.
std::vector<std::array<int, 3>> triangulate_polygon(const Eigen::MatrixXd& V, const std::vector<int>& corners);

// Writes a built document as `out` (texture/io/gltf_files.cpp): `binary` one .glb, else the
// .gltf and its .bin (when `bin` is not empty) as one unit; fills doc's buffer uri. Every file
// goes through publish_file with `policy`.
void publish_gltf(const std::filesystem::path& out, nlohmann::json& doc, const std::vector<unsigned char>& bin,
                  const OutputPolicy& policy, bool binary);

// The .bin publish_gltf would give `out` now (see texture/io/gltf_files.cpp); throws
// mesh::InvalidInput when "<stem>.bin" exists and policy.replace is off.
std::filesystem::path gltf_sidecar(const std::filesystem::path& out, const OutputPolicy& policy);

// Decodes text to UTF-8: UTF-16 LE/BE with a BOM and UTF-8 with a BOM (stripped).
std::string decode_text(const std::vector<unsigned char>& bytes);

}  // namespace io::detail
