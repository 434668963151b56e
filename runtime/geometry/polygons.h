// Polygon algorithms that need CGAL (straight skeleton, constrained
// triangulation), behind a small interface so that CGAL's headers are compiled
// in one file only.
#pragma once

#include <string>
#include <vector>

#include "runtime/geometry/vec.h"

namespace sg::geo {

struct Vec2 {
  double x = 0, y = 0;
};

// The convex hull of points, counter-clockwise from the lowest-x (then
// lowest-y) point, without points on its edges (CGAL's convex_hull_2, exact
// predicates); fewer than three distinct points come back as they are, once.
std::vector<Vec2> ConvexHull(const std::vector<Vec2>& pts);

// Triangulates a simple polygon (any winding, possibly concave); appends index
// triples into pts. False if the polygon is not simple.
bool TriangulatePolygon(const std::vector<Vec2>& pts, std::vector<uint32_t>& triangles);

// Triangulates the region inside `outer` and outside every hole. `points`
// receives outer's points followed by each hole's; triangles index into it.
bool TriangulatePolygonWithHoles(const std::vector<Vec2>& outer, const std::vector<std::vector<Vec2>>& holes,
                                 std::vector<Vec2>& points, std::vector<uint32_t>& triangles);

// One face of the interior straight skeleton: the region swept by input edge
// `edge`, with each vertex's distance from the polygon's boundary.
struct SkeletonFace {
  int edge = 0;
  std::vector<Vec2> points;
  std::vector<double> distance;
};

// Straight skeleton of a simple counter-clockwise polygon. False with a reason
// if CGAL cannot build it (self-intersecting or degenerate input).
bool StraightSkeleton(const std::vector<Vec2>& ccw, std::vector<SkeletonFace>& faces, std::string& error);

// Inward offset of a simple counter-clockwise polygon by d > 0; may give
// several polygons, or none when the polygon vanishes.
bool InsetPolygon(const std::vector<Vec2>& ccw, double d, std::vector<std::vector<Vec2>>& out, std::string& error);

// The union of polygons (any winding; those that are not simple are left
// out), with coordinates snapped to `snap` first so that pieces that meet
// within it join. `outer` receives the largest piece's outline
// (counter-clockwise), `holes` its holes larger than `min_hole_area`
// (clockwise), `pieces` how many pieces the union has. In
// polygon_union.cpp (CGAL's exact Boolean operations).
bool UnionOutline(const std::vector<std::vector<Vec2>>& polygons, double snap, double min_hole_area,
                  std::vector<Vec2>& outer, std::vector<std::vector<Vec2>>& holes, size_t& pieces, std::string& error);

}  // namespace sg::geo
