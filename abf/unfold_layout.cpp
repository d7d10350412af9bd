#include "abf/unfold_layout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"

namespace abf {

Layout unfold_layout(const mesh::TriMesh& chart, const mesh::EdgeTopology& topo,
                     const Eigen::VectorXd& corner_angles, const LayoutOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXi& F = chart.F;
  const int nf = chart.num_faces(), nv = chart.num_vertices();
  if (nf == 0) throw mesh::InvalidInput("abf::unfold_layout: chart has no faces");
  if (corner_angles.size() != 3 * nf)
    throw mesh::InvalidInput("abf::unfold_layout: " + std::to_string(corner_angles.size()) + " corner angles for " +
                              std::to_string(nf) + " faces, expected 3F");
  auto angle = [&](int c) { return std::clamp(corner_angles(c), options.min_angle, mesh::kPi - options.min_angle); };

  Layout layout;
  layout.UV = Eigen::MatrixXd::Zero(nv, 2);
  std::vector<char> placed(nv, 0), done(nf, 0);
  // Places F(f, k + 2) left of the placed edge F(f, k) -> F(f, k + 1), by the sine law.
  auto place_third = [&](int f, int k) {
    const int a = F(f, k), b = F(f, (k + 1) % 3), w = F(f, (k + 2) % 3);
    if (placed[w]) return;
    const double alpha = angle(3 * f + k);
    const double ratio = std::sin(angle(3 * f + (k + 1) % 3)) / std::sin(angle(3 * f + (k + 2) % 3));
    const Eigen::Vector2d d = (layout.UV.row(b) - layout.UV.row(a)).transpose() * ratio;
    const Eigen::Vector2d turned(std::cos(alpha) * d.x() - std::sin(alpha) * d.y(),
                                 std::sin(alpha) * d.x() + std::cos(alpha) * d.y());
    layout.UV.row(w) = layout.UV.row(a) + turned.transpose();
    placed[w] = 1;
  };
  layout.pinned[0] = F(0, 0), layout.pinned[1] = F(0, 1);
  layout.UV.row(F(0, 1)) << 1.0, 0.0;
  placed[F(0, 0)] = placed[F(0, 1)] = 1;
  place_third(0, 0);
  done[0] = 1;
  std::deque<int> queue{0};
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    for (int k = 0; k < 3; ++k) {
      const int twin = topo.twin(3 * f + k);
      if (twin < 0 || done[twin / 3]) continue;
      const int g = twin / 3;
      done[g] = 1;
      place_third(g, twin % 3);  // the twin runs F(f, k + 1) -> F(f, k): both placed
      queue.push_back(g);
    }
  }
  finish_layout(chart, topo, options.isometric_scale, layout);
  layout.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return layout;
}

}  // namespace abf
