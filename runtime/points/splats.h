// A point cloud drawn as a mesh of splats (for `render`): each point a small
// square across its normal (facing up when it has none), coloured by an
// integer attribute (each value its own colour), by the points' colours, or
// grey. A cloud is z-up (as scanners write them) unless `y_up`, and is turned
// into the mesh's y-up frame.
#pragma once

#include <string>

#include "runtime/mesh/mesh.h"
#include "runtime/points/point_cloud.h"

namespace sg::points {

struct SplatOptions {
  // The splat's side, in the cloud's spacing (0: 1.6 times the median spacing).
  double size = 0;
  // An attribute to colour by ("" for the points' own colours); `completed`
  // draws the input grey and completed points in two colours.
  std::string color_by;
  bool y_up = false;
};

Mesh SplatMesh(const PointCloud& cloud, const SplatOptions& options);

}  // namespace sg::points
