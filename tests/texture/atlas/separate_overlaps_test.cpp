#include "texture/atlas/separate_overlaps.h"

#include <gtest/gtest.h>

#include "tests/texture/atlas/chart_fixtures.h"

#include <cmath>
#include <numeric>

#include "seams/mesh/geometry.h"

namespace {

// A flat nx x 2 strip of unit cells whose UV winds `turns` times around an annulus: beyond
// one turn its end lies over its start.
void wound_strip(int nx, double turns, mesh::TriMesh& mesh, Eigen::MatrixXd& UV) {
  const int nv = (nx + 1) * 3;
  mesh.V.resize(nv, 3);
  UV.resize(nv, 2);
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int v = j * (nx + 1) + i;
      mesh.V.row(v) << i, j, 0.0;
      const double angle = turns * 2 * mesh::kPi * i / nx, radius = 10.0 + j;
      UV.row(v) << radius * std::cos(angle), radius * std::sin(angle);
    }
  mesh.F.resize(4 * nx, 3);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      mesh.F.row(2 * (j * nx + i)) << a, b, d;
      mesh.F.row(2 * (j * nx + i) + 1) << a, d, c;
    }
}

double cut_length(const mesh::TriMesh& mesh, const std::vector<std::vector<int>>& pieces) {
  std::vector<int> piece_of(mesh.num_faces(), -1);
  for (size_t p = 0; p < pieces.size(); ++p)
    for (int f : pieces[p]) piece_of[f] = static_cast<int>(p);
  double length = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int g = f + 1; g < mesh.num_faces(); ++g) {
      int shared[2], n = 0;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          if (mesh.F(f, k) == mesh.F(g, l) && n < 2) shared[n++] = mesh.F(f, k);
      if (n == 2 && piece_of[f] != piece_of[g]) length += (mesh.V.row(shared[0]) - mesh.V.row(shared[1])).norm();
    }
  return length;
}

using texture_test::all_faces;

// A wound strip, separated, with the checks every separation must pass: overlap-free
// pieces that together hold every face.
struct Separated {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  atlas::SeparateResult r;
  Separated(int nx, double turns) {
    wound_strip(nx, turns, mesh, UV);
    r = atlas::separate_overlaps(mesh, UV, all_faces(mesh));
    size_t faces = 0;
    for (const auto& piece : r.pieces) {
      faces += piece.size();
      EXPECT_TRUE(atlas::overlapping_pairs(mesh.F, UV, piece, 100000).pairs.empty());
    }
    EXPECT_EQ(faces, static_cast<size_t>(mesh.num_faces()));
  }
};

TEST(SeparateOverlaps, WoundStripIsCutOnceStraightAcross) {
  const Separated s(40, 1.25);
  EXPECT_EQ(s.r.status, atlas::SeparateStatus::cut);
  EXPECT_EQ(s.r.cuts, 1);
  EXPECT_EQ(s.r.pieces.size(), 2u);
  // The shortest cut across the strip: two unit edges.
  EXPECT_NEAR(cut_length(s.mesh, s.r.pieces), 2.0, 1e-12);
}

TEST(SeparateOverlaps, StripWoundOverItselfIsCutAcrossItsBand) {
  // 2.5 turns: every face lies over another, so the overlapping faces are one region that
  // overlaps itself; it is halved and cut across until no piece overlaps.
  const Separated s(100, 2.5);
  EXPECT_EQ(s.r.status, atlas::SeparateStatus::cut);
  EXPECT_GE(s.r.cuts, 2);
  EXPECT_LE(s.r.cuts, 4);
  EXPECT_EQ(s.r.pieces.size(), static_cast<size_t>(s.r.cuts) + 1);
  // Each cut goes across the band: two unit edges, or a unit edge and a diagonal where the
  // two halves of a region meet.
  EXPECT_GE(cut_length(s.mesh, s.r.pieces), 2.0 * s.r.cuts - 1e-12);
  EXPECT_LE(cut_length(s.mesh, s.r.pieces), (1 + std::sqrt(2.0)) * s.r.cuts + 1e-12);
}

TEST(SeparateOverlaps, ChartWithoutOverlapStaysWhole) {
  const Separated s(40, 0.75);
  EXPECT_EQ(s.r.status, atlas::SeparateStatus::no_overlap);
  ASSERT_EQ(s.r.pieces.size(), 1u);
  EXPECT_EQ(s.r.pieces[0], all_faces(s.mesh));
}

TEST(SeparateOverlaps, PairsListedOnceEach) {
  mesh::TriMesh mesh;
  Eigen::MatrixXd UV;
  wound_strip(40, 1.25, mesh, UV);
  const atlas::OverlapPairs found = atlas::overlapping_pairs(mesh.F, UV, all_faces(mesh), 100000);
  ASSERT_TRUE(found.complete);
  ASSERT_FALSE(found.pairs.empty());
  for (const auto& [i, j] : found.pairs) {
    EXPECT_LT(i, j);
    // Only the first and the last quarter turn overlap.
    EXPECT_LT(i / 2 % 40, 11);
    EXPECT_GE(j / 2 % 40, 29);
  }
  auto sorted = found.pairs;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_FALSE(atlas::overlapping_pairs(mesh.F, UV, all_faces(mesh), 3).complete);
}

}  // namespace
