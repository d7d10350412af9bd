#pragma once
// Pictures of the distortion report (issue 7), like the paper's panels (Sheffer 2002,
// Fig. 4-6): (a) the model shaded with its seams drawn as thick lines, (b) the flat
// parameterization (UV layout) with a checker and its triangle edges, (c) the model textured
// through its UVs, (d) per-face colours (a stretch heat map) on the model.
//
// A small CPU rasterizer: perspective projection, z-buffer, Lambert + ambient shading from a
// headlight (a light at the eye), two-sided lighting, anti-aliasing by supersampling (render at
// supersample x the size, box-filter down). Triangles are clipped against the near plane and a
// guard band, vertices snapped to 1/256 pixel and covered by the top-left fill rule, so
// triangles sharing an edge leave no cracks. Multithreaded over row bands (std::thread); the
// image does not depend on the thread count.
//
// Colours: every colour given in options or as face_colors is linear RGB in [0,1]; shading
// happens in linear light and the returned image is sRGB-encoded RGB (3 channels, values in
// [0,1], top row first), ready for io::write_image (which tags PNGs as sRGB). Textures
// given to render_textured are read as sRGB-encoded (glTF baseColor).
//
// Coordinates: world units of the mesh, +Y is "up" for frame_model (glTF convention).
#include <Eigen/Core>

#include "seams/mesh/mesh.h"
#include "texture/io/image_io.h"

namespace report {

struct Camera {
  Eigen::Vector3d eye{0.0, 0.0, 5.0};     // world position of the eye
  Eigen::Vector3d target{0.0, 0.0, 0.0};  // world point at the image centre
  Eigen::Vector3d up{0.0, 1.0, 0.0};      // world direction shown upwards (need not be exactly
                                          // orthogonal to the view direction, not parallel)
  double fov_degrees = 35.0;              // full field of view across the smaller image side
};

// Frames the model: looks at the bounding-box centre (of the vertices used by faces) along
// +Y-up spherical angles (azimuth around +Y from +Z towards +X, elevation above the XZ plane),
// from the distance at which the bounding sphere (centre = box centre, radius = distance of
// the farthest used vertex, times a 5% margin) exactly fills the field of view of the smaller
// image side.
// Throws mesh::InvalidInput for a mesh without faces, a zero-size bounding box or fov_degrees
// outside (0, 180).
Camera frame_model(const mesh::TriMesh& mesh, double azimuth_degrees = 35.0,
                   double elevation_degrees = 25.0, double fov_degrees = 35.0);

enum class Shading {
  kSmooth,  // per-vertex normals interpolated: mesh.N when it is #V x 3, else area-weighted
            // face normals summed over all vertices at the same position (so the split
            // vertices of a cut mesh share one normal and cuts do not show in the shading)
  kFlat,    // the face normal
};

struct RenderOptions {
  int width = 800;                         // output pixels, 1..16384
  int height = 800;                        // output pixels, 1..16384
  Eigen::Vector3f background{1.0f, 1.0f, 1.0f};  // linear RGB
  Camera camera;                           // usually frame_model(mesh)
  bool two_sided = true;                   // back faces drawn and lit as seen (normal flipped);
                                           // false culls faces turned away from the eye
  int supersample = 2;                     // samples per pixel along each axis, 1..8
  Shading shading = Shading::kSmooth;
  Eigen::Vector3f base_color{0.78f, 0.78f, 0.78f};  // linear RGB of the model without face_colors
  float ambient = 0.25f;                   // light reaching every point (fraction of base colour)
  float diffuse = 0.75f;                   // headlight Lambert term: colour * (ambient + diffuse *
                                           // max(0, n . l)), l = direction to the eye
  double seam_depth_bias = 0.01;           // seam lines: a line point is visible when it is at
                                           // most this * bounding_box_diagonal(mesh) behind the
                                           // surface near its centre line (the line lies on the
                                           // surface, so it must not hide in it; the far side of
                                           // the model is much further)
  int threads = 0;                         // worker threads; 0 = std::thread::hardware_concurrency
};

// The model shaded, with base_color or face_colors (#F x 3 linear RGB per face, e.g. a stretch
// heat map) times the lighting.
// Throws mesh::InvalidInput for bad options (sizes, supersample, a camera whose eye equals its
// target or whose up is parallel to the view direction, fov outside (0, 180)), F indices out of
// range, non-finite vertex positions, or face_colors that is not #F x 3.
io::Image render_shaded(const mesh::TriMesh& mesh, const RenderOptions& options,
                             const Eigen::MatrixXf* face_colors = nullptr);

// The shaded model (face_colors as in render_shaded) with seam lines drawn on top.
// seam_segments: #S x 2 vertex ids of mesh, one line segment per row (e.g. the seam edges'
// EV rows). Lines are line_width_px output pixels wide (round caps), in colour (linear RGB;
// the default shows as sRGB (0.1, 0.3, 0.95), a strong blue),
// hidden where the surface is in front of them (depth test with options.seam_depth_bias);
// segment_colors (#S x 3 linear RGB), when given, colours each segment instead.
// Throws as render_shaded, and for seam_segments not #S x 2 or with ids out of range, or
// segment_colors not #S x 3.
io::Image render_with_seams(const mesh::TriMesh& mesh, const Eigen::MatrixXi& seam_segments,
                                 const RenderOptions& options, float line_width_px = 2.5f,
                                 Eigen::Vector3f color = {0.01f, 0.07f, 0.89f},
                                 const Eigen::MatrixXf* face_colors = nullptr,
                                 const Eigen::MatrixXf* segment_colors = nullptr);

// The same with segments given by their world-space endpoints: #S x 6 rows (x0 y0 z0 x1 y1 z1)
// (a separate name: an overload on the matrix type would make Eigen expressions ambiguous).
// Throws as above, for segment_endpoints not #S x 6 or non-finite.
io::Image render_with_segments(const mesh::TriMesh& mesh,
                                    const Eigen::MatrixXd& segment_endpoints,
                                    const RenderOptions& options, float line_width_px = 2.5f,
                                    Eigen::Vector3f color = {0.01f, 0.07f, 0.89f},
                                    const Eigen::MatrixXf* face_colors = nullptr);

// The model textured: UV #V x 2 per vertex of mesh in glTF convention (u right, v down, texel
// centres at (x+0.5)/W), texture (1..4 channels, sRGB-encoded; 1-2 channels are grey; alpha
// ignored) sampled bilinearly with repeat wrapping (the glTF default sampler), at every sample
// of the supersampled image, times the lighting.
// Throws as render_shaded, and for UV not #V x 2, non-finite UVs, or an empty texture.
io::Image render_textured(const mesh::TriMesh& mesh, const Eigen::MatrixXd& UV,
                               const io::Image& texture, const RenderOptions& options);

struct UvLayoutOptions {
  int size = 800;                 // output pixels per side; the image shows [0,1]^2 (glTF UVs,
                                  // v down: v = 0 is the top row), 1..16384
  int supersample = 2;            // 1..8
  int checker_cells = 16;         // checker squares along each side of [0,1]^2 (cells in UV space)
  Eigen::Vector3f background{1.0f, 1.0f, 1.0f};        // linear RGB where no triangle is
  Eigen::Vector3f checker_even{0.85f, 0.85f, 0.85f};   // linear RGB
  Eigen::Vector3f checker_odd{0.30f, 0.42f, 0.70f};    // linear RGB
  Eigen::Vector3f overlap_tint{0.95f, 0.10f, 0.10f};   // replaces the checker where two or more
                                                       // triangles cover a sample (UV overlap)
  float edge_width_px = 1.0f;       // interior triangle edges; 0 draws none
  float edge_opacity = 0.35f;       // interior edges blend towards edge_color by this much
  float boundary_width_px = 1.5f;   // chart boundary edges (edges of one face only); 0: none
  Eigen::Vector3f edge_color{0.02f, 0.02f, 0.02f};     // linear RGB, boundary edges opaque
};

// The UV layout: every triangle of F (#F x 3 into UV, #V x 2, glTF convention) filled with a
// procedural checker whose cells are squares of [0,1]^2, with thin translucent interior edges
// and opaque darker chart boundaries. A pixel centre belongs to a triangle under the same
// top-left rule as bake::rasterize (either winding, vertices snapped to 1/256 pixel), so at
// supersample 1 with no edges the filled pixels are exactly the texels rasterize covers.
// Returns sRGB-encoded RGB, size x size.
// Throws mesh::InvalidInput for bad options, UV not #V x 2, F indices out of range or
// non-finite UVs of a face.
io::Image render_uv_layout(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                const UvLayoutOptions& options);
io::Image render_uv_layout(const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV, int size = 800);

}  // namespace report
