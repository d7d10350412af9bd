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

void check_options(const SelectOptions& o) {
  const auto in_unit = [](double x) { return std::isfinite(x) && x > 0.0 && x <= 1.0; };
  if (!in_unit(o.c0_threshold) || !in_unit(o.c00_threshold) || !in_unit(o.cr_threshold))
    throw mesh::InvalidInput("select_nodes: thresholds must lie in (0, 1], got C0 " + std::to_string(o.c0_threshold) +
                       ", C00 " + std::to_string(o.c00_threshold) + ", Cr " + std::to_string(o.cr_threshold));
  if (o.c00_threshold < o.c0_threshold)
    throw mesh::InvalidInput("select_nodes: C00 threshold " + std::to_string(o.c00_threshold) + " below C0 threshold " +
                       std::to_string(o.c0_threshold));
  if (!std::isfinite(o.r) || o.r < 0.0) throw mesh::InvalidInput("select_nodes: r must be >= 0, got " + std::to_string(o.r));
}

}  // namespace

Selection select_nodes(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const SelectOptions& options) {
  check_options(options);
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  if (topo.num_faces() != nf || topo.num_vertices != nv)
    throw mesh::InvalidInput("select_nodes: topology has " + std::to_string(topo.num_faces()) + " faces and " +
                       std::to_string(topo.num_vertices) + " vertices, mesh " + std::to_string(nf) + " and " +
                       std::to_string(nv));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double two_pi = 2.0 * mesh::kPi;
  const auto& V = mesh.V;
  const auto& F = mesh.F;
  const auto pos = [&V](int v) { return Eigen::Vector3d(V(v, 0), V(v, 1), V(v, 2)); };

  Selection s;
  s.C0 = Eigen::VectorXd::Constant(nv, nan);
  s.Cr = Eigen::VectorXd::Constant(nv, nan);
  s.selected.assign(nv, false);

  // Angle sums and longest edges in one pass over the corners.
  Eigen::VectorXd angle_sum = Eigen::VectorXd::Zero(nv);
  Eigen::VectorXd longest = Eigen::VectorXd::Zero(nv);
  std::vector<double> angle(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      const Eigen::Vector3d pa = pos(a);
      angle[3 * f + k] = mesh::angle_at(pa, pos(b), pos(c));
      angle_sum(a) += angle[3 * f + k];
      const double len = (pos(b) - pa).norm();
      longest(a) = std::max(longest(a), len);
      longest(b) = std::max(longest(b), len);
    }

  // Region growth uses stamps instead of clearing per node: face_stamp = n+1 marks a
  // face of Mr(n), face_reject = n+1 a face seen and left out.
  std::vector<int> face_stamp(nf, 0), face_reject(nf, 0);
  std::vector<int> region;
  for (int n = 0; n < nv; ++n) {
    if (topo.vertex_corner(n) < 0 || topo.boundary_vertex[n]) continue;
    s.C0(n) = angle_sum(n) / two_pi;
    const double R = options.r * longest(n);
    // Relative slack so that nodes at exactly distance R (regular meshes) count as
    // inside at any scale, not depending on rounding.
    const double R2 = R * R * (1.0 + kRadiusSlack);
    const Eigen::Vector3d pn = pos(n);
    const int stamp = n + 1;
    const auto inside = [&](int f) {
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (v == n) return true;  // faces around n are always in Mr(n)
      }
      for (int k = 0; k < 3; ++k)
        if ((pos(F(f, k)) - pn).squaredNorm() > R2) return false;
      return true;
    };
    region.clear();
    const int f0 = topo.vertex_corner(n) / 3;
    face_stamp[f0] = stamp;
    region.push_back(f0);
    double tau = 0.0;
    for (size_t i = 0; i < region.size(); ++i) {
      const int f = region[i];
      for (int k = 0; k < 3; ++k) {
        const int t = topo.twin(3 * f + k);
        if (t >= 0) {  // else a mesh boundary edge, a border of Mr(n)
          const int g = t / 3;
          if (face_stamp[g] == stamp) continue;
          if (face_reject[g] != stamp && inside(g)) {
            face_stamp[g] = stamp;
            region.push_back(g);
            continue;
          }
          face_reject[g] = stamp;
        }
        // The border edge of a face around n is opposite n's corner: tau is that
        // corner's angle (the same expression, so r = 0 gives Cr = C0 exactly).
        const int opposite = 3 * f + (k + 2) % 3;
        tau += F(f, (k + 2) % 3) == n ? angle[opposite] : mesh::angle_at(pn, pos(F(f, k)), pos(F(f, (k + 1) % 3)));
      }
    }
    s.Cr(n) = tau / two_pi;
  }

  for (int n = 0; n < nv; ++n) {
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
  return s;
}

}  // namespace seams
