// libFuzzer target: prepare -> seams to the bound -> ABF++ -> refinement on tiny meshes made
// from the input bytes (tests/fuzz/README.md): byte 0 picks 3..34 vertices, each next 3 bytes
// a vertex on a 1/16 grid, the rest faces (3 bytes each, indices modulo the vertex count, at
// most 64), so that degenerate, repeated, non-manifold and flipped faces all come up. A
// refusal (mesh::InvalidInput) is a right answer; anything else is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipeline/run.h"
#include "seams/mesh/errors.h"
#include "texture/io/load_model.h"

namespace {

constexpr int kMaxFaces = 64;

mesh::TriMesh mesh_of(const uint8_t* data, size_t size) {
  mesh::TriMesh m;
  if (size == 0) return m;
  const int nv = 3 + data[0] % 32;
  size_t at = 1;
  std::vector<double> coords;
  for (int i = 0; i < 3 * nv && at < size; ++i) coords.push_back(static_cast<int8_t>(data[at++]) / 16.0);
  const int vertices = static_cast<int>(coords.size() / 3);
  if (vertices < 3) return m;
  m.V.resize(vertices, 3);
  for (int v = 0; v < vertices; ++v)
    for (int k = 0; k < 3; ++k) m.V(v, k) = coords[3 * v + k];
  const int faces = std::min<int>(kMaxFaces, static_cast<int>((size - at) / 3));
  m.F.resize(faces, 3);
  for (int f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k) m.F(f, k) = data[at++] % vertices;
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mesh::TriMesh m = mesh_of(data, size);
  if (m.num_faces() == 0) return 0;
  try {
    pipeline::RunOptions options;
    options.refine_options.threads = 1;
    const pipeline::RunResult r = pipeline::flatten_to_bound(io::model_from_mesh(m, "fuzz"), options);
    (void)r;
  } catch (const mesh::InvalidInput&) {
  }
  return 0;
}
