#pragma once
// The colour scales of the report's heat maps: a value maps to t in [0,1] (linearly or on a
// log scale, clamped) and t to a sequential colour (viridis-like stops, sRGB). The pictures
// and the HTML's colour bars use the same stops, so a bar shows what a face's colour means.
#include <Eigen/Core>
#include <string>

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

// Linear RGB (what report::render takes) of `value` on `scale`.
Eigen::Vector3f heat_color(const HeatScale& scale, double value);

// A CSS linear-gradient left (low) to right (high) through the same colours.
std::string heat_gradient_css();

}  // namespace report
