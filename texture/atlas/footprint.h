#pragma once
// A chart's texel footprint for the atlas packer (texture/atlas/place_charts.h): its cells at one
// scale and orientation as spans per row, and dilated by the padding.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "seams/mesh/geometry.h"
#include "texture/atlas/place_charts.h"

namespace atlas {

// Orientation o of n: a rotation by (o mod n/4) * 90/(n/4) degrees, then by floor(o / (n/4))
// exact quarter turns (math convention), then v -> -v (image rows point down). The flip is the
// math -> glTF convention change itself (v_gltf = 1 - v_math up to a translation): it is where
// an unmirrored chart acquires its negative raw signed area.
// One orientation's map, its rotation computed once for all the points of a chart.
class ToImage {
 public:
  ToImage(int o, int n) {
    if (n < 4) return;
    const int steps = n / 4, sub = o % steps;
    if (sub != 0) rotation_ = Eigen::Rotation2Dd(sub * (mesh::kPi / 2) / steps).toRotationMatrix();
    rotate_ = sub != 0;
    quarter_turns_ = o / steps;
  }
  Eigen::Vector2d operator()(const Eigen::Vector2d& q) const {
    Eigen::Vector2d p = rotate_ ? Eigen::Vector2d(rotation_ * q) : q;
    for (int i = 0; i < quarter_turns_; ++i) p = Eigen::Vector2d(-p.y(), p.x());
    return Eigen::Vector2d(p.x(), -p.y());
  }

 private:
  Eigen::Matrix2d rotation_ = Eigen::Matrix2d::Identity();
  bool rotate_ = false;
  int quarter_turns_ = 0;
};

// Rows per band of the footprint and the atlas that first fit compares before it tries columns.
constexpr int kBand = 8;

struct Span {
  int a, b;  // inclusive column range
};
inline int span_width(const Span& s) { return s.b < s.a ? 0 : s.b - s.a + 1; }

// Spans per bitmap row, stored flat (a few allocations per footprint, not one per row): row j
// holds spans[start[j] .. start[j + 1]), sorted, disjoint and not touching.
struct Rows {
  std::vector<int> start;
  std::vector<Span> spans;
  struct View {
    const Span *first, *last;
    const Span* begin() const { return first; }
    const Span* end() const { return last; }
  };
  View row(int j) const { return {spans.data() + start[j], spans.data() + start[j + 1]}; }
};

// A chart at one scale and one orientation.
struct Footprint {
  int w = 0, h = 0;         // raw footprint size (cells)
  Rows raw;                 // h rows
  Rows dilated;             // h + 2p rows, columns shifted by p
  std::vector<int> widest;  // per dilated row: its widest span
  // per band of dilated rows r .. r + kBand - 1 (hd - kBand + 1 of them): columns that all
  // its rows cover (the widest spans' common part; empty, b < a, when they share none)
  std::vector<Span> band_common;
  Eigen::Vector2d min_corner{0.0, 0.0};  // subtracted from scale * rotate(q)
};

// A chart's points at one scale and orientation, moved to the positive quadrant: what its
// footprint is traced from, and (w, h) its size, known before the cells are.
struct FootprintFrame {
  std::vector<Eigen::Vector2d> pts;      // per chart point
  Eigen::Vector2d min_corner{0.0, 0.0};  // subtracted from scale * rotate(q)
  int w = 0, h = 0;                      // cells
};

// The frame of chart at scale (texels per unit of q) in orientation o of orientations.
FootprintFrame footprint_frame(const PlaceChart& chart, double scale, int o, int orientations);

// The footprint of chart in frame, dilated by 2 pad.
Footprint make_footprint(const PlaceChart& chart, const FootprintFrame& frame, int pad);

// The same in one call.
Footprint make_footprint(const PlaceChart& chart, double scale, int o, int orientations, int pad);

}  // namespace atlas
