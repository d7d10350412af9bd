#pragma once
// Ambient visibility of a surface (the paper's future work, §5: seams "in less visible
// areas"): the share of the directions of a view set from which a point is seen from
// outside the model, i.e. a ray from just off the surface towards the direction escapes
// every triangle. Embree casts the rays, in packets of 16 per point.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "seams/mesh/mesh.h"
#include "seams/mesh/topology.h"

namespace visibility {

// The directions a viewer may look from:
//  all      the whole unit sphere;
//  upright  the hemisphere above the model (around the up axis);
//  front    the cone of 60 degrees around the front axis (glTF's +Z for up = y, -Y for
//           up = z as Blender's front view, +Y for up = x).
enum class ViewSet { all, upright, front };
enum class Axis { x, y, z };
std::string to_string(ViewSet views);
std::string to_string(Axis axis);

struct VisibilityOptions {
  ViewSet views = ViewSet::all;
  Axis up = Axis::y;        // glTF's +Y
  int rays = 32;            // directions per point, a multiple of 16 (stratified over the view set)
  double offset = 1e-5;     // ray origins lie this far off the surface, x bounding-box diagonal
};

// Per point with its normal: the share of view directions whose ray escapes. A ray towards
// the side the normal faces starts offset along +normal, one towards the other side along
// -normal; with back_closed[i], rays towards the back are counted as blocked without being
// cast (behind a point of a closed surface lies its inside). The directions are stratified
// over the view set (for `all` around the normal, half of them in front) with a jitter fixed
// per point index: results are deterministic.
// mesh: the occluders (V #V x 3, F #F x 3); points, normals: #P x 3; back_closed: #P or empty.
// Throws mesh::InvalidInput for sizes that disagree, non-finite points or options out of range.
Eigen::VectorXd point_visibility(const mesh::TriMesh& mesh, const Eigen::MatrixXd& points,
                                 const Eigen::MatrixXd& normals, const std::vector<bool>& back_closed,
                                 const VisibilityOptions& options = {});

struct EdgeVisibility {
  Eigen::VectorXd V;         // #E of topo, in [0, 1]
  Eigen::VectorXd vertex;    // #V: point_visibility of each vertex (1 where no face uses it)
  long long rays = 0;        // rays cast
  double seconds = 0.0;      // wall time, scene build included
};

// V(e) of every edge: the mean of its two vertices' visibility, each point_visibility with
// the area-weighted normal of its faces, back_closed when its component is closed (no
// boundary edge). A vertex stands for the half of each of its edges next to it: the same
// estimate as at the edge's midpoint, smoother, at a third of the rays (#V ~ #E / 3).
// Preconditions: topo = build_edge_topology(mesh.F, mesh.num_vertices()).
EdgeVisibility edge_visibility(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo,
                               const VisibilityOptions& options = {});

// Seams where nobody looks: per-edge factors (epsilon + V(e))^gamma of the 3D length that
// seam searches minimize. gamma = 0 means plain lengths.
struct HideOptions {
  // 0 = the paper's plain lengths, the default: over the whole sphere of views a closed
  // model's V spans only 0..0.5, so gamma = 2 hides little of the seam for some more of it,
  // and a CAD model can then miss the bound; with views = front it hides much more, at more
  // length (bench/hide_seams, docs/hidden-seams.md).
  double gamma = 0.0;
  double epsilon = 0.05;     // keeps hidden edges' cost above zero, so hidden seams stay short
  VisibilityOptions visibility;
};

// #E factors for V; empty when options.gamma is 0 (callers then use plain lengths).
// Throws mesh::InvalidInput for gamma < 0 or epsilon <= 0 (or non-finite).
std::vector<double> seam_weight_factors(const Eigen::VectorXd& V, const HideOptions& options);

// Sum over the flagged edges of 3D length x V(e) (model units).
double visible_length(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const Eigen::VectorXd& V,
                      const std::vector<bool>& edges);

}  // namespace visibility
