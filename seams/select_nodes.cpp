#include "seams/select_nodes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace seams {
namespace {

constexpr double kRadiusSlack = 1e-9;  // relative, on R^2

void check_input(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SelectOptions& o) {
  const auto in_unit = [](double x) { return std::isfinite(x) && x > 0.0 && x <= 1.0; };
  if (!in_unit(o.c0_threshold) || !in_unit(o.c00_threshold) || !in_unit(o.cr_threshold))
    throw mesh::InvalidInput("select_nodes: thresholds must lie in (0, 1], got C0 " + std::to_string(o.c0_threshold) +
                       ", C00 " + std::to_string(o.c00_threshold) + ", Cr " + std::to_string(o.cr_threshold));
  if (o.c00_threshold < o.c0_threshold)
    throw mesh::InvalidInput("select_nodes: C00 threshold " + std::to_string(o.c00_threshold) + " below C0 threshold " +
                       std::to_string(o.c0_threshold));
  if (!std::isfinite(o.r) || o.r < 0.0) throw mesh::InvalidInput("select_nodes: r must be >= 0, got " + std::to_string(o.r));
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  if (topo.num_faces() != nf || topo.num_vertices != nv)
    throw mesh::InvalidInput("select_nodes: topology has " + std::to_string(topo.num_faces()) + " faces and " +
                       std::to_string(topo.num_vertices) + " vertices, mesh " + std::to_string(nf) + " and " +
                       std::to_string(nv));
}

Eigen::Vector3d position(const mesh::TriMesh& mesh, int v) {
  return Eigen::Vector3d(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
}

// Angle sums and longest edges in one pass over the corners.
struct CornerMeasures {
  std::vector<double> angle;       // 3F
  Eigen::VectorXd angle_sum;       // #V
  Eigen::VectorXd longest;         // #V, longest edge at the vertex
};

CornerMeasures corner_measures(const mesh::TriMesh& mesh) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const auto& F = mesh.F;
  CornerMeasures m{std::vector<double>(3 * static_cast<size_t>(nf)), Eigen::VectorXd::Zero(nv),
                   Eigen::VectorXd::Zero(nv)};
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      const Eigen::Vector3d pa = position(mesh, a);
      m.angle[3 * f + k] = mesh::angle_at(pa, position(mesh, b), position(mesh, c));
      m.angle_sum(a) += m.angle[3 * f + k];
      const double len = (position(mesh, b) - pa).norm();
      m.longest(a) = std::max(m.longest(a), len);
      m.longest(b) = std::max(m.longest(b), len);
    }
  return m;
}

// The region Mr(n) grown face by face and the sum of the angles tau at its border.
// Stamps instead of clearing per node: face_stamp = n+1 marks a face of Mr(n),
// face_reject = n+1 a face seen and left out.
class RegionGrowth {
 public:
  RegionGrowth(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const std::vector<double>& angle)
      : mesh_(mesh), topo_(topo), angle_(angle), face_stamp_(mesh.num_faces(), 0), face_reject_(mesh.num_faces(), 0) {}

  // Sum of tau over the border of Mr(n), R2 = R^2 (with slack).
  double border_angle_sum(int n, double R2) {
    const auto& F = mesh_.F;
    const Eigen::Vector3d pn = position(mesh_, n);
    const int stamp = n + 1;
    region_.clear();
    const int f0 = topo_.vertex_corner(n) / 3;
    face_stamp_[f0] = stamp;
    region_.push_back(f0);
    double tau = 0.0;
    for (size_t i = 0; i < region_.size(); ++i) {
      const int f = region_[i];
      for (int k = 0; k < 3; ++k) {
        const int t = topo_.twin(3 * f + k);
        if (t >= 0) {  // else a mesh boundary edge, a border of Mr(n)
          const int g = t / 3;
          if (face_stamp_[g] == stamp) continue;
          if (face_reject_[g] != stamp && inside(g, n, pn, R2)) {
            face_stamp_[g] = stamp;
            region_.push_back(g);
            continue;
          }
          face_reject_[g] = stamp;
        }
        // The border edge of a face around n is opposite n's corner: tau is that
        // corner's angle (the same expression, so r = 0 gives Cr = C0 exactly).
        const int opposite = 3 * f + (k + 2) % 3;
        tau += F(f, (k + 2) % 3) == n ? angle_[opposite]
                                      : mesh::angle_at(pn, position(mesh_, F(f, k)), position(mesh_, F(f, (k + 1) % 3)));
      }
    }
    return tau;
  }

 private:
  bool inside(int f, int n, const Eigen::Vector3d& pn, double R2) const {
    for (int k = 0; k < 3; ++k)
      if (mesh_.F(f, k) == n) return true;  // faces around n are always in Mr(n)
    for (int k = 0; k < 3; ++k)
      if ((position(mesh_, mesh_.F(f, k)) - pn).squaredNorm() > R2) return false;
    return true;
  }

  const mesh::TriMesh& mesh_;
  const mesh::EdgeTopology& topo_;
  const std::vector<double>& angle_;
  std::vector<int> face_stamp_, face_reject_;
  std::vector<int> region_;
};

// §2's thresholds on C0 and Cr.
void pick_nodes(const SelectOptions& options, Selection& s) {
  for (int n = 0; n < static_cast<int>(s.selected.size()); ++n) {
    const double c0 = s.C0(n), cr = s.Cr(n);
    if (std::isnan(c0)) continue;
    bool pick = c0 < options.c0_threshold ||
                (options.c0_threshold < c0 && c0 < options.c00_threshold && cr < options.cr_threshold);
    if (!pick && options.select_saddles && c0 > 1.0 / options.c0_threshold) {
      pick = true;
      ++s.saddles_selected;
    }
    s.selected[n] = pick;
    if (pick) ++s.num_selected;
  }
}

}  // namespace

Selection select_nodes(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SelectOptions& options) {
  check_input(mesh, topo, options);
  const int nv = mesh.num_vertices();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double two_pi = 2.0 * mesh::kPi;
  Selection s;
  s.C0 = Eigen::VectorXd::Constant(nv, nan);
  s.Cr = Eigen::VectorXd::Constant(nv, nan);
  s.selected.assign(nv, false);

  const CornerMeasures corners = corner_measures(mesh);
  RegionGrowth region(mesh, topo, corners.angle);
  for (int n = 0; n < nv; ++n) {
    if (topo.vertex_corner(n) < 0 || topo.boundary_vertex[n]) continue;
    s.C0(n) = corners.angle_sum(n) / two_pi;
    const double R = options.r * corners.longest(n);
    // Relative slack so that nodes at exactly distance R (regular meshes) count as
    // inside at any scale, not depending on rounding.
    const double R2 = R * R * (1.0 + kRadiusSlack);
    s.Cr(n) = region.border_angle_sum(n, R2) / two_pi;
  }
  pick_nodes(options, s);
  return s;
}

}  // namespace seams
