#include "pipeline/report/render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "pipeline/report/screen_raster.h"
#include "texture/bake/bake.h"

namespace report {
namespace {

using namespace detail;  // the rasterizer core (pipeline/report/screen_raster.h)

constexpr double kNearFraction = 1e-4;  // near plane at this * bounding_box_diagonal
constexpr double kFrameMargin = 1.05;   // frame_model: room around the bounding sphere

std::string str(double v) { return std::to_string(v); }

// ---- the camera ---------------------------------------------------------------------------

struct View {
  Eigen::Vector3d eye, right, up, forward;  // orthonormal camera frame (up = image up)
  double focal = 1;                         // samples per unit of tan(angle)
  double cx = 0, cy = 0;                    // image centre in samples
  int W = 0, H = 0;                         // samples
  double near = 0;

  Eigen::Vector3d to_camera(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - eye;
    return {d.dot(right), d.dot(up), d.dot(forward)};
  }
  Eigen::Vector2d project(const Eigen::Vector3d& c) const {
    return {cx + focal * c.x() / c.z(), cy - focal * c.y() / c.z()};
  }
  // The near plane and the guard band as planes of camera space (plane . (p,1) >= 0 inside).
  std::array<Eigen::Vector4d, 5> planes() const {
    const double gx = cx + kGuard * W, gy = cy + kGuard * H;  // |screen - centre| <= g
    return {Eigen::Vector4d(0, 0, 1, -near), Eigen::Vector4d(-focal, 0, gx, 0),
            Eigen::Vector4d(focal, 0, gx, 0), Eigen::Vector4d(0, focal, gy, 0),
            Eigen::Vector4d(0, -focal, gy, 0)};
  }
};

void check_options(const char* fn, const RenderOptions& o) {
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384) {
    throw mesh::InvalidInput(std::string(fn) + ": image size " + std::to_string(o.width) + "x" +
                              std::to_string(o.height) + " outside 1..16384");
  }
  if (o.supersample < 1 || o.supersample > 8 ||
      static_cast<long long>(std::max(o.width, o.height)) * o.supersample > kMaxSamples) {
    throw mesh::InvalidInput(std::string(fn) + ": supersample " + std::to_string(o.supersample) +
                              " outside 1..8 or image side * supersample above " +
                              std::to_string(kMaxSamples));
  }
  if (!(o.camera.fov_degrees > 0.0 && o.camera.fov_degrees < 180.0)) {
    throw mesh::InvalidInput(std::string(fn) + ": camera fov_degrees " +
                              str(o.camera.fov_degrees) + " outside (0, 180)");
  }
  if (!o.camera.eye.allFinite() || !o.camera.target.allFinite() || !o.camera.up.allFinite()) {
    throw mesh::InvalidInput(std::string(fn) + ": camera eye/target/up not finite");
  }
  const Eigen::Vector3d d = o.camera.target - o.camera.eye;
  if (!(d.norm() > 0.0)) throw mesh::InvalidInput(std::string(fn) + ": camera eye equals target");
  if (!(d.normalized().cross(o.camera.up).norm() > 1e-9)) {
    throw mesh::InvalidInput(std::string(fn) + ": camera up is zero or parallel to the view direction");
  }
  if (!(o.seam_depth_bias >= 0.0) || !std::isfinite(o.seam_depth_bias)) {
    throw mesh::InvalidInput(std::string(fn) + ": seam_depth_bias " + str(o.seam_depth_bias) +
                              " is not a finite value >= 0");
  }
  if (o.threads < 0) throw mesh::InvalidInput(std::string(fn) + ": threads < 0");
}

void check_mesh(const char* fn, const mesh::TriMesh& mesh) {
  if (mesh.V.cols() != 3 && mesh.V.rows() > 0) {
    throw mesh::InvalidInput(std::string(fn) + ": V has " + std::to_string(mesh.V.cols()) +
                              " columns, expected 3");
  }
  if (mesh.F.rows() > 0 && mesh.F.cols() != 3) {
    throw mesh::InvalidInput(std::string(fn) + ": F has " + std::to_string(mesh.F.cols()) +
                              " columns, expected 3");
  }
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v < 0 || v >= mesh.num_vertices()) {
        throw mesh::InvalidInput(std::string(fn) + ": face " + std::to_string(f) + " vertex index " +
                                  std::to_string(v) + " out of range 0.." +
                                  std::to_string(mesh.num_vertices() - 1));
      }
      if (!mesh.V.row(v).allFinite()) {
        throw mesh::InvalidInput(std::string(fn) + ": vertex " + std::to_string(v) + " of face " +
                                  std::to_string(f) + " is not finite");
      }
    }
}

View make_view(const mesh::TriMesh& mesh, const RenderOptions& o) {
  View v;
  const Camera& cam = o.camera;
  v.eye = cam.eye;
  v.forward = (cam.target - cam.eye).normalized();
  v.right = v.forward.cross(cam.up).normalized();
  v.up = v.right.cross(v.forward);
  v.W = o.width * o.supersample;
  v.H = o.height * o.supersample;
  v.cx = 0.5 * v.W;
  v.cy = 0.5 * v.H;
  v.focal = 0.5 * std::min(v.W, v.H) / std::tan(0.5 * cam.fov_degrees * mesh::kPi / 180.0);
  const double diag = mesh::bounding_box_diagonal(mesh);
  v.near = diag > 0.0 ? kNearFraction * diag : 1e-12;
  return v;
}

// ---- the model pass: a visibility buffer (depth, face, barycentrics per sample) ------------

struct Frame {
  View view;
  std::vector<float> depth;  // camera depth per sample, +inf where no face
  std::vector<int> face;     // -1 where no face
  std::vector<Eigen::Vector2f> bary;  // barycentrics of corners 1 and 2 (corner 0: 1 - sum)
  Eigen::MatrixXd face_normal;        // #F x 3 unit (0 for degenerate faces)
  int threads = 1;
};

// (p1 - p0) x (p2 - p0) of face f.
Eigen::Vector3d face_cross(const mesh::TriMesh& mesh, int f) {
  const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
  const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
  const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
  return (p1 - p0).cross(p2 - p0);
}

Eigen::MatrixXd face_normals(const mesh::TriMesh& mesh) {
  Eigen::MatrixXd N(mesh.num_faces(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d n = face_cross(mesh, f);
    const double len = n.norm();
    N.row(f) = len > 0.0 ? Eigen::RowVector3d(n.transpose() / len) : Eigen::RowVector3d::Zero();
  }
  return N;
}

// The vertices in camera space, with their outcodes against the view's clip planes.
struct CameraVertices {
  std::vector<Eigen::Vector3d> cam;
  std::vector<uint8_t> outcode;
  std::array<Eigen::Vector4d, 5> planes;
};

CameraVertices camera_vertices(const mesh::TriMesh& mesh, const View& view) {
  const int nv = mesh.num_vertices();
  CameraVertices cv;
  cv.cam.resize(nv);
  cv.outcode.assign(nv, 0);
  cv.planes = view.planes();
  for (int i = 0; i < nv; ++i) {
    if (!mesh.V.row(i).allFinite()) continue;  // unused (check_mesh checked the used ones)
    cv.cam[i] = view.to_camera(mesh.V.row(i).transpose());
    for (int p = 0; p < 5; ++p)
      if (cv.planes[p].head<3>().dot(cv.cam[i]) + cv.planes[p][3] < 0) cv.outcode[i] |= uint8_t(1u << p);
  }
  return cv;
}

const std::array<Eigen::Vector3d, 3> kUnitBary = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                                  Eigen::Vector3d(0, 0, 1)};

// Face f, inside every clip plane, projected as it is.
void add_unclipped_face(const mesh::TriMesh& mesh, const View& view, const CameraVertices& cv, int f,
                        std::vector<ScreenTriangle>& tris) {
  ScreenTriangle t;
  std::array<Eigen::Vector2d, 3> s;
  std::array<float, 3> w;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& q = cv.cam[mesh.F(f, k)];
    s[k] = view.project(q);
    w[k] = static_cast<float>(1.0 / q.z());
  }
  if (make_screen_triangle(f, s, w, kUnitBary, view.W, view.H, t)) tris.push_back(t);
}

// Face f clipped against the planes, then projected as a fan of the clipped polygon.
void add_clipped_face(const mesh::TriMesh& mesh, const View& view, const CameraVertices& cv, int f,
                      std::vector<ClipVertex>& poly, std::vector<ClipVertex>& scratch,
                      std::vector<ScreenTriangle>& tris) {
  const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
  ScreenTriangle t;
  poly = {{cv.cam[a], kUnitBary[0]}, {cv.cam[b], kUnitBary[1]}, {cv.cam[c], kUnitBary[2]}};
  for (int p = 0; p < 5 && poly.size() >= 3; ++p) clip_polygon(poly, cv.planes[p], scratch);
  for (size_t k = 1; k + 1 < poly.size(); ++k) {  // fan of the clipped polygon
    const ClipVertex* fan[3] = {&poly[0], &poly[k], &poly[k + 1]};
    std::array<Eigen::Vector2d, 3> s;
    std::array<float, 3> w;
    std::array<Eigen::Vector3d, 3> bary;
    for (int j = 0; j < 3; ++j) {
      s[j] = view.project(fan[j]->p);
      w[j] = static_cast<float>(1.0 / fan[j]->p.z());
      bary[j] = fan[j]->bary;
    }
    if (make_screen_triangle(f, s, w, bary, view.W, view.H, t)) tris.push_back(t);
  }
}

// The faces on screen: culled, clipped and projected.
std::vector<ScreenTriangle> screen_triangles(const mesh::TriMesh& mesh, const Frame& fr, bool two_sided) {
  const View& view = fr.view;
  const CameraVertices cv = camera_vertices(mesh, view);
  std::vector<ScreenTriangle> tris;
  tris.reserve(mesh.num_faces());
  std::vector<ClipVertex> poly, scratch;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    if (cv.outcode[a] & cv.outcode[b] & cv.outcode[c]) continue;  // all outside one plane
    if (!two_sided) {
      const Eigen::Vector3d n = fr.face_normal.row(f).transpose();
      if (n.dot(view.eye - mesh.V.row(a).transpose()) < 0.0) continue;  // turned away
    }
    if ((cv.outcode[a] | cv.outcode[b] | cv.outcode[c]) == 0) add_unclipped_face(mesh, view, cv, f, tris);
    else add_clipped_face(mesh, view, cv, f, poly, scratch, tris);
  }
  return tris;
}

// Depth-tests the triangles into the frame's depth, face and barycentric buffers, in bands of rows.
void rasterize_triangles(const std::vector<ScreenTriangle>& tris, Frame& fr) {
  const int W = fr.view.W, H = fr.view.H;
  const size_t samples = static_cast<size_t>(W) * H;
  fr.depth.assign(samples, std::numeric_limits<float>::infinity());
  fr.face.assign(samples, -1);
  fr.bary.assign(samples, Eigen::Vector2f::Zero());
  const std::vector<std::vector<int>> bins = bin_rows(tris, H);
  parallel_items(static_cast<int>(bins.size()), fr.threads, [&](int band) {
    const int row0 = band * kBandRows, row1 = std::min(H, row0 + kBandRows) - 1;
    for (int i : bins[band]) {
      const ScreenTriangle& t = tris[i];
      raster_rows(t, row0, row1, [&](int x, int y, const Eigen::Vector3d& l) {
        // Perspective-correct: 1/depth and bary/depth are affine in screen space.
        const double w0 = l[0] * t.inv_depth[0], w1 = l[1] * t.inv_depth[1],
                     w2 = l[2] * t.inv_depth[2];
        const double inv_z = w0 + w1 + w2;
        const float z = static_cast<float>(1.0 / inv_z);
        const size_t idx = static_cast<size_t>(y) * W + x;
        if (!(z < fr.depth[idx])) return;  // strict: the earlier face keeps ties
        fr.depth[idx] = z;
        fr.face[idx] = t.face;
        const Eigen::Vector3f b =
            (t.bary.col(0) * float(w0) + t.bary.col(1) * float(w1) + t.bary.col(2) * float(w2)) /
            float(inv_z);
        fr.bary[idx] = Eigen::Vector2f(b[1], b[2]);
      });
    }
  });
}

Frame rasterize_model(const mesh::TriMesh& mesh, const RenderOptions& o) {
  Frame fr;
  fr.view = make_view(mesh, o);
  fr.threads = thread_count(o.threads);
  fr.face_normal = face_normals(mesh);
  rasterize_triangles(screen_triangles(mesh, fr, o.two_sided), fr);
  return fr;
}

// Per-vertex normals: mesh.N when it is #V x 3; else area-weighted face normals summed over
// all vertices at the same position, so vertices split at seams (cut meshes, glTF UV seams)
// share one normal and the cuts do not show in the shading.
std::vector<Eigen::Vector3d> vertex_normals(const mesh::TriMesh& mesh) {
  const int nv = mesh.num_vertices();
  std::vector<Eigen::Vector3d> N(nv, Eigen::Vector3d::Zero());
  if (mesh.N.rows() == nv && mesh.N.cols() == 3 && mesh.N.allFinite()) {
    for (int i = 0; i < nv; ++i) N[i] = mesh.N.row(i).transpose().normalized();
    return N;
  }
  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) { return std::array<double, 3>{mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)}; };
  std::sort(order.begin(), order.end(), [&](int i, int j) { return key(i) < key(j); });
  std::vector<int> group(nv);
  for (int k = 0, g = -1; k < nv; ++k) {
    if (k == 0 || key(order[k]) != key(order[k - 1])) ++g;
    group[order[k]] = g;
  }
  std::vector<Eigen::Vector3d> sum(nv, Eigen::Vector3d::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d n = face_cross(mesh, f);  // 2 * area * unit normal
    for (int k = 0; k < 3; ++k) sum[group[mesh.F(f, k)]] += n;
  }
  for (int i = 0; i < nv; ++i) {
    const double len = sum[group[i]].norm();
    N[i] = len > 0.0 ? Eigen::Vector3d(sum[group[i]] / len) : Eigen::Vector3d::Zero();
  }
  return N;
}

// Colour of one sample: albedo(face, barycentrics) times headlight Lambert + ambient.
template <class Albedo>
std::vector<Eigen::Vector3f> shade(const mesh::TriMesh& mesh, const RenderOptions& o,
                                   const Frame& fr, Albedo&& albedo) {
  const std::vector<Eigen::Vector3d> vn =
      o.shading == Shading::kSmooth ? vertex_normals(mesh) : std::vector<Eigen::Vector3d>{};
  const int W = fr.view.W, H = fr.view.H;
  std::vector<Eigen::Vector3f> out(static_cast<size_t>(W) * H, o.background);
  parallel_items(H, fr.threads, [&](int y) {
    for (int x = 0; x < W; ++x) {
      const size_t idx = static_cast<size_t>(y) * W + x;
      const int f = fr.face[idx];
      if (f < 0) continue;
      const Eigen::Vector3d b(1.0 - fr.bary[idx].x() - fr.bary[idx].y(), fr.bary[idx].x(),
                              fr.bary[idx].y());
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) p += b[k] * mesh.V.row(mesh.F(f, k)).transpose();
      const Eigen::Vector3d to_eye = fr.view.eye - p;
      const double dist = to_eye.norm();
      const Eigen::Vector3d l = dist > 0.0 ? Eigen::Vector3d(to_eye / dist) : -fr.view.forward;
      const Eigen::Vector3d nf = fr.face_normal.row(f).transpose();
      Eigen::Vector3d n = nf;
      if (!vn.empty()) {
        n = b[0] * vn[mesh.F(f, 0)] + b[1] * vn[mesh.F(f, 1)] + b[2] * vn[mesh.F(f, 2)];
        const double len = n.norm();
        n = len > 0.0 ? Eigen::Vector3d(n / len) : nf;
      }
      if (nf.dot(l) < 0.0) n = -n;  // a back face seen: lit as its visible side
      if (n.isZero()) n = l;        // degenerate face
      const float lambert = static_cast<float>(std::max(0.0, n.dot(l)));
      out[idx] = albedo(f, b) * (o.ambient + o.diffuse * lambert);
    }
  });
  return out;
}

// ---- lines (seams) ------------------------------------------------------------------------

// Draws segment_endpoints (#S x 6 world) into colour with the depth test described in
// RenderOptions::seam_depth_bias.
void draw_lines(const Eigen::MatrixXd& seg, const Frame& fr, double bias, float width_px, int ss,
                const Eigen::Vector3f& one_color, const Eigen::MatrixXf* segment_colors,
                std::vector<Eigen::Vector3f>& out) {
  const View& view = fr.view;
  const int W = view.W, H = view.H;
  const double hw = 0.5 * width_px * ss;  // half width in samples
  const std::array<Eigen::Vector4d, 5> planes = view.planes();
  for (int s = 0; s < seg.rows(); ++s) {
    const Eigen::Vector3f color = segment_colors ? Eigen::Vector3f(segment_colors->row(s).transpose()) : one_color;
    Eigen::Vector3d a = view.to_camera(seg.row(s).head<3>().transpose());
    Eigen::Vector3d b = view.to_camera(seg.row(s).tail<3>().transpose());
    bool visible = true;
    for (const Eigen::Vector4d& pl : planes) {  // clip the segment to the near plane and guard band
      const double da = pl.head<3>().dot(a) + pl[3], db = pl.head<3>().dot(b) + pl[3];
      if (da < 0 && db < 0) {
        visible = false;
        break;
      }
      if (da < 0) a = a + da / (da - db) * (b - a);
      else if (db < 0) b = b + db / (db - da) * (a - b);
    }
    if (!visible) continue;
    const Eigen::Vector2d sa = view.project(a), sb = view.project(b);
    const double ia = 1.0 / a.z(), ib = 1.0 / b.z();
    const Eigen::Vector2d d = sb - sa;
    const double len2 = d.squaredNorm();
    const int x0 = floor_clamped(std::min(sa.x(), sb.x()) - hw, 0, W - 1);
    const int x1 = floor_clamped(std::max(sa.x(), sb.x()) + hw, 0, W - 1);
    const int y0 = floor_clamped(std::min(sa.y(), sb.y()) - hw, 0, H - 1);
    const int y1 = floor_clamped(std::max(sa.y(), sb.y()) + hw, 0, H - 1);
    if (std::max(sa.x(), sb.x()) + hw < 0 || std::max(sa.y(), sb.y()) + hw < 0 ||
        std::min(sa.x(), sb.x()) - hw > W || std::min(sa.y(), sb.y()) - hw > H) {
      continue;
    }
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);
        const double t = len2 > 0.0 ? std::clamp((p - sa).dot(d) / len2, 0.0, 1.0) : 0.0;
        const Eigen::Vector2d c = sa + t * d;
        if ((p - c).squaredNorm() > hw * hw) continue;
        // Depth of the line at its centre point vs the farthest surface sample around that
        // point: lines on the surface pass, lines behind another part of the surface fail.
        const double z_line = 1.0 / ((1.0 - t) * ia + t * ib);
        const int cx = floor_clamped(c.x(), 0, W - 1);
        const int cy = floor_clamped(c.y(), 0, H - 1);
        float z_surface = 0.0f;
        for (int j = std::max(0, cy - 1); j <= std::min(H - 1, cy + 1); ++j)
          for (int i = std::max(0, cx - 1); i <= std::min(W - 1, cx + 1); ++i)
            z_surface = std::max(z_surface, fr.depth[static_cast<size_t>(j) * W + i]);
        if (z_line <= z_surface + bias) out[static_cast<size_t>(y) * W + x] = color;
      }
  }
}

Eigen::Vector3f base_albedo(const RenderOptions& o, const Eigen::MatrixXf* face_colors, int f) {
  return face_colors ? Eigen::Vector3f(face_colors->row(f).transpose()) : o.base_color;
}

void check_face_colors(const char* fn, const mesh::TriMesh& mesh, const Eigen::MatrixXf* fc) {
  if (fc && (fc->rows() != mesh.num_faces() || fc->cols() != 3)) {
    throw mesh::InvalidInput(std::string(fn) + ": face_colors is " + std::to_string(fc->rows()) +
                              "x" + std::to_string(fc->cols()) + ", expected " +
                              std::to_string(mesh.num_faces()) + "x3");
  }
}

io::Image render_lines_impl(const mesh::TriMesh& mesh, const Eigen::MatrixXd& endpoints,
                                 const RenderOptions& o, float width, const Eigen::Vector3f& color,
                                 const Eigen::MatrixXf* face_colors, const Eigen::MatrixXf* segment_colors,
                                 const char* fn) {
  check_options(fn, o);
  check_mesh(fn, mesh);
  check_face_colors(fn, mesh, face_colors);
  if (segment_colors && (segment_colors->rows() != endpoints.rows() || segment_colors->cols() != 3))
    throw mesh::InvalidInput(std::string(fn) + ": segment_colors is " + std::to_string(segment_colors->rows()) + "x" +
                             std::to_string(segment_colors->cols()) + ", expected " +
                             std::to_string(endpoints.rows()) + "x3");
  if (!(width >= 0.0f) || !std::isfinite(width)) {
    throw mesh::InvalidInput(std::string(fn) + ": line_width_px " + str(width) + " is not >= 0");
  }
  const Frame fr = rasterize_model(mesh, o);
  std::vector<Eigen::Vector3f> samples = shade(
      mesh, o, fr, [&](int f, const Eigen::Vector3d&) { return base_albedo(o, face_colors, f); });
  const double bias = o.seam_depth_bias * mesh::bounding_box_diagonal(mesh);
  draw_lines(endpoints, fr, bias, width, o.supersample, color, segment_colors, samples);
  return downsample(samples, o.width, o.height, o.supersample, fr.threads);
}

}  // namespace

Camera frame_model(const mesh::TriMesh& mesh, double azimuth_degrees, double elevation_degrees,
                   double fov_degrees) {
  check_mesh("frame_model", mesh);
  if (mesh.num_faces() == 0) throw mesh::InvalidInput("frame_model: mesh has no faces");
  if (!(fov_degrees > 0.0 && fov_degrees < 180.0)) {
    throw mesh::InvalidInput("frame_model: fov_degrees " + str(fov_degrees) + " outside (0, 180)");
  }
  if (!std::isfinite(azimuth_degrees) || !std::isfinite(elevation_degrees)) {
    throw mesh::InvalidInput("frame_model: azimuth/elevation not finite");
  }
  Eigen::Vector3d lo, hi;
  mesh::bounding_box(mesh, lo, hi);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  double radius = 0.0;  // the bounding sphere around the box centre: farthest used vertex
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      radius = std::max(radius, (mesh.V.row(mesh.F(f, k)).transpose() - centre).norm());
  if (!(radius > 0.0)) throw mesh::InvalidInput("frame_model: bounding box has zero size");
  radius *= kFrameMargin;
  const double az = azimuth_degrees * mesh::kPi / 180.0, el = elevation_degrees * mesh::kPi / 180.0;
  const Eigen::Vector3d dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  Camera cam;
  cam.fov_degrees = fov_degrees;
  cam.target = centre;
  cam.eye = cam.target + radius / std::sin(0.5 * fov_degrees * mesh::kPi / 180.0) * dir;
  // Image up: world +Y, except looking straight down/up, where the azimuth decides.
  cam.up = std::abs(std::cos(el)) > 1e-6
               ? Eigen::Vector3d(0, 1, 0)
               : Eigen::Vector3d(-std::sin(az), 0, -std::cos(az)) * (el > 0 ? 1.0 : -1.0);
  return cam;
}

io::Image render_shaded(const mesh::TriMesh& mesh, const RenderOptions& options,
                             const Eigen::MatrixXf* face_colors) {
  check_options("render_shaded", options);
  check_mesh("render_shaded", mesh);
  check_face_colors("render_shaded", mesh, face_colors);
  const Frame fr = rasterize_model(mesh, options);
  const std::vector<Eigen::Vector3f> samples = shade(mesh, options, fr, [&](int f, const Eigen::Vector3d&) {
    return base_albedo(options, face_colors, f);
  });
  return downsample(samples, options.width, options.height, options.supersample, fr.threads);
}

io::Image render_with_seams(const mesh::TriMesh& mesh, const Eigen::MatrixXi& seam_segments,
                                 const RenderOptions& options, float line_width_px,
                                 Eigen::Vector3f color, const Eigen::MatrixXf* face_colors,
                                 const Eigen::MatrixXf* segment_colors) {
  if (seam_segments.rows() > 0 && seam_segments.cols() != 2) {
    throw mesh::InvalidInput("render_with_seams: seam_segments has " +
                              std::to_string(seam_segments.cols()) + " columns, expected 2");
  }
  Eigen::MatrixXd endpoints(seam_segments.rows(), 6);
  for (int s = 0; s < seam_segments.rows(); ++s)
    for (int k = 0; k < 2; ++k) {
      const int v = seam_segments(s, k);
      if (v < 0 || v >= mesh.num_vertices() || mesh.V.cols() != 3) {
        throw mesh::InvalidInput("render_with_seams: seam segment " + std::to_string(s) +
                                  " vertex " + std::to_string(v) + " out of range 0.." +
                                  std::to_string(mesh.num_vertices() - 1));
      }
      endpoints.block<1, 3>(s, 3 * k) = mesh.V.row(v);
    }
  if (!endpoints.allFinite()) {
    throw mesh::InvalidInput("render_with_seams: a seam segment has a non-finite vertex");
  }
  return render_lines_impl(mesh, endpoints, options, line_width_px, color, face_colors, segment_colors,
                           "render_with_seams");
}

io::Image render_with_segments(const mesh::TriMesh& mesh,
                                    const Eigen::MatrixXd& segment_endpoints,
                                    const RenderOptions& options, float line_width_px,
                                    Eigen::Vector3f color, const Eigen::MatrixXf* face_colors) {
  if (segment_endpoints.rows() > 0 && segment_endpoints.cols() != 6) {
    throw mesh::InvalidInput("render_with_segments: segment_endpoints has " +
                              std::to_string(segment_endpoints.cols()) + " columns, expected 6");
  }
  if (!segment_endpoints.allFinite()) {
    throw mesh::InvalidInput("render_with_segments: segment_endpoints has non-finite values");
  }
  return render_lines_impl(mesh, segment_endpoints, options, line_width_px, color, face_colors, nullptr,
                           "render_with_segments");
}

io::Image render_textured(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                               const io::Image& texture, const RenderOptions& options) {
  check_options("render_textured", options);
  check_mesh("render_textured", mesh);
  if (UV.rows() != mesh.num_vertices() || UV.cols() != 2) {
    throw mesh::InvalidInput("render_textured: UV is " + std::to_string(UV.rows()) + "x" +
                              std::to_string(UV.cols()) + ", expected " +
                              std::to_string(mesh.num_vertices()) + "x2");
  }
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (!UV.row(mesh.F(f, k)).allFinite()) {
        throw mesh::InvalidInput("render_textured: UV of vertex " + std::to_string(mesh.F(f, k)) +
                                  " (face " + std::to_string(f) + ") is not finite");
      }
  if (texture.empty() || texture.channels < 1 || texture.channels > 4 ||
      texture.pixels.size() != static_cast<size_t>(texture.width) * texture.height * texture.channels) {
    throw mesh::InvalidInput("render_textured: texture is empty or malformed (" +
                              std::to_string(texture.width) + "x" + std::to_string(texture.height) +
                              "x" + std::to_string(texture.channels) + ")");
  }
  const Frame fr = rasterize_model(mesh, options);
  const std::vector<Eigen::Vector3f> samples = shade(mesh, options, fr, [&](int f, const Eigen::Vector3d& b) {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) uv += b[k] * UV.row(mesh.F(f, k)).transpose();
    const Eigen::VectorXf s = bake::sample_bilinear(texture, uv, io::WrapMode::kRepeat,
                                                       io::WrapMode::kRepeat);
    if (texture.channels <= 2) return Eigen::Vector3f::Constant(srgb_decode(s[0])).eval();
    return Eigen::Vector3f(srgb_decode(s[0]), srgb_decode(s[1]), srgb_decode(s[2]));
  });
  return downsample(samples, options.width, options.height, options.supersample, fr.threads);
}

}  // namespace report
