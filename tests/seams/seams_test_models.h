#pragma once
// Test helpers of the seams tests (and bench/seams_bench.cpp): a tiny OFF/OBJ reader for
// the shared models (positions and faces only; polygons fan-triangulated), the
// weld + repair step every stage expects, and the "every component is a disk" check.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/mesh.h"
#include "seams/mesh/repair.h"
#include "seams/mesh/topology.h"
#include "seams/mesh/weld.h"
#include "tests/support/data.h"

namespace seams_test {

inline void add_polygon(std::vector<int> poly, std::vector<Eigen::Vector3i>& faces) {
  for (size_t i = 1; i + 1 < poly.size(); ++i) faces.emplace_back(poly[0], poly[i], poly[i + 1]);
}

inline mesh::TriMesh to_mesh(const std::vector<Eigen::Vector3d>& verts, const std::vector<Eigen::Vector3i>& faces) {
  mesh::TriMesh m;
  m.V.resize(static_cast<int>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) m.V.row(static_cast<int>(i)) = verts[i].transpose();
  m.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) m.F.row(static_cast<int>(i)) = faces[i].transpose();
  return m;
}

// OFF, NOFF, COFF (first three numbers of each vertex line are the position).
inline mesh::TriMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw mesh::IoError("read_off: cannot open " + path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  size_t li = 0;
  std::istringstream head(lines.at(li++));
  std::string magic;
  head >> magic;
  int nv = 0, nf = 0;
  if (!(head >> nv >> nf)) {
    std::istringstream counts(lines.at(li++));
    counts >> nv >> nf;
  }
  std::vector<Eigen::Vector3d> verts(nv);
  for (int i = 0; i < nv; ++i) {
    std::istringstream ls(lines.at(li++));
    ls >> verts[i].x() >> verts[i].y() >> verts[i].z();
  }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i < nf; ++i) {
    std::istringstream ls(lines.at(li++));
    int n = 0;
    ls >> n;
    std::vector<int> poly(n);
    for (int& v : poly) ls >> v;
    add_polygon(poly, faces);
  }
  return to_mesh(verts, faces);
}

inline mesh::TriMesh read_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw mesh::IoError("read_obj: cannot open " + path);
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> faces;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ls >> p.x() >> p.y() >> p.z();
      verts.push_back(p);
    } else if (tag == "f") {
      std::vector<int> poly;
      for (std::string tok; ls >> tok;) {
        int idx = std::stoi(tok.substr(0, tok.find('/')));
        poly.push_back(idx < 0 ? static_cast<int>(verts.size()) + idx : idx - 1);
      }
      add_polygon(poly, faces);
    }
  }
  return to_mesh(verts, faces);
}

// Welded and repaired, ready for build_edge_topology.
inline mesh::TriMesh load_clean(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const mesh::TriMesh raw = ext == ".off" ? read_off(path) : read_obj(path);
  return mesh::repair(mesh::weld(raw).mesh).mesh;
}

// Models of data/models readable here (OFF and OBJ, subfolders included).
inline std::vector<std::string> data_models() {
  std::vector<std::string> out;
  for (const std::filesystem::path& file : test_support::data_files("models", {".off", ".obj"})) out.push_back(file.string());
  return out;
}

// Every component of `cut` is a disk (chi = 1, one boundary loop), and there are
// `components` of them.
inline ::testing::AssertionResult all_disks(const mesh::TriMesh& cut, int components) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(cut.F, cut.num_vertices());
  const auto stats = mesh::component_stats(topo, cut.F);
  if (static_cast<int>(stats.size()) != components)
    return ::testing::AssertionFailure() << stats.size() << " components after cutting, expected " << components;
  for (size_t c = 0; c < stats.size(); ++c)
    if (stats[c].euler_characteristic != 1 || stats[c].boundary_loops != 1)
      return ::testing::AssertionFailure() << "component " << c << ": chi " << stats[c].euler_characteristic
                                           << ", " << stats[c].boundary_loops << " boundary loops, "
                                           << stats[c].faces << " faces";
  return ::testing::AssertionSuccess();
}

}  // namespace seams_test
