// The union of footprint pieces (polygons.h), with CGAL's exact Boolean set
// operations; kept apart from polygons.cpp because these headers are heavy.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <cmath>
#include <iterator>
#include <list>

#include "runtime/geometry/polygons.h"

namespace sg::geo {

namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using EPolygon = CGAL::Polygon_2<EK>;
using EPolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;

std::vector<Vec2> ToVec2(const EPolygon& p) {
  std::vector<Vec2> out;
  for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v) {
    out.push_back({CGAL::to_double(v->x()), CGAL::to_double(v->y())});
  }
  return out;
}

}  // namespace

bool UnionOutline(const std::vector<std::vector<Vec2>>& polygons, double snap, double min_hole_area,
                  std::vector<Vec2>& outer, std::vector<std::vector<Vec2>>& holes, size_t& pieces, std::string& error) {
  outer.clear();
  holes.clear();
  pieces = 0;
  CGAL::Polygon_set_2<EK> set;
  bool any = false;
  for (const auto& poly : polygons) {
    EPolygon p;
    for (const Vec2& v : poly) {
      double x = snap > 0 ? std::round(v.x / snap) * snap : v.x;
      double y = snap > 0 ? std::round(v.y / snap) * snap : v.y;
      if (p.size() > 0 && p.container().back() == EK::Point_2(x, y)) continue;
      p.push_back(EK::Point_2(x, y));
    }
    while (p.size() > 1 && p.container().front() == p.container().back()) p.container().pop_back();
    if (p.size() < 3 || !p.is_simple()) continue;
    if (p.orientation() == CGAL::ZERO) continue;
    if (p.orientation() == CGAL::CLOCKWISE) p.reverse_orientation();
    set.join(p);
    any = true;
  }
  if (!any) {
    error = "no piece of the outline is a simple polygon";
    return false;
  }
  std::list<EPolygonWithHoles> parts;
  set.polygons_with_holes(std::back_inserter(parts));
  pieces = parts.size();
  const EPolygonWithHoles* best = nullptr;
  double best_area = -1;
  for (const EPolygonWithHoles& p : parts) {
    if (p.is_unbounded()) continue;
    double a = CGAL::to_double(p.outer_boundary().area());
    if (a > best_area) {
      best_area = a;
      best = &p;
    }
  }
  if (best == nullptr) {
    error = "the outline has no bounded piece";
    return false;
  }
  outer = ToVec2(best->outer_boundary());
  for (auto h = best->holes_begin(); h != best->holes_end(); ++h) {
    if (std::fabs(CGAL::to_double(h->area())) >= min_hole_area) holes.push_back(ToVec2(*h));
  }
  return true;
}

}  // namespace sg::geo
