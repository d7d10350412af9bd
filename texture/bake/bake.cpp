#include "texture/bake/bake.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "texture/bake/mip_pyramid.h"

namespace bake {
namespace {

void check_raster(const char* fn, const mesh::TriMesh& mesh, const RasterResult& raster) {
  const size_t n = static_cast<size_t>(raster.width) * raster.height;
  if (raster.width <= 0 || raster.height <= 0 || static_cast<size_t>(raster.face.size()) != n) {
    throw mesh::InvalidInput(std::string(fn) + ": raster of " + std::to_string(raster.width) +
                              "x" + std::to_string(raster.height) + " has inconsistent arrays");
  }
  // In blocks side by side: every job of every slot checks the whole raster.
  const int max_face = tbb::parallel_reduce(
      tbb::blocked_range<Eigen::Index>(0, raster.face.size(), Eigen::Index{1} << 16), -1,
      [&](const tbb::blocked_range<Eigen::Index>& r, int m) {
        return std::max(m, raster.face.segment(r.begin(), r.size()).maxCoeff());
      },
      [](int a, int b) { return std::max(a, b); });
  if (max_face >= mesh.num_faces() || max_face >= static_cast<int>(raster.triangles.size())) {
    throw mesh::InvalidInput(std::string(fn) + ": raster refers to face " +
                              std::to_string(max_face) + " but the mesh has " +
                              std::to_string(mesh.num_faces()) + " faces");
  }
}

// Calls fn(x, y, idx, f, b) for every covered texel, rows in parallel.
template <class Fn>
void for_each_texel(const RasterResult& raster, Fn&& fn) {
  tbb::parallel_for(0, raster.height, [&](int y) {
    for (int x = 0; x < raster.width; ++x) {
      const size_t idx = static_cast<size_t>(y) * raster.width + x;
      const int f = raster.face[idx];
      if (f < 0) continue;
      const Eigen::Vector3d b = raster.bary(idx).cast<double>();
      fn(x, y, idx, f, b);
    }
  });
}

Eigen::Vector3d surface_point(const mesh::TriMesh& mesh, int f, const Eigen::Vector3d& b) {
  return b[0] * mesh.V.row(mesh.F(f, 0)).transpose() + b[1] * mesh.V.row(mesh.F(f, 1)).transpose() +
         b[2] * mesh.V.row(mesh.F(f, 2)).transpose();
}

// static_cast<long long>(std::floor(v)) for finite v in range, inline: a call to floor per
// texel coordinate stalls the bake's loop.
long long floor_to_int(double v) {
  const long long i = static_cast<long long>(v);
  return i - (static_cast<double>(i) > v);
}

float srgb_encode(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  return static_cast<float>(c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

// Blue (1) -> cyan -> green -> yellow -> red (t = 1), piecewise linear.
Eigen::Vector3f heat_color(double t) {
  static const float stops[5][3] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(std::floor(t)));
  const float a = static_cast<float>(t - i);
  Eigen::Vector3f c;
  for (int k = 0; k < 3; ++k) c[k] = (1 - a) * stops[i][k] + a * stops[i + 1][k];
  return c;
}

Eigen::Vector3d face_normal(const mesh::TriMesh& mesh, int f) {
  const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
  const Eigen::Vector3d e1 = mesh.V.row(mesh.F(f, 1)).transpose() - p0;
  const Eigen::Vector3d e2 = mesh.V.row(mesh.F(f, 2)).transpose() - p0;
  const Eigen::Vector3d n = e1.cross(e2);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(0, 0, 1);
}

}  // namespace

int wrap_index(int i, int n, WrapMode mode) {
  switch (mode) {
    case WrapMode::kRepeat: {
      const int m = i % n;
      return m < 0 ? m + n : m;
    }
    case WrapMode::kClampToEdge:
      return std::clamp(i, 0, n - 1);
    case WrapMode::kMirroredRepeat: {
      int m = i % (2 * n);
      if (m < 0) m += 2 * n;
      return m < n ? m : 2 * n - 1 - m;
    }
  }
  return 0;
}

Image bake_checker(const mesh::TriMesh& mesh, const RasterResult& raster,
                   const CheckerOptions& options) {
  check_raster("bake_checker", mesh, raster);
  const double diag = mesh::bounding_box_diagonal(mesh);
  if (!(options.cell_size > 0.0) || !(diag > 0.0)) {
    throw mesh::InvalidInput("bake_checker: cell_size = " + std::to_string(options.cell_size) +
                              ", bounding box diagonal = " + std::to_string(diag) +
                              "; both must be > 0");
  }
  if (options.space == CheckerSpace::kTexture && !(options.texel_density > 0.0)) {
    throw mesh::InvalidInput("bake_checker: kTexture needs texel_density > 0, got " +
                              std::to_string(options.texel_density));
  }
  Eigen::Vector3d origin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) origin = origin.cwiseMin(mesh.V.row(mesh.F(f, k)).transpose());
  }
  const double cell = options.cell_size * diag;
  const double square = cell * options.texel_density;  // texels, kTexture
  io::Image image(raster.width, raster.height, 3);
  float* pixels = image.pixels.data();
  for_each_texel(raster, [&](int x, int y, size_t idx, int f, const Eigen::Vector3d& b) {
    long long parity = 0;
    if (options.space == CheckerSpace::kSurface) {
      const Eigen::Vector3d d = (surface_point(mesh, f, b) - origin) / cell;
      parity = floor_to_int(d.x()) + floor_to_int(d.y()) + floor_to_int(d.z());
    } else {
      parity = floor_to_int((x + 0.5) / square) + floor_to_int((y + 0.5) / square);
    }
    const Eigen::Vector3f& c = (parity & 1) ? options.color_odd : options.color_even;
    for (int k = 0; k < 3; ++k) pixels[idx * 3 + k] = c[k];
  });
  return image;
}

io::Image bake_vertex_colors(const mesh::TriMesh& mesh, const RasterResult& raster,
                         const VertexColorOptions& options) {
  check_raster("bake_vertex_colors", mesh, raster);
  if (mesh.C.rows() != mesh.num_vertices() || (mesh.C.cols() != 4 && mesh.C.cols() != 3)) {
    throw mesh::InvalidInput("bake_vertex_colors: mesh.C is " + std::to_string(mesh.C.rows()) +
                              "x" + std::to_string(mesh.C.cols()) + ", expected " +
                              std::to_string(mesh.num_vertices()) + "x4");
  }
  const bool has_alpha = mesh.C.cols() == 4;
  io::Image image(raster.width, raster.height, 4);
  for_each_texel(raster, [&](int, int, size_t idx, int f, const Eigen::Vector3d& b) {
    for (int k = 0; k < 4; ++k) {
      double v = 1.0;
      if (k < 3 || has_alpha) {
        v = b[0] * mesh.C(mesh.F(f, 0), k) + b[1] * mesh.C(mesh.F(f, 1), k) +
            b[2] * mesh.C(mesh.F(f, 2), k);
      }
      image.pixels[idx * 4 + k] = (k < 3 && options.srgb)
                                      ? srgb_encode(v)
                                      : static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
  });
  return image;
}

HeatmapResult bake_stretch_heatmap(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                                   const RasterResult& raster, const HeatmapOptions& options) {
  check_raster("bake_stretch_heatmap", mesh, raster);
  if (UV.rows() != mesh.num_vertices() || UV.cols() != 2) {
    throw mesh::InvalidInput("bake_stretch_heatmap: UV is " + std::to_string(UV.rows()) + "x" +
                              std::to_string(UV.cols()) + ", expected " +
                              std::to_string(mesh.num_vertices()) + "x2");
  }
  if (!(options.max_stretch > 1.0)) {
    throw mesh::InvalidInput("bake_stretch_heatmap: max_stretch = " +
                              std::to_string(options.max_stretch) + ", expected > 1");
  }
  const int nf = mesh.num_faces();
  // Global normalization as uveval: k^2 = sum A3 / sum |A_uv| over non-degenerate faces.
  double a3_sum = 0.0, auv_sum = 0.0;
  std::vector<bool> degenerate(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
    degenerate[f] = mesh::is_degenerate_triangle(p0, p1, p2);
    if (degenerate[f]) continue;
    a3_sum += mesh::triangle_area(p0, p1, p2);
    auv_sum += std::abs(mesh::signed_area_2d(UV.row(mesh.F(f, 0)).transpose(),
                                              UV.row(mesh.F(f, 1)).transpose(),
                                              UV.row(mesh.F(f, 2)).transpose()));
  }
  const double k = auv_sum > 0.0 ? std::sqrt(a3_sum / auv_sum) : 1.0;
  HeatmapResult result;
  result.face_stretch = Eigen::VectorXd::Constant(nf, std::numeric_limits<double>::infinity());
  for (int f = 0; f < nf; ++f) {
    if (degenerate[f]) continue;
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
    const Eigen::Vector3d ex = (p1 - p0).normalized();
    const double l = (p1 - p0).norm(), bx = (p2 - p0).dot(ex);
    const double c = 2.0 * mesh::triangle_area(p0, p1, p2) / l;
    Eigen::Matrix2d Q, P;
    Q.col(0) = UV.row(mesh.F(f, 1)).transpose() - UV.row(mesh.F(f, 0)).transpose();
    Q.col(1) = UV.row(mesh.F(f, 2)).transpose() - UV.row(mesh.F(f, 0)).transpose();
    P << l, bx, 0.0, c;
    const Eigen::Matrix2d J = k * Q * P.inverse();
    const double E = (J(0, 0) + J(1, 1)) / 2, Fv = (J(0, 0) - J(1, 1)) / 2;
    const double G = (J(1, 0) + J(0, 1)) / 2, Hv = (J(1, 0) - J(0, 1)) / 2;
    const double s1 = std::hypot(E, Hv) + std::hypot(Fv, G);
    const double s2 = s1 > 0.0 ? std::abs(J.determinant()) / s1 : 0.0;
    if (s1 * s2 <= 1e-10 || !std::isfinite(s1 * s2)) continue;  // zero-area UV face: +inf
    result.face_stretch[f] = std::sqrt((1.0 / (s2 * s2) + 1.0 / (s1 * s1)) / 2.0);
  }
  result.image = io::Image(raster.width, raster.height, 3);
  const double log_max = std::log(options.max_stretch);
  for_each_texel(raster, [&](int, int, size_t idx, int f, const Eigen::Vector3d&) {
    const double st = result.face_stretch[f];
    const Eigen::Vector3f c = heat_color(std::isfinite(st) ? std::log(std::max(st, 1.0)) / log_max : 1.0);
    for (int j = 0; j < 3; ++j) result.image.pixels[idx * 3 + j] = c[j];
  });
  return result;
}

namespace {

// A texture transform with the cosine and sine of its rotation worked out once, for the
// lookups of every texel.
struct PreparedTransform {
  explicit PreparedTransform(const TextureTransform& t) : t(t), cr(std::cos(t.rotation)), sr(std::sin(t.rotation)) {}
  Eigen::Vector2d operator()(const Eigen::Vector2d& uv) const {
    const double su = t.scale.x() * uv.x(), sv = t.scale.y() * uv.y();
    return Eigen::Vector2d(cr * su + sr * sv + t.offset.x(), -sr * su + cr * sv + t.offset.y());
  }
  TextureTransform t;
  double cr, sr;
};

// Texels i and i + 1 of a row or column of n under `mode`; inside the image every mode leaves
// them as they are, which spares most lookups wrap_index's divisions.
void texel_pair(int i, int n, io::WrapMode mode, int out[2]) {
  if (i >= 0 && i + 1 < n) {
    out[0] = i;
    out[1] = i + 1;
  } else {
    out[0] = wrap_index(i, n, mode);
    out[1] = wrap_index(i + 1, n, mode);
  }
}

}  // namespace

void sample_bilinear_into(const io::Image& image, const Eigen::Vector2d& uv, io::WrapMode wrap_u, io::WrapMode wrap_v,
                          float* out) {
  std::fill_n(out, image.channels, 0.0f);
  if (image.width <= 0 || image.height <= 0 || !uv.allFinite()) return;
  const double x = uv.x() * image.width - 0.5, y = uv.y() * image.height - 0.5;
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  const double ax = x - fx0, ay = y - fy0;
  // Keep the lookups in int range for any finite uv (repeat modes are periodic anyway).
  const double big = 1e9;
  const int x0 = static_cast<int>(std::clamp(fx0, -big, big)), y0 = static_cast<int>(std::clamp(fy0, -big, big));
  int xs[2], ys[2];
  texel_pair(x0, image.width, wrap_u, xs);
  texel_pair(y0, image.height, wrap_v, ys);
  const double wx[2] = {1.0 - ax, ax}, wy[2] = {1.0 - ay, ay};
  for (int c = 0; c < image.channels; ++c) {
    double v = 0.0;
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) v += wx[i] * wy[j] * image.at(xs[i], ys[j], c);
    }
    out[c] = static_cast<float>(v);
  }
}

Eigen::Vector2d apply_texture_transform(const io::TextureTransform& t, const Eigen::Vector2d& uv) {
  return PreparedTransform(t)(uv);
}

Eigen::VectorXf sample_bilinear(const io::Image& image, const Eigen::Vector2d& uv, io::WrapMode wrap_u,
                                io::WrapMode wrap_v) {
  Eigen::VectorXf out(image.channels);
  sample_bilinear_into(image, uv, wrap_u, wrap_v, out.data());
  return out;
}

TriangleTangents triangle_tangents(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& p2, const Eigen::Vector2d& uv0,
                                   const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2) {
  TriangleTangents t{p1 - p0, p2 - p0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const Eigen::Vector2d d1 = uv1 - uv0, d2 = uv2 - uv0;
  const double det = d1.x() * d2.y() - d2.x() * d1.y();
  const double scale = std::max(d1.squaredNorm(), d2.squaredNorm());
  // Relative threshold: the UV triangle's area against its squared size (shape, not scale).
  if (std::abs(det) > 1e-12 * scale && scale > 0.0) {
    t.T = (t.e1 * d2.y() - t.e2 * d1.y()) / det;  // dP/du
    t.B = (t.e2 * d1.x() - t.e1 * d2.x()) / det;  // dP/dv
  }
  return t;
}

Eigen::Matrix3d tangent_frame(const TriangleTangents& t, const Eigen::Vector3d& normal) {
  Eigen::Vector3d N = normal;
  if (!(N.norm() > 0.0)) N = t.e1.cross(t.e2);
  N = N.norm() > 0.0 ? Eigen::Vector3d(N.normalized()) : Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d T = t.T;
  T -= T.dot(N) * N;
  if (!(T.norm() > 1e-300)) {
    T = t.e1 - t.e1.dot(N) * N;
    if (!(T.norm() > 0.0)) T = N.unitOrthogonal();
  }
  T.normalize();
  const Eigen::Vector3d NxT = N.cross(T);
  const double w = NxT.dot(-t.B) < 0.0 ? -1.0 : 1.0;
  Eigen::Matrix3d frame;
  frame.col(0) = T;
  frame.col(1) = w * NxT;
  frame.col(2) = N;
  return frame;
}

Eigen::Matrix3d uv_tangent_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                 const Eigen::Vector3d& p2, const Eigen::Vector2d& uv0,
                                 const Eigen::Vector2d& uv1, const Eigen::Vector2d& uv2,
                                 const Eigen::Vector3d& normal) {
  return tangent_frame(triangle_tangents(p0, p1, p2, uv0, uv1, uv2), normal);
}

Eigen::Vector3d retarget_tangent_normal(const Eigen::Vector3d& n_old,
                                        const Eigen::Matrix3d& frame_old,
                                        const Eigen::Matrix3d& frame_new) {
  const Eigen::Vector3d object = frame_old * n_old;
  const Eigen::Vector3d n = frame_new.transpose() * object;
  const double len = n.norm();
  return (len > 0.0 && std::isfinite(len)) ? Eigen::Vector3d(n / len) : Eigen::Vector3d(0, 0, 1);
}

Eigen::MatrixXd corner_values(const Eigen::MatrixXi& F, const Eigen::MatrixXd& per_vertex) {
  Eigen::MatrixXd out(3 * F.rows(), per_vertex.cols());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= per_vertex.rows()) {
        throw mesh::InvalidInput("corner_values: face " + std::to_string(f) + " vertex " +
                                  std::to_string(F(f, k)) + " out of range");
      }
      out.row(3 * f + k) = per_vertex.row(F(f, k));
    }
  }
  return out;
}

namespace {

void check_image(const Image& old_image) {
  if (old_image.width <= 0 || old_image.height <= 0 || old_image.channels <= 0 ||
      old_image.pixels.size() != static_cast<size_t>(old_image.width) * old_image.height * old_image.channels) {
    throw mesh::InvalidInput("bake_transfer: old_image is empty or inconsistent");
  }
}

void check_transfer(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV, const Eigen::MatrixXd& old_UV,
                    const Image& old_image, const RasterResult& raster, const TransferOptions& options) {
  check_raster("bake_transfer", mesh, raster);
  const int nf = mesh.num_faces();
  if (old_UV.rows() != 3 * nf || old_UV.cols() != 2) {
    throw mesh::InvalidInput("bake_transfer: old_UV is " + std::to_string(old_UV.rows()) + "x" +
                              std::to_string(old_UV.cols()) + ", expected 3F = " +
                              std::to_string(3 * nf) + " x 2");
  }
  if (new_UV.rows() != mesh.num_vertices() || new_UV.cols() != 2) {
    throw mesh::InvalidInput("bake_transfer: new_UV is " + std::to_string(new_UV.rows()) + "x" +
                              std::to_string(new_UV.cols()) + ", expected " +
                              std::to_string(mesh.num_vertices()) + "x2");
  }
  check_image(old_image);
  const int needed = options.values == TransferValues::kTangentNormal      ? 3
                     : options.values == TransferValues::kTangentDirection ? 2
                                                                           : 1;
  if (old_image.channels < needed) {
    throw mesh::InvalidInput("bake_transfer: tangent-space values need " + std::to_string(needed) +
                              " channels, got " + std::to_string(old_image.channels));
  }
  if (options.max_samples < 0)
    throw mesh::InvalidInput("bake_transfer: max_samples = " + std::to_string(options.max_samples) + " < 0");
  if (!options.faces.empty() && static_cast<int>(options.faces.size()) != nf)
    throw mesh::InvalidInput("bake_transfer: faces has " + std::to_string(options.faces.size()) + " flags, expected " +
                              std::to_string(nf));
}

// d(old texel) / d(atlas texel) of face f (the transform applied to the old UVs), or zero for
// a face without UV area in the atlas.
Eigen::Matrix2d old_texel_jacobian(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV,
                                   const Eigen::MatrixXd& old_UV, int f, const Eigen::Vector2d& old_size,
                                   const Eigen::Vector2d& new_size, const PreparedTransform& transform) {
  Eigen::Matrix2d A, B;
  const Eigen::Vector2d n0 = new_UV.row(mesh.F(f, 0)).transpose().cwiseProduct(new_size);
  const Eigen::Vector2d o0 = transform(old_UV.row(3 * f).transpose()).cwiseProduct(old_size);
  for (int k = 1; k < 3; ++k) {
    A.col(k - 1) = new_UV.row(mesh.F(f, k)).transpose().cwiseProduct(new_size) - n0;
    B.col(k - 1) = transform(old_UV.row(3 * f + k).transpose()).cwiseProduct(old_size) - o0;
  }
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-12)) return Eigen::Matrix2d::Zero();
  return B * A.inverse();
}

// The larger singular value of a 2 x 2 matrix.
double largest_singular_value(const Eigen::Matrix2d& J) {
  const double t = J.squaredNorm(), d = J.determinant();
  return std::sqrt(std::max(0.0, 0.5 * (t + std::sqrt(std::max(0.0, t * t - 4.0 * d * d)))));
}

// How a face's atlas texels cover the old texture: the same for all texels of the face.
struct FaceFootprint {
  Eigen::Matrix2d J;  // d(old texel) / d(atlas texel)
  double s = 0.0;     // its larger singular value: old texels per atlas texel
};

std::vector<FaceFootprint> face_footprints(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV,
                                           const Eigen::MatrixXd& old_UV, const Eigen::Vector2d& old_size,
                                           const Eigen::Vector2d& new_size, const PreparedTransform& transform) {
  std::vector<FaceFootprint> footprints(mesh.num_faces());
  tbb::parallel_for(0, mesh.num_faces(), [&](int f) {
    footprints[f].J = old_texel_jacobian(mesh, new_UV, old_UV, f, old_size, new_size, transform);
    footprints[f].s = largest_singular_value(footprints[f].J);
  });
  return footprints;
}

// The old texture over an atlas texel whose centre maps to uv (transform applied), into
// value[0 .. channels).
void footprint_sample(const std::vector<Image>& levels, const Eigen::Vector2d& uv, const FaceFootprint& footprint,
                      const TransferOptions& options, float* value) {
  const double s = footprint.s;
  if (options.max_samples == 0 || !(s > 1.0) || !std::isfinite(s))
    return sample_bilinear_into(levels[0], uv, options.wrap_u, options.wrap_v, value);
  const int n = std::min(static_cast<int>(std::ceil(s)), options.max_samples);
  const double lod = std::log2(std::max(s / n, 1.0));
  const Eigen::Vector2d old_size(levels[0].width, levels[0].height);
  const int C = levels[0].channels;
  ChannelValues sample_values(C);
  float* sample = sample_values.data();
  std::fill_n(value, C, 0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d offset((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5);
      const Eigen::Vector2d at = uv + (footprint.J * offset).cwiseQuotient(old_size);
      sample_trilinear_into(levels, at, lod, options.wrap_u, options.wrap_v, sample);
      for (int c = 0; c < C; ++c) value[c] += sample[c];
    }
  for (int c = 0; c < C; ++c) value[c] /= static_cast<float>(n * n);
}

// What a face's texels share of their tangent frames (normal and direction maps): the
// triangle's tangents in the old and the new UVs, and its flat normal.
struct FaceFrames {
  TriangleTangents old_uv, new_uv;
  Eigen::Vector3d normal;
};

// Per face of `faces` (every face when empty); the others are left default.
std::vector<FaceFrames> face_frames(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV,
                                    const Eigen::MatrixXd& old_UV, const std::vector<uint8_t>& faces) {
  std::vector<FaceFrames> out(mesh.num_faces());
  tbb::parallel_for(0, mesh.num_faces(), [&](int f) {
    if (!faces.empty() && !faces[f]) return;
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d p1 = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d p2 = mesh.V.row(mesh.F(f, 2)).transpose();
    out[f].old_uv = triangle_tangents(p0, p1, p2, old_UV.row(3 * f).transpose(), old_UV.row(3 * f + 1).transpose(),
                                      old_UV.row(3 * f + 2).transpose());
    out[f].new_uv = triangle_tangents(p0, p1, p2, new_UV.row(mesh.F(f, 0)).transpose(),
                                      new_UV.row(mesh.F(f, 1)).transpose(), new_UV.row(mesh.F(f, 2)).transpose());
    out[f].normal = face_normal(mesh, f);
  });
  return out;
}

// A tangent-space normal or direction sampled in the old frame, re-expressed in the new one.
void retarget_value(float* value, TransferValues values, const Eigen::Matrix3d& frame_old,
                    const Eigen::Matrix3d& frame_new) {
  if (values == TransferValues::kTangentNormal) {
    Eigen::Vector3d n_old(2.0 * value[0] - 1.0, 2.0 * value[1] - 1.0, 2.0 * value[2] - 1.0);
    if (n_old.norm() > 0.0) n_old.normalize(); else n_old = Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d n_new = retarget_tangent_normal(n_old, frame_old, frame_new);
    for (int k = 0; k < 3; ++k) value[k] = static_cast<float>(0.5 * (n_new[k] + 1.0));
  } else if (values == TransferValues::kTangentDirection) {
    const Eigen::Vector3d d_old(2.0 * value[0] - 1.0, 2.0 * value[1] - 1.0, 0.0);
    const Eigen::Vector3d d = frame_new.transpose() * (frame_old * d_old);  // orthonormal frames
    Eigen::Vector2d d_new(d.x(), d.y());  // the normal component drops out: the frames share N
    if (d_new.norm() > 0.0 && std::isfinite(d_new.norm())) d_new *= d_old.norm() / d_new.norm();
    for (int k = 0; k < 2; ++k) value[k] = static_cast<float>(std::clamp(0.5 * (d_new[k] + 1.0), 0.0, 1.0));
  }
}

// The texels of options.faces, written into image (checked before).
void transfer_texels(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV, const Eigen::MatrixXd& old_UV,
                     const std::vector<Image>& levels, const RasterResult& raster, const TransferOptions& options,
                     Image& image) {
  const Image& old_image = levels.front();
  const int C = old_image.channels;
  const bool has_normals = mesh.N.rows() == mesh.num_vertices() && mesh.N.cols() == 3;
  const Eigen::Vector2d old_size(old_image.width, old_image.height), new_size(raster.width, raster.height);
  const PreparedTransform transform(options.transform);
  const std::vector<FaceFootprint> footprints = face_footprints(mesh, new_UV, old_UV, old_size, new_size, transform);
  const std::vector<FaceFrames> frames =
      options.values != TransferValues::kPlain ? face_frames(mesh, new_UV, old_UV, options.faces) : std::vector<FaceFrames>{};
  for_each_texel(raster, [&](int, int, size_t idx, int f, const Eigen::Vector3d& b) {
    if (!options.faces.empty() && !options.faces[f]) return;
    const Eigen::Vector2d uv0 = old_UV.row(3 * f).transpose(), uv1 = old_UV.row(3 * f + 1).transpose(),
                          uv2 = old_UV.row(3 * f + 2).transpose();
    const Eigen::Vector2d uv = transform(b[0] * uv0 + b[1] * uv1 + b[2] * uv2);
    float* value = image.pixels.data() + idx * C;
    footprint_sample(levels, uv, footprints[f], options, value);
    if (options.values != TransferValues::kPlain) {
      const FaceFrames& face = frames[f];
      Eigen::Vector3d N = face.normal;
      if (has_normals) {
        const Eigen::Vector3d n = b[0] * mesh.N.row(mesh.F(f, 0)).transpose() +
                                  b[1] * mesh.N.row(mesh.F(f, 1)).transpose() +
                                  b[2] * mesh.N.row(mesh.F(f, 2)).transpose();
        if (n.norm() > 0.0) N = n.normalized();
      }
      retarget_value(value, options.values, tangent_frame(face.old_uv, N), tangent_frame(face.new_uv, N));
    }
  });
}

}  // namespace

TransferSource transfer_source(Image old_image, const TransferOptions& options) {
  check_image(old_image);
  TransferSource source;
  source.levels.push_back(std::move(old_image));
  if (options.max_samples > 0) add_mip_levels(source.levels, options.wrap_u, options.wrap_v);
  return source;
}

Image bake_transfer(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV,
                    const Eigen::MatrixXd& old_UV, const Image& old_image,
                    const RasterResult& raster, const TransferOptions& options) {
  check_transfer(mesh, new_UV, old_UV, old_image, raster, options);
  const TransferSource source = transfer_source(old_image, options);
  Image image(raster.width, raster.height, old_image.channels);
  transfer_texels(mesh, new_UV, old_UV, source.levels, raster, options, image);
  return image;
}

void bake_transfer_into(const mesh::TriMesh& mesh, const Eigen::MatrixXd& new_UV, const Eigen::MatrixXd& old_UV,
                        const TransferSource& source, const RasterResult& raster, const TransferOptions& options,
                        Image& out) {
  if (source.levels.empty()) throw mesh::InvalidInput("bake_transfer: old_image is empty or inconsistent");
  const Image& old_image = source.levels.front();
  check_transfer(mesh, new_UV, old_UV, old_image, raster, options);
  if (out.width != raster.width || out.height != raster.height || out.channels != old_image.channels)
    throw mesh::InvalidInput("bake_transfer: the output image is " + std::to_string(out.width) + "x" +
                             std::to_string(out.height) + "x" + std::to_string(out.channels) + ", expected " +
                             std::to_string(raster.width) + "x" + std::to_string(raster.height) + "x" +
                             std::to_string(old_image.channels));
  transfer_texels(mesh, new_UV, old_UV, source.levels, raster, options, out);
}

}  // namespace bake
