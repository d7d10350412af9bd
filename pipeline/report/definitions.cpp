#include "pipeline/report/definitions.h"

#include <array>
#include <utility>

namespace report {
namespace {

using Definition = std::pair<const char*, const char*>;

// Every metric is computed per triangle from the Jacobian J of the affine map from the 3D
// triangle to its UV triangle (UVs of the atlas scaled by k), s1 >= s2 its singular values.
constexpr const char* kBasis =
    "Per triangle, J is the Jacobian of the affine map from the 3D triangle to its atlas triangle, the atlas scaled "
    "by k = sqrt(sum of 3D areas / sum of UV areas) so that total areas agree; s1 >= s2 are its singular values "
    "(1 and 1 for a triangle mapped without distortion). Means are weighted by 3D area unless said otherwise.";

constexpr std::array<Definition, 9> kDefinitions{{
    {"E_d", "mean of s1^2 + 1/s1^2 + s2^2 + 1/s2^2, the symmetric Dirichlet energy (4 = isometric); "
            "--max-distortion bounds it"},
    {"angle error", "mean over all triangle corners (unweighted) of |angle in UV - angle in 3D|, in degrees"},
    {"area distortion", "mean of max(s1 s2, 1/(s1 s2)) (1 = every triangle keeps its share of the area)"},
    {"seam length", "3D length of the seams of the result (the cut's and the atlas's), divided by sqrt(3D area)"},
    {"seam edges", "mesh edges on a seam of the written result"},
    {"charts", "connected pieces of the atlas"},
    {"flips", "triangles whose orientation in UV differs from their chart's majority"},
    {"L2 stretch", "sqrt(mean of (1/s1^2 + 1/s2^2)/2) (Sander et al. 2001); overlap: atlas texels (1024^2) covered "
                   "by two or more triangles over covered texels"},
    {"area share", "a chart's 3D area over the surface's; a chart's seam length is the length of its boundary that "
                   "is a seam, so the column sums to twice the run's seam length"},
}};

}  // namespace

std::string metric_definitions_text() {
  std::string text = kBasis;
  for (const auto& [term, meaning] : kDefinitions) text += std::string(" ") + term + ": " + meaning + ".";
  return text;
}

std::string metric_definitions_markdown() {
  std::string md = kBasis;
  md += "\n";
  for (size_t i = 0; i < 5; ++i) md += std::string("\n- **") + kDefinitions[i].first + "**: " + kDefinitions[i].second;
  md += "\n- **flips**: " + std::string(kDefinitions[6].second);
  return md;
}

std::string metric_definitions_html() {
  std::string html = "<p>" + std::string(kBasis) + "</p><dl>";
  for (const auto& [term, meaning] : kDefinitions) html += std::string("<dt>") + term + "</dt><dd>" + meaning + "</dd>";
  return html + "</dl>";
}

}  // namespace report
