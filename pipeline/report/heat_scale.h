#pragma once
// The colour scales of the report's heat maps: a value maps to t in [0,1] (linearly or on a
// log scale, clamped) and t to a sequential colour (viridis-like stops, sRGB). The pictures
// and the HTML's colour bars use the same stops, so a bar shows what a face's colour means.
#include <Eigen/Core>
#include <string>

#include "seams/visibility/visibility.h"

namespace report {

struct HeatScale {
  std::string quantity;   // "E_d", ...
  double low = 0, high = 1;
  bool logarithmic = false;  // of value - offset
  std::string unit;          // "", "°"
  double offset = 0;
};

const HeatScale& energy_scale();  // per-face E_d, 4.01 to 5 (log of E_d - 4)
const HeatScale& angle_scale();   // per-face angle error, 0 to 20 degrees
const HeatScale& area_scale();    // per-face area distortion, 1 to 2 (log)
// Per-edge ambient visibility V, from 0 ("where nobody looks") to what a point in plain view
// gets: over all directions 0.5 (a point of a convex surface sees the half in front of it),
// over the upright or front view sets 1.
const HeatScale& visibility_scale(visibility::ViewSet views);

// Linear RGB (what report::render takes) of `value` on `scale`.
Eigen::Vector3f heat_color(const HeatScale& scale, double value);

// A CSS linear-gradient left (low) to right (high) through the same colours.
std::string heat_gradient_css();

}  // namespace report
