#pragma once
// A run's numbers beyond its UvMetrics: the seams of its result, a row per chart, the
// histogram of per-face area distortion. All from the same per-face values as the metrics
// (abf::face_distortions of the atlas UVs), so the rows aggregate to the run's totals.
#include <vector>

#include "abf/uv_metrics.h"
#include "pipeline/report/report.h"
#include "pipeline/run.h"

namespace report {

// Per-face values shown in the heat maps and aggregated by the chart rows.
double face_energy(const abf::FaceDistortion& f);       // s1^2 + s1^-2 + s2^2 + s2^-2
double face_angle_error(const abf::FaceDistortion& f);  // mean of its corners, degrees
double face_area_ratio(const abf::FaceDistortion& f);   // max(s1 s2, 1/(s1 s2))

// The result's seams as edges of r.prepared.topology, ascending: the cut's seams and the
// interior edges whose faces the atlas put into different charts.
std::vector<int> result_seam_edges(const pipeline::RunResult& r);

// The bin edges of the area-distortion histogram (the last bin is open).
const std::vector<double>& area_histogram_edges();

// Fills run.chart_rows, run.area_histogram and run.unevaluated_faces.
void add_chart_statistics(const pipeline::RunResult& r, const abf::FaceDistortions& faces,
                          const std::vector<int>& seam_edges, ReportRun& run);

}  // namespace report
