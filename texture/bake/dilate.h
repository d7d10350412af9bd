#pragma once
// Gutter fill: texels outside the charts take the colour of the nearby chart texels, so
// bilinear filtering and mipmapping do not bleed background into the seams.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "texture/io/image_io.h"

namespace bake {

struct DilateOptions {
  int rings = 8;                // texels: fill this many rings around the charts (use at least
                                // the packing padding)
  bool fill_background = false; // afterwards continue until every texel is filled
  // Afterwards every texel still empty takes the push-pull fill of the filled ones (Gortler et
  // al. 1996): the mean of the filled texels in the smallest aligned 2^k x 2^k block around it
  // that has any (piecewise constant, so PNG compresses it well), so that every mip level,
  // down to 1 x 1, averages chart colours only: no background colour along the seams from far away.
  bool push_pull = false;
};

struct DilateResult {
  io::Image image;
  int rings = 0;                 // rings actually grown (fewer when nothing was left to fill)
  long long filled_texels = 0;   // texels that received a value
  long long unfilled_texels = 0; // texels still outside charts and gutter
};

// Grows the chart texels (texel_face >= 0, e.g. RasterResult::face) outward ring by ring:
// each ring is the set of empty texels with a filled 8-neighbour, and each takes the mean of
// its filled 8-neighbours from the previous rings (all channels, alpha included).
// Then (push_pull) the rest as described above. Deterministic, order independent. The image is
// filled in place: pass it with std::move to spare a copy of the atlas. Throws
// mesh::InvalidInput when texel_face does not have width*height entries or rings < 0.
DilateResult dilate(io::Image image, const Eigen::VectorXi& texel_face,
                    const DilateOptions& options = {});

// 1 for the chart texels (texel_face >= 0), else 0: the flags dilate takes. With faces
// (one flag per face), only the texels of the faces flagged count.
std::vector<uint8_t> chart_texels(const Eigen::VectorXi& texel_face, const std::vector<uint8_t>* faces = nullptr);

// The same from flags (width*height: 1 for a chart texel, else 0), taken over: a caller done
// with its face ids frees them (4 bytes a texel) before the fill allocates its levels.
DilateResult dilate(io::Image image, std::vector<uint8_t> chart_texels, const DilateOptions& options = {});

}  // namespace bake
