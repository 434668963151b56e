// Distances between point clouds, and between a cloud and a mesh: the same
// Comparison as CompareMeshes, where a cloud's samples are its own points and
// a mesh is sampled as CompareMeshes samples it. Cloud-to-cloud distances are
// to the nearest point (PCL's k-d tree, through points::PointIndex), so they
// include half the spacing of the other scan; cloud-to-mesh distances are to
// the surface (SurfaceDistance).
#pragma once

#include <string>

#include "runtime/compare/compare.h"
#include "runtime/points/point_cloud.h"

namespace sg {

// Either side is a cloud (a non-null pointer) or a mesh; the diagonal is A's.
struct Comparable {
  const points::PointCloud* cloud = nullptr;
  const Mesh* mesh = nullptr;
};

bool CompareClouds(const Comparable& a, const Comparable& b, const CompareOptions& options, Comparison& out,
                   std::string& error);

}  // namespace sg
