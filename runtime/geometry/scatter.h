// Points for CGA's scatter: on a shape's faces (area-weighted) or in its
// scope's box, uniform or weighted by a gaussian around a point.
#pragma once

#include <functional>
#include <vector>

#include "runtime/geometry/geometry.h"

namespace sg::geo {

enum class ScatterDomain { Surface, Box };

struct ScatterSpec {
  ScatterDomain domain = ScatterDomain::Surface;
  int count = 0;
  bool gaussian = false;
  // The gaussian's centre and standard deviation per axis (scope coordinates).
  Vec3 center;
  Vec3 sigma;
};

// `count` points in the geometry's coordinates; `draw` gives numbers in [0, 1).
// A gaussian is sampled by rejection (at most 64 tries a point, then the last
// try is kept); an empty surface gives no points.
std::vector<Vec3> ScatterPoints(const Geometry& g, const Vec3& box, const ScatterSpec& spec,
                                const std::function<double()>& draw);

}  // namespace sg::geo
