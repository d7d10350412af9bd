#include "pipeline/report/pictures.h"

#include <array>
#include <functional>
#include <sstream>

#include "pipeline/report/heat_scale.h"
#include "pipeline/report/render.h"
#include "pipeline/report/run_stats.h"

namespace report {

std::string format_number(double value) {
  std::ostringstream s;
  s.precision(4);
  s << value;
  return s.str();
}

namespace {

constexpr int kCheckerCells = 16;  // as UvLayoutOptions::checker_cells: the layout and the model agree

// The texture-space checker as an image (sRGB), kCheckerCells squares per side.
io::Image checker_texture(int size) {
  io::Image image(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool odd = ((x * kCheckerCells / size) + (y * kCheckerCells / size)) % 2 != 0;
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = odd ? std::array{0.58f, 0.67f, 0.85f}[c] : 0.93f;
    }
  return image;
}

Picture picture(const std::string& file, const io::Image& image, const std::string& caption,
                const std::string& label = "") {
  return {file, caption, label, io::encode_image(image)};
}

RenderOptions view_options(const mesh::TriMesh& mesh, int size, double azimuth, double elevation) {
  RenderOptions view;
  view.width = view.height = size;
  view.camera = frame_model(mesh, azimuth, elevation);
  return view;
}

// Per-face colours of `value` on `scale`; faces not evaluated show the scale's top.
Eigen::MatrixXf face_colors(const abf::FaceDistortions& faces, const HeatScale& scale,
                            const std::function<double(const abf::FaceDistortion&)>& value) {
  Eigen::MatrixXf colors(faces.faces.size(), 3);
  for (size_t f = 0; f < faces.faces.size(); ++f)
    colors.row(f) = heat_color(scale, faces.faces[f].evaluated ? value(faces.faces[f]) : scale.high).transpose();
  return colors;
}

io::Image heat_map(const RunPictureInput& in, const HeatScale& scale,
                   const std::function<double(const abf::FaceDistortion&)>& value) {
  const mesh::TriMesh& mesh = in.result->atlas_cut.mesh;
  RenderOptions heat = view_options(mesh, in.size, 35.0, 25.0);
  heat.shading = Shading::kFlat;
  heat.ambient = 0.7f;  // the colours must stay readable against the scale bar
  heat.diffuse = 0.3f;
  const Eigen::MatrixXf colors = face_colors(*in.faces, scale, value);
  return render_shaded(mesh, heat, &colors);
}

// Each seam edge's colour on visibility_scale(): where it can be seen from.
Eigen::MatrixXf visibility_colors(const pipeline::RunResult& r, const std::vector<int>& edges,
                                  visibility::ViewSet views) {
  Eigen::MatrixXf colors(static_cast<Eigen::Index>(edges.size()), 3);
  for (size_t i = 0; i < edges.size(); ++i)
    colors.row(static_cast<Eigen::Index>(i)) = heat_color(visibility_scale(views), r.visibility.V[edges[i]]).transpose();
  return colors;
}

std::vector<Picture> seam_views(const RunPictureInput& in, ReportRun& run) {
  const pipeline::RunResult& r = *in.result;
  Eigen::MatrixXi segments(in.seam_edges->size(), 2);
  for (size_t i = 0; i < in.seam_edges->size(); ++i) segments.row(i) = r.prepared.topology.EV.row((*in.seam_edges)[i]);
  run.drawn_seam_edges = static_cast<int>(segments.rows());
  const bool by_visibility = r.visibility.V.size() == r.prepared.topology.num_edges();
  const Eigen::MatrixXf colors = by_visibility ? visibility_colors(r, *in.seam_edges, run.views) : Eigen::MatrixXf();
  const std::string numbers = std::to_string(run.drawn_seam_edges) + " seam edges, length " +
                              format_number(run.seam_length) + " (" + format_number(run.seam_length_normalized) +
                              " √area" +
                              (by_visibility ? ", visible " + format_number(run.visible_seam_length) + " √area" : "") +
                              ")";
  std::vector<Picture> views;
  const std::array<std::pair<const char*, double>, 4> sides{{{"front", 0.0}, {"back", 180.0}, {"left", -90.0},
                                                             {"right", 90.0}}};
  for (const auto& [side, azimuth] : sides) {
    const RenderOptions view = view_options(r.prepared.surface, in.size * 3 / 4, azimuth, 10.0);
    const io::Image image = render_with_seams(r.prepared.surface, segments, view, 2.0f, {0.01f, 0.07f, 0.89f},
                                              nullptr, by_visibility ? &colors : nullptr);
    views.push_back(picture(run.tag + "_" + side + ".png", image, std::string(side) + ": " + numbers, side));
  }
  return views;
}

}  // namespace

std::vector<Picture> run_pictures(const RunPictureInput& in, ReportRun& run) {
  const pipeline::RunResult& r = *in.result;
  std::vector<Picture> pictures = seam_views(in, run);
  pictures.push_back(picture(run.tag + "_layout.png", render_uv_layout(r.layout.F, r.layout.uv, in.size),
                             "Flat layout: " + std::to_string(run.charts) + " charts, " +
                                 format_number(100 * run.utilization) + "% of the atlas used"));
  const RenderOptions view = view_options(r.layout_mesh, in.size, 35.0, 25.0);
  pictures.push_back(picture(run.tag + "_textured.png", render_textured(r.layout_mesh, r.layout.uv, checker_texture(512), view),
                             "The layout's checker on the model: angle error " +
                                 format_number(run.metrics.angle_distortion_mean) + "° mean"));
  pictures.push_back(picture(run.tag + "_energy.png", heat_map(in, energy_scale(), face_energy),
                             "E_d per face: mean " + format_number(4 * run.metrics.symmetric_dirichlet_mean) +
                                 ", max " + format_number(4 * run.metrics.symmetric_dirichlet_max)));
  return pictures;
}

std::vector<Picture> comparison_pictures(const RunPictureInput& before, const ReportRun& before_run,
                                         const RunPictureInput& after, const ReportRun& after_run) {
  const auto label = [](const ReportRun& run) { return run.spanning_tree ? "with the seams" : "without the seams"; };
  std::vector<Picture> pictures;
  for (const auto* side : {&before, &after}) {
    const ReportRun& run = side == &before ? before_run : after_run;
    pictures.push_back(picture("compare_angle_" + run.tag + ".png", heat_map(*side, angle_scale(), face_angle_error),
                               std::string("Angle error ") + label(run) + ": " +
                                   format_number(run.metrics.angle_distortion_mean) + "° mean"));
  }
  for (const auto* side : {&before, &after}) {
    const ReportRun& run = side == &before ? before_run : after_run;
    pictures.push_back(picture("compare_area_" + run.tag + ".png", heat_map(*side, area_scale(), face_area_ratio),
                               std::string("Area distortion ") + label(run) + ": " +
                                   format_number(run.metrics.area_distortion_mean) + " mean"));
  }
  return pictures;
}

}  // namespace report
