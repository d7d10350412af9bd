#include "texture/atlas/snap_to_float.h"

#include <cmath>
#include <limits>
#include <vector>

#include "seams/mesh/geometry.h"

namespace atlas {
namespace {

double signed_area(const Eigen::MatrixXd& UV, const Eigen::MatrixXi& F, int f) {
  return mesh::signed_area_2d(UV.row(F(f, 0)).transpose(), UV.row(F(f, 1)).transpose(),
                               UV.row(F(f, 2)).transpose());
}

// x moved by `steps` float steps (negative: down), as a double.
double float_steps(double x, int steps) {
  float y = static_cast<float>(x);
  const float towards = steps > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
  for (int s = 0; s < std::abs(steps); ++s) y = std::nextafter(y, towards);
  return y;
}

}  // namespace

SnapResult snap_uv_to_float(const Eigen::MatrixXi& F, Eigen::MatrixXd& UV, int sign) {
  SnapResult result;
  const int nf = static_cast<int>(F.rows()), nv = static_cast<int>(UV.rows());
  std::vector<char> oriented(nf);
  for (int f = 0; f < nf; ++f) oriented[f] = sign * signed_area(UV, F, f) > 0.0;
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 2; ++c) UV(v, c) = static_cast<float>(UV(v, c));

  auto keeps_sign = [&](int f) { return sign * signed_area(UV, F, f) > 0.0; };
  std::vector<int> inverted;
  for (int f = 0; f < nf; ++f)
    if (oriented[f] && !keeps_sign(f)) inverted.push_back(f);
  if (inverted.empty()) return result;

  std::vector<std::vector<int>> faces_of(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) faces_of[F(f, k)].push_back(f);
  const int directions[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (int f : inverted) {
    if (keeps_sign(f)) {  // an earlier repair fixed it too
      ++result.repaired;
      continue;
    }
    bool fixed = false;
    for (int steps = 1; steps <= kMaxSnapSteps && !fixed; ++steps) {
      for (int k = 0; k < 3 && !fixed; ++k) {
        const int v = F(f, k);
        const Eigen::RowVector2d original = UV.row(v);
        // The faces around v that have their orientation now must keep it.
        std::vector<int> guarded;
        for (int g : faces_of[v])
          if (g != f && keeps_sign(g)) guarded.push_back(g);
        for (const auto& d : directions) {
          UV(v, 0) = float_steps(original(0), d[0] * steps);
          UV(v, 1) = float_steps(original(1), d[1] * steps);
          bool ok = keeps_sign(f);
          for (size_t i = 0; ok && i < guarded.size(); ++i) ok = keeps_sign(guarded[i]);
          if (ok) {
            fixed = true;
            break;
          }
        }
        if (!fixed) UV.row(v) = original;
      }
    }
    if (fixed) ++result.repaired;
    else ++result.unrepaired;
  }
  return result;
}

}  // namespace atlas
