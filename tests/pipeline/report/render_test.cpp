#include "pipeline/report/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "abf/flatten.h"
#include "pipeline/uv_layout.h"
#include "seams/compute_seams.h"
#include "seams/cut_mesh.h"
#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/shapes.h"
#include "seams/mesh/topology.h"
#include "texture/bake/rasterize.h"
#include "texture/io/image_io.h"

namespace {

using report::Camera;
using report::RenderOptions;

constexpr double kPi = mesh::kPi;

bool is_background(const io::Image& im, int x, int y, const Eigen::Vector3f& bg_srgb) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(im.at(x, y, c) - bg_srgb[c]) > 1e-6f) return false;
  return true;
}

long long count_non_background(const io::Image& im, const Eigen::Vector3f& bg_srgb) {
  long long n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += !is_background(im, x, y, bg_srgb);
  return n;
}

long long count_different(const io::Image& a, const io::Image& b) {
  long long n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      bool diff = false;
      for (int c = 0; c < 3; ++c) diff = diff || a.at(x, y, c) != b.at(x, y, c);
      n += diff;
    }
  return n;
}

// Camera on the axis through the origin at distance d along dir; the projected radius of
// the unit sphere is focal * tan(asin(1/d)), focal = (min side / 2) / tan(fov / 2).
Camera axis_camera(const Eigen::Vector3d& dir, double d, double fov = 35.0) {
  Camera cam;
  cam.eye = d * dir.normalized();
  cam.target = Eigen::Vector3d::Zero();
  cam.up = std::abs(dir.normalized().y()) < 0.99 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, 0, 1);
  cam.fov_degrees = fov;
  return cam;
}

// A size x size view from axis_camera(+z, 4): the unit sphere seen head-on.
RenderOptions front_view(int size) {
  RenderOptions o;
  o.width = o.height = size;
  o.camera = axis_camera(Eigen::Vector3d(0, 0, 1), 4.0);
  return o;
}

double projected_unit_sphere_radius(double d, double fov, int side) {
  const double focal = 0.5 * side / std::tan(0.5 * fov * kPi / 180.0);
  return focal * std::tan(std::asin(1.0 / d));
}

// Edges of mesh whose two endpoints satisfy pred, as #S x 2 vertex ids.
template <class Pred>
Eigen::MatrixXi edges_where(const mesh::TriMesh& mesh, Pred pred) {
  const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  std::vector<int> keep;
  for (int e = 0; e < topo.EV.rows(); ++e)
    if (pred(topo.EV(e, 0)) && pred(topo.EV(e, 1))) keep.push_back(e);
  Eigen::MatrixXi S(static_cast<int>(keep.size()), 2);
  for (int i = 0; i < static_cast<int>(keep.size()); ++i) S.row(i) = topo.EV.row(keep[i]);
  return S;
}

std::string out_dir() {
  const std::string dir = ::testing::TempDir() + "texflat_render_test";
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(FrameModel, BoundingSphereFillsTheView) {
  const mesh::TriMesh cube = mesh::make_cube(2);  // [-1,1]^3: radius sqrt(3)
  const Camera cam = report::frame_model(cube, 35, 25, 40);
  EXPECT_NEAR(cam.target.norm(), 0.0, 1e-12);
  const double d = (cam.eye - cam.target).norm();
  EXPECT_NEAR(1.05 * std::sqrt(3.0) / d, std::sin(20.0 * kPi / 180.0), 1e-12);
  // Elevation 25 degrees above the XZ plane, azimuth 35 degrees from +Z towards +X.
  const Eigen::Vector3d dir = (cam.eye - cam.target) / d;
  EXPECT_NEAR(std::asin(dir.y()) * 180 / kPi, 25.0, 1e-9);
  EXPECT_NEAR(std::atan2(dir.x(), dir.z()) * 180 / kPi, 35.0, 1e-9);
  EXPECT_THROW(report::frame_model(mesh::TriMesh{}), mesh::InvalidInput);
  // Straight down still gives a usable camera.
  RenderOptions o;
  o.width = o.height = 32;
  o.camera = report::frame_model(cube, 0, 90);
  EXPECT_NO_THROW(report::render_shaded(cube, o));
}

TEST(RenderShaded, SphereCoversItsProjectedDisc) {
  const mesh::TriMesh sphere = mesh::make_icosphere(5);
  for (const double d : {3.5, 6.0}) {
    RenderOptions o;
    o.width = o.height = 300;
    o.supersample = 1;  // every pixel is covered or not: the count is the area
    o.background = Eigen::Vector3f(0, 0, 0);
    o.camera = axis_camera(Eigen::Vector3d(1, 0.5, 2), d);
    const io::Image im = report::render_shaded(sphere, o);
    const double R = projected_unit_sphere_radius(d, 35.0, 300);
    const double expected = kPi * R * R;
    const double covered = static_cast<double>(count_non_background(im, Eigen::Vector3f::Zero()));
    // The inscribed polyhedron's silhouette is slightly smaller than the sphere's.
    EXPECT_NEAR(covered / expected, 1.0, 0.02) << "d = " << d << " R = " << R;
    // Outside the disc (plus a pixel) only background; well inside never background.
    long long outside_wrong = 0, inside_wrong = 0;
    for (int y = 0; y < 300; ++y)
      for (int x = 0; x < 300; ++x) {
        const double r = std::hypot(x + 0.5 - 150, y + 0.5 - 150);
        const bool bg = is_background(im, x, y, Eigen::Vector3f::Zero());
        if (r > R + 1.0 && !bg) ++outside_wrong;
        if (r < R - 2.0 && bg) ++inside_wrong;
      }
    EXPECT_EQ(outside_wrong, 0);
    EXPECT_EQ(inside_wrong, 0);
  }
}

TEST(RenderShaded, SupersampledEdgesAndThreadsDoNotChangeCoverage) {
  const mesh::TriMesh sphere = mesh::make_icosphere(4);
  RenderOptions o;
  o.width = o.height = 200;
  o.background = Eigen::Vector3f(0, 0, 0);
  o.camera = report::frame_model(sphere);
  o.threads = 1;
  const io::Image one = report::render_shaded(sphere, o);
  o.threads = 3;
  const io::Image three = report::render_shaded(sphere, o);
  EXPECT_EQ(one.pixels, three.pixels);
  // Centre pixel: the headlight hits the sphere head on: base * (ambient + diffuse), encoded.
  const float lit = 0.78f * (0.25f + 0.75f);
  const float srgb = 1.055f * std::pow(lit, 1.0f / 2.4f) - 0.055f;
  EXPECT_NEAR(one.at(100, 100, 0), srgb, 0.01f);
}

TEST(RenderShaded, FaceColorsAndCulling) {
  // A unit quad in z = 0 facing +Z, two faces coloured red and green.
  mesh::TriMesh quad;
  quad.V.resize(4, 3);
  quad.V << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  quad.F.resize(2, 3);
  quad.F << 0, 1, 2, 0, 2, 3;
  Eigen::MatrixXf colors(2, 3);
  colors << 1, 0, 0, 0, 1, 0;
  RenderOptions o;
  o.width = o.height = 100;
  o.shading = report::Shading::kFlat;
  o.camera = axis_camera(Eigen::Vector3d(0, 0, 1), 5.0);
  const io::Image im = report::render_shaded(quad, o, &colors);
  // Face 0 is below the diagonal from (-1,-1) to (1,1): the lower-right of the image.
  EXPECT_GT(im.at(70, 70, 0), 0.9f);
  EXPECT_LT(im.at(70, 70, 1), 0.05f);
  EXPECT_GT(im.at(30, 30, 1), 0.9f);
  EXPECT_LT(im.at(30, 30, 0), 0.05f);
  // From behind: two-sided draws it lit, one-sided culls it.
  o.camera = axis_camera(Eigen::Vector3d(0, 0, -1), 5.0);
  const io::Image back = report::render_shaded(quad, o, &colors);
  EXPECT_GT(back.at(50, 50, 0) + back.at(50, 50, 1), 0.9f);
  EXPECT_LT(back.at(50, 50, 2), 0.05f);
  o.two_sided = false;
  const io::Image culled = report::render_shaded(quad, o, &colors);
  EXPECT_EQ(count_non_background(culled, Eigen::Vector3f(1, 1, 1)), 0);
  Eigen::MatrixXf wrong(3, 3);
  EXPECT_THROW(report::render_shaded(quad, o, &wrong), mesh::InvalidInput);
}

TEST(RenderShaded, CameraInsideTheModelIsClipped) {
  // Eye inside the sphere: the near plane cuts the faces around the eye; everything seen is
  // the inside, so the whole image is covered.
  const mesh::TriMesh sphere = mesh::make_icosphere(3);
  RenderOptions o;
  o.width = o.height = 64;
  o.camera.eye = Eigen::Vector3d(0.2, 0.1, 0.3);
  o.camera.target = Eigen::Vector3d(1, 0, 0);
  o.camera.fov_degrees = 90;
  const io::Image im = report::render_shaded(sphere, o);
  EXPECT_EQ(count_non_background(im, Eigen::Vector3f(1, 1, 1)), 64 * 64);
}

TEST(RenderShaded, BadInputThrows) {
  const mesh::TriMesh sphere = mesh::make_icosphere(1);
  RenderOptions o;
  o.camera = report::frame_model(sphere);
  RenderOptions bad = o;
  bad.width = 0;
  EXPECT_THROW(report::render_shaded(sphere, bad), mesh::InvalidInput);
  bad = o;
  bad.supersample = 9;
  EXPECT_THROW(report::render_shaded(sphere, bad), mesh::InvalidInput);
  bad = o;
  bad.camera.eye = bad.camera.target;
  EXPECT_THROW(report::render_shaded(sphere, bad), mesh::InvalidInput);
  bad = o;
  bad.camera.up = bad.camera.target - bad.camera.eye;
  EXPECT_THROW(report::render_shaded(sphere, bad), mesh::InvalidInput);
  bad = o;
  bad.camera.fov_degrees = 180;
  EXPECT_THROW(report::render_shaded(sphere, bad), mesh::InvalidInput);
  mesh::TriMesh broken = sphere;
  broken.F(3, 1) = broken.num_vertices();
  EXPECT_THROW(report::render_shaded(broken, o), mesh::InvalidInput);
  broken = sphere;
  broken.V(0, 0) = std::nan("");
  EXPECT_THROW(report::render_shaded(broken, o), mesh::InvalidInput);
}

TEST(RenderWithSeams, FrontSeamsShowBackSeamsHide) {
  const mesh::TriMesh sphere = mesh::make_icosphere(4);
  RenderOptions o = front_view(200);
  const io::Image plain = report::render_shaded(sphere, o);

  // Edges of the cap z > 0.9 (facing the camera) and of the cap z < -0.9 (behind the sphere).
  const Eigen::MatrixXi front = edges_where(sphere, [&](int v) { return sphere.V(v, 2) > 0.9; });
  const Eigen::MatrixXi back = edges_where(sphere, [&](int v) { return sphere.V(v, 2) < -0.9; });
  ASSERT_GT(front.rows(), 20);
  ASSERT_EQ(back.rows(), front.rows());  // the icosphere is symmetric

  const Eigen::Vector3f color(0.9f, 0.1f, 0.1f);
  const io::Image with_front = report::render_with_seams(sphere, front, o, 2.0f, color);
  const io::Image with_back = report::render_with_seams(sphere, back, o, 2.0f, color);
  EXPECT_EQ(count_different(plain, with_back), 0);

  // Changed pixels lie along the projected segments (within the half width and a pixel of
  // anti-aliasing), and they cover most of the length x width of the drawn lines.
  const double R = projected_unit_sphere_radius(4.0, 35.0, 200);
  const double focal = 100.0 / std::tan(17.5 * kPi / 180.0);
  std::vector<Eigen::Vector2d> a, b;
  double drawn_length = 0.0;
  for (int s = 0; s < front.rows(); ++s) {
    auto proj = [&](int v) {
      const Eigen::Vector3d p = sphere.V.row(v).transpose();
      return Eigen::Vector2d(100 + focal * p.x() / (4.0 - p.z()), 100 - focal * p.y() / (4.0 - p.z()));
    };
    a.push_back(proj(front(s, 0)));
    b.push_back(proj(front(s, 1)));
    drawn_length += (b.back() - a.back()).norm();
  }
  long long changed = 0, far_changes = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      bool diff = false;
      for (int c = 0; c < 3; ++c) diff = diff || plain.at(x, y, c) != with_front.at(x, y, c);
      if (!diff) continue;
      ++changed;
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      double dmin = 1e30;
      for (size_t s = 0; s < a.size(); ++s) {
        const Eigen::Vector2d d = b[s] - a[s];
        const double t = std::clamp((p - a[s]).dot(d) / d.squaredNorm(), 0.0, 1.0);
        dmin = std::min(dmin, (p - a[s] - t * d).norm());
      }
      if (dmin > 1.0 + 1.0) ++far_changes;
    }
  EXPECT_EQ(far_changes, 0);
  EXPECT_GT(changed, static_cast<long long>(0.5 * drawn_length * 2.0));
  EXPECT_LT(changed, static_cast<long long>(drawn_length * 4.0 + 200));
  EXPECT_LT(R, 100.0);

  // Some line pixel reaches the seam colour.
  float best = 1.0f;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) best = std::min(best, with_front.at(x, y, 1));
  EXPECT_LT(best, 0.4f);  // green channel of (0.9, 0.1, 0.1) encoded: 0.35

  EXPECT_THROW(report::render_with_seams(sphere, Eigen::MatrixXi::Constant(1, 2, -1), o),
               mesh::InvalidInput);
}

// segment_colors: each seam in its own colour (the report's seams coloured by visibility).
TEST(RenderWithSeams, EachSegmentInItsOwnColour) {
  const mesh::TriMesh sphere = mesh::make_icosphere(4);
  const RenderOptions o = front_view(200);
  const Eigen::MatrixXi left = edges_where(sphere, [&](int v) { return sphere.V(v, 2) > 0.8 && sphere.V(v, 0) < -0.1; });
  const Eigen::MatrixXi right = edges_where(sphere, [&](int v) { return sphere.V(v, 2) > 0.8 && sphere.V(v, 0) > 0.1; });
  ASSERT_GT(left.rows(), 10);
  Eigen::MatrixXi both(left.rows() + right.rows(), 2);
  both << left, right;
  Eigen::MatrixXf colors(both.rows(), 3);
  colors.topRows(left.rows()).rowwise() = Eigen::RowVector3f(0.9f, 0.0f, 0.0f);
  colors.bottomRows(right.rows()).rowwise() = Eigen::RowVector3f(0.0f, 0.9f, 0.0f);
  const io::Image image = report::render_with_seams(sphere, both, o, 2.0f, {0.0f, 0.0f, 0.9f}, nullptr, &colors);
  // Red lines on the left half of the picture, green on the right, none in the one colour.
  int red_left = 0, red_right = 0, green_left = 0, green_right = 0, blue = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const float r = image.at(x, y, 0), g = image.at(x, y, 1), b = image.at(x, y, 2);
      if (r > 0.8f && g < 0.3f) (x < 100 ? red_left : red_right)++;
      if (g > 0.8f && r < 0.3f) (x < 100 ? green_left : green_right)++;
      if (b > 0.8f && r < 0.3f && g < 0.3f) ++blue;
    }
  EXPECT_GT(red_left, 50);
  EXPECT_GT(green_right, 50);
  EXPECT_EQ(red_right, 0);
  EXPECT_EQ(green_left, 0);
  EXPECT_EQ(blue, 0);
  const Eigen::MatrixXf short_colors = colors.topRows(3);
  EXPECT_THROW(report::render_with_seams(sphere, both, o, 2.0f, {0.0f, 0.0f, 0.9f}, nullptr, &short_colors),
               mesh::InvalidInput);
}

TEST(RenderWithSegments, EndpointsUseTheDepthTest) {
  const mesh::TriMesh sphere = mesh::make_icosphere(3);
  RenderOptions o = front_view(120);
  const io::Image plain = report::render_shaded(sphere, o);
  Eigen::MatrixXd in_front(1, 6), behind(1, 6), beside(1, 6);
  in_front << -0.5, 0, 1.5, 0.5, 0, 1.5;     // between the eye and the sphere
  behind << -0.5, 0, -1.5, 0.5, 0, -1.5;     // hidden by the sphere
  beside << 1.4, -0.5, -1.5, 1.4, 0.5, -1.5;  // behind, but outside the silhouette
  EXPECT_GT(count_different(plain, report::render_with_segments(sphere, in_front, o)), 20);
  EXPECT_EQ(count_different(plain, report::render_with_segments(sphere, behind, o)), 0);
  EXPECT_GT(count_different(plain, report::render_with_segments(sphere, beside, o)), 10);
  EXPECT_THROW(report::render_with_segments(sphere, Eigen::MatrixXd(1, 5), o), mesh::InvalidInput);
}

TEST(RenderTextured, TwoColourTextureOnAPlane) {
  // Unit square grid in z = 0, UV u = x, v = 1 - y (glTF: v down, so +Y is the image top).
  const mesh::TriMesh grid = mesh::make_grid(4, 4);
  Eigen::MatrixXd UV(grid.num_vertices(), 2);
  for (int i = 0; i < grid.num_vertices(); ++i) UV.row(i) << grid.V(i, 0), 1.0 - grid.V(i, 1);
  io::Image tex(64, 4, 3, 0.0f);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 64; ++x) tex.at(x, y, x < 32 ? 0 : 2) = 1.0f;  // red | blue
  RenderOptions o;
  o.width = o.height = 100;
  o.camera.eye = Eigen::Vector3d(0.5, 0.5, 3);
  o.camera.target = Eigen::Vector3d(0.5, 0.5, 0);
  const io::Image im = report::render_textured(grid, UV, tex, o);
  // The square projects to 50 +- h pixels; h = focal * 0.5 / 3.
  const double h = 50.0 / std::tan(17.5 * kPi / 180.0) * 0.5 / 3.0;
  long long red_left = 0, blue_right = 0, wrong = 0, covered = 0;
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const float r = im.at(x, y, 0), g = im.at(x, y, 1), b = im.at(x, y, 2);
      const double dx = std::abs(x + 0.5 - 50), dy = std::abs(y + 0.5 - 50);
      const bool background = r == 1.0f && g == 1.0f && b == 1.0f;
      if (dx > h + 1 || dy > h + 1) {
        EXPECT_TRUE(background) << x << " " << y;
        continue;
      }
      if (dx > h - 2 || dy > h - 2 || dx < 3) continue;  // rims (repeat wrap, anti-aliasing), middle
      ++covered;
      if (x < 50 && r > 0.8f && b < 0.05f && g < 0.05f) ++red_left;
      else if (x >= 50 && b > 0.8f && r < 0.05f && g < 0.05f) ++blue_right;
      else ++wrong;
    }
  EXPECT_GT(covered, 1500);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(red_left + blue_right, covered);
  EXPECT_NEAR(static_cast<double>(red_left), static_cast<double>(blue_right), 0.02 * covered);
  // Seen from below (two-sided) the halves swap sides.
  o.camera.eye = Eigen::Vector3d(0.5, 0.5, -3);
  const io::Image below = report::render_textured(grid, UV, tex, o);
  EXPECT_GT(below.at(30, 50, 2), 0.8f);
  EXPECT_GT(below.at(70, 50, 0), 0.8f);
  EXPECT_THROW(report::render_textured(grid, UV.topRows(3), tex, o), mesh::InvalidInput);
  EXPECT_THROW(report::render_textured(grid, UV, io::Image{}, o), mesh::InvalidInput);
}

TEST(RenderUvLayout, FilledPixelsAreTheTriangles) {
  // A disk mapped into the middle of [0,1]^2: UV = 0.5 + 0.4 (x, y).
  const mesh::TriMesh disk = mesh::make_disk(12, 40);
  Eigen::MatrixXd UV(disk.num_vertices(), 2);
  for (int i = 0; i < disk.num_vertices(); ++i) UV.row(i) << 0.5 + 0.4 * disk.V(i, 0), 0.5 + 0.4 * disk.V(i, 1);
  double area = 0.0;
  for (int f = 0; f < disk.num_faces(); ++f)
    area += std::abs(mesh::signed_area_2d(UV.row(disk.F(f, 0)).transpose(), UV.row(disk.F(f, 1)).transpose(),
                                           UV.row(disk.F(f, 2)).transpose()));
  report::UvLayoutOptions o;
  o.size = 257;
  o.supersample = 1;
  o.edge_width_px = 0;
  o.boundary_width_px = 0;
  const io::Image im = report::render_uv_layout(disk.F, UV, o);
  const long long filled = count_non_background(im, Eigen::Vector3f(1, 1, 1));
  // Route 1: the area in pixels (within the pixels the boundary crosses).
  const double perimeter = 2 * kPi * 0.4 * o.size;
  EXPECT_NEAR(static_cast<double>(filled), area * o.size * o.size, perimeter);
  // Route 2: the atlas rasterizer's covered texels under the same fill rule, exactly.
  bake::RasterOptions ro;
  ro.width = ro.height = o.size;
  EXPECT_EQ(filled, bake::rasterize(disk.F, UV, ro).covered_texels);
  // No red overlap tint on a layout without overlaps; with the disk twice, all overlaps.
  Eigen::MatrixXi FF(2 * disk.num_faces(), 3);
  FF << disk.F, disk.F;
  const io::Image twice = report::render_uv_layout(FF, UV, o);
  const auto count_tinted = [&](const io::Image& image) {
    long long n = 0;
    for (int y = 0; y < o.size; ++y)
      for (int x = 0; x < o.size; ++x)
        n += image.at(x, y, 0) > 0.95f && image.at(x, y, 1) < 0.4f && image.at(x, y, 2) < 0.4f;
    return n;
  };
  EXPECT_EQ(count_tinted(im), 0);
  EXPECT_EQ(count_tinted(twice), filled);
  EXPECT_EQ(count_non_background(twice, Eigen::Vector3f(1, 1, 1)), filled);

  // Checker: the cell parity at the centre of cell (7, 7) (even) and (8, 7) (odd).
  o.checker_cells = 16;
  const auto cell_centre = [&](int i) { return static_cast<int>((i + 0.5) / 16.0 * o.size); };
  EXPECT_NE(im.at(cell_centre(7), cell_centre(7), 2), im.at(cell_centre(8), cell_centre(7), 2));
  EXPECT_EQ(im.at(cell_centre(7), cell_centre(7), 2), im.at(cell_centre(8), cell_centre(8), 2));

  // With edges: the boundary circle is drawn in the (opaque) edge colour.
  report::UvLayoutOptions e;
  e.size = 256;
  const io::Image edges = report::render_uv_layout(disk.F, UV, e);
  const int xb = static_cast<int>(0.9 * 256);  // the rightmost boundary point (0.9, 0.5)
  float darkest = 1.0f;
  for (int x = xb - 2; x <= xb + 2; ++x) darkest = std::min(darkest, edges.at(x, 128, 0));
  EXPECT_LT(darkest, 0.2f);
  EXPECT_THROW(report::render_uv_layout(disk.F, UV.leftCols(1), o), mesh::InvalidInput);
}

TEST(RenderImages, PngRoundTrip) {
  const mesh::TriMesh sphere = mesh::make_icosphere(3);
  RenderOptions o;
  o.width = 96;
  o.height = 64;
  o.camera = report::frame_model(sphere);
  const io::Image im = report::render_shaded(sphere, o);
  ASSERT_EQ(im.width, 96);
  ASSERT_EQ(im.height, 64);
  ASSERT_EQ(im.channels, 3);
  const std::string path = out_dir() + "/roundtrip.png";
  io::write_image(path, im);
  const io::Image back = io::read_image(path);
  ASSERT_EQ(back.width, im.width);
  ASSERT_EQ(back.height, im.height);
  ASSERT_EQ(back.channels, 3);
  for (size_t i = 0; i < im.pixels.size(); ++i)
    ASSERT_NEAR(back.pixels[i], std::round(im.pixels[i] * 255.0f) / 255.0f, 1e-6f) << i;
}

// The four panels of the report on the built-in default model, written to the test's
// temporary directory (render_test_spiky_*.png) for a look.
TEST(RenderPanels, SpikySphere) {
  const mesh::TriMesh mesh = mesh::make_spiky_sphere(4);
  const mesh::EdgeTopology topo = mesh::build_edge_topology(mesh.F, mesh.num_vertices());
  const seams::SeamResult seam = seams::compute_seams(mesh, topo);
  ASSERT_GT(seam.seam_edges, 0);
  Eigen::MatrixXi S(seam.seam_edges, 2);
  for (int i = 0; i < seam.seam_edges; ++i) S.row(i) = topo.EV.row(seam.edges[i]);

  RenderOptions o;
  o.camera = report::frame_model(mesh);
  const io::Image shaded = report::render_shaded(mesh, o);
  const io::Image seamed = report::render_with_seams(mesh, S, o);
  const long long changed = count_different(shaded, seamed);
  // At most the whole seam length in pixels x (width + anti-aliasing), at least some of it.
  const double focal = 400.0 / std::tan(17.5 * kPi / 180.0);
  const double dist = (o.camera.eye - o.camera.target).norm();
  const double pixels_per_unit = focal / dist;
  EXPECT_GT(changed, 0.2 * seam.total_length * pixels_per_unit * 2.5);
  EXPECT_LT(changed, 2.0 * seam.total_length * pixels_per_unit * 4.5);

  const seams::CutMesh cut = seams::cut_mesh(mesh, topo, seam.is_seam_edge);
  const abf::Flattening flat = abf::flatten(cut.mesh);
  const Eigen::MatrixXd UV = pipeline::unit_square_uv(flat.UV);
  const io::Image layout = report::render_uv_layout(cut.mesh.F, UV, 800);
  io::Image checker(512, 512, 3);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x)
      for (int c = 0; c < 3; ++c)
        checker.at(x, y, c) = ((x / 16 + y / 16) % 2) ? (c == 2 ? 0.8f : 0.25f) : 0.95f;
  const io::Image textured = report::render_textured(cut.mesh, UV, checker, o);

  // Heat map: per-face colour from the face's area ratio UV / 3D (normalized), blue to red.
  const Eigen::VectorXd area3 = mesh::face_areas(cut.mesh);
  Eigen::VectorXd ratio(cut.mesh.num_faces());
  double total_uv = 0.0;
  for (int f = 0; f < cut.mesh.num_faces(); ++f) {
    ratio[f] = std::abs(mesh::signed_area_2d(UV.row(cut.mesh.F(f, 0)).transpose(),
                                              UV.row(cut.mesh.F(f, 1)).transpose(),
                                              UV.row(cut.mesh.F(f, 2)).transpose()));
    total_uv += ratio[f];
  }
  Eigen::MatrixXf heat(cut.mesh.num_faces(), 3);
  for (int f = 0; f < cut.mesh.num_faces(); ++f) {
    const double r = (ratio[f] / total_uv) / (area3[f] / area3.sum());
    const float t = static_cast<float>(std::clamp(0.5 + 0.5 * std::log2(std::max(r, 1e-9)) / 2.0, 0.0, 1.0));
    heat.row(f) << t, 0.15f, 1.0f - t;
  }
  // The seams of the original mesh drawn on the cut mesh, by their endpoints.
  Eigen::MatrixXd ends(S.rows(), 6);
  for (int i = 0; i < S.rows(); ++i) ends.row(i) << mesh.V.row(S(i, 0)), mesh.V.row(S(i, 1));
  const io::Image heat_im =
      report::render_with_segments(cut.mesh, ends, o, 2.5f, Eigen::Vector3f(0, 0, 0), &heat);
  io::Image heat_plain = report::render_shaded(cut.mesh, o, &heat);
  EXPECT_GT(count_different(heat_plain, heat_im), changed / 2);

  const std::string dir = out_dir();
  io::write_image(dir + "/render_test_spiky_seams.png", seamed);
  io::write_image(dir + "/render_test_spiky_layout.png", layout);
  io::write_image(dir + "/render_test_spiky_textured.png", textured);
  io::write_image(dir + "/render_test_spiky_heat.png", heat_im);
  // The textured model covers the same pixels as the shaded one (the cut does not open gaps).
  const long long a = count_non_background(shaded, Eigen::Vector3f(1, 1, 1));
  const long long b = count_non_background(textured, Eigen::Vector3f(1, 1, 1));
  EXPECT_NEAR(static_cast<double>(b), static_cast<double>(a), 0.001 * a);
}

}  // namespace
