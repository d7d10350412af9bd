#pragma once
// Internal to pipeline/ and pipeline/report/ (their JSON outputs): not a public header.
#include <nlohmann/json.hpp>
#include <string>

namespace pipeline {

// What `texflat info` (pipeline/describe.cpp) and the report (pipeline/report/report.cpp)
// both write: the file and the counts of its surface.
struct SurfaceCounts {
  std::string file;
  int vertices = 0, faces = 0, components = 0, boundary_loops = 0, genus = 0;
};

// {"file", "vertices", "faces", "components", "boundary_loops", "genus"}.
nlohmann::json surface_counts_json(const SurfaceCounts& counts);

}  // namespace pipeline
