#include "pipeline/report/heat_scale.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace report {
namespace {

// sRGB stops, evenly spaced in t (viridis at 0, 1/4, 1/2, 3/4, 1).
constexpr std::array<std::array<int, 3>, 5> kStops{{{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98},
                                                    {253, 231, 37}}};

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

double position(const HeatScale& s, double value) {
  const double t = s.logarithmic ? std::log((value - s.offset) / (s.low - s.offset)) /
                                       std::log((s.high - s.offset) / (s.low - s.offset))
                                 : (value - s.low) / (s.high - s.low);
  return std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 1.0;
}

}  // namespace

const HeatScale& energy_scale() {
  static const HeatScale s{"E_d", 4.01, 5.0, true, "", 4.0};
  return s;
}

const HeatScale& angle_scale() {
  static const HeatScale s{"angle error", 0.0, 20.0, false, "°"};
  return s;
}

const HeatScale& area_scale() {
  static const HeatScale s{"area distortion", 1.0, 2.0, true, ""};
  return s;
}

const HeatScale& visibility_scale(visibility::ViewSet views) {
  static const HeatScale all{"seam visibility V", 0.0, 0.5, false, ""};
  static const HeatScale some{"seam visibility V", 0.0, 1.0, false, ""};
  return views == visibility::ViewSet::all ? all : some;
}

Eigen::Vector3f heat_color(const HeatScale& scale, double value) {
  // Interpolated in sRGB like the CSS gradient, then decoded for the renderer.
  const double t = position(scale, value) * (kStops.size() - 1);
  const int i = std::min(static_cast<int>(t), static_cast<int>(kStops.size()) - 2);
  const double w = t - i;
  Eigen::Vector3f color;
  for (int c = 0; c < 3; ++c)
    color[c] = srgb_to_linear(static_cast<float>(((1 - w) * kStops[i][c] + w * kStops[i + 1][c]) / 255.0));
  return color;
}

std::string heat_gradient_css() {
  std::string css = "linear-gradient(to right";
  for (const auto& s : kStops) {
    char stop[32];
    std::snprintf(stop, sizeof stop, ",rgb(%d,%d,%d)", s[0], s[1], s[2]);
    css += stop;
  }
  return css + ")";
}

}  // namespace report
