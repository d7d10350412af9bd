#pragma once
// The placement half of the atlas packer (texture/atlas/pack_charts.h): charts already at one texel
// density are rotated (never mirrored) and placed by first fit on a texel bitmap, at the
// largest global scale that fits.
#include <Eigen/Core>
#include <functional>
#include <vector>

namespace atlas {

struct PlaceChart {
  std::vector<Eigen::Vector2d> q;  // per local vertex: UV at unit texel density (UV area = 3D
                                   // area), math convention (v up), box-aligned
  Eigen::MatrixXi F;               // #faces x 3 local vertex ids
  Eigen::MatrixXi boundary;        // #B x 2 local vertex pairs: the edges of F used an odd number
                                   // of times. Only for a chart whose triangles do not overlap
                                   // (then its footprint is traced from these alone); empty:
                                   // every triangle is rasterized
};

struct PlaceOptions {
  int resolution = 2048;            // texels per side of the square atlas
  int padding = 4;                  // texels between charts (half of it to the border)
  int orientations = 16;            // rotations tried per chart, evenly spaced over 360 degrees;
                                    // a multiple of 4 (4: quarter turns only) or 1 (none)
  double fine_rotation_area = 0.02; // charts smaller than this fraction of the total chart area
                                    // try quarter turns only (they fill gaps either way)
  double scale_tolerance = 0.005;   // relative bracket width that ends the scale search
  double initial_scale = 0.0;       // first scale tried (texels per unit); 0: 0.8 x area bound
  bool estimate_only = false;       // stop after the coarse search (resolution >= 1024): scale is
                                    // an estimate, placements are empty
  // Scales below this are not searched (0: none): when it does not fit, the result is
  // below_min_scale after one packing, for a caller that only needs to know whether some
  // utilization is reached. The search starts at the larger of it and initial_scale.
  double min_scale = 0.0;
  // Pages (texel density fixed): the charts are placed at initial_scale (> 0), each on the
  // first page where it fits, a new page of resolution^2 when none has room; the scale is
  // lowered only when a chart does not fit an empty page. No coarse search, no min_scale.
  bool pages = false;
  std::function<bool(double)> progress;  // fraction in [0,1]; false cancels
};

struct Placement {
  int orientation = 0;                   // 0..orientations-1
  Eigen::Vector2d offset{0.0, 0.0};      // atlas texels = scale * rotate(q) - min_corner + offset
  Eigen::Vector2d min_corner{0.0, 0.0};
  int page = 0;                          // PlaceOptions::pages: the page it is on
};

struct PlaceResult {
  std::vector<Placement> placements;  // per chart
  double scale = 0.0;                 // texels per unit of q
  int pages = 1;                      // pages used (1 without PlaceOptions::pages)
  int iterations = 0;                 // packings tried by the scale search
  bool cancelled = false;
  bool below_min_scale = false;       // PlaceOptions::min_scale does not fit (scale 0, no placements)
};

// Places charts, largest box first, by first fit over the bitmap of the atlas: for each
// orientation (all for charts of at least fine_rotation_area, else quarter turns) the first
// position in scanline order (lowest row, then lowest column) where the chart's conservative texel footprint dilated by the padding is free; the orientation whose
// footprint top ends lowest wins (ties: lower column, then lower orientation). A geometric
// bisection over the scale finds the largest scale at which all fit. Deterministic: integer
// placement, in order (a chart's orientations are traced and fitted side by side, and the winner
// is the one trying them in turn finds). Throws mesh::InvalidInput when no scale fits.
PlaceResult place_charts(const std::vector<PlaceChart>& charts, const PlaceOptions& options);

// Atlas texel coordinates (x right, y down) of q placed by `placement` at `scale`.
Eigen::Vector2d placed_point(const Eigen::Vector2d& q, const Placement& placement, double scale,
                             int orientations);

}  // namespace atlas
