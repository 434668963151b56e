// The only translation unit of the runtime that includes CGAL.
#include "runtime/geometry/polygons.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/create_offset_polygons_2.h>
#include <CGAL/create_straight_skeleton_2.h>

#include <cmath>
#include <list>
#include <map>

namespace sg::geo {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;

struct FaceInfo {
  int nesting = -1;
  bool inside() const { return nesting % 2 == 1; }
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Marks faces by how many constraint boundaries separate them from the
// infinite face; odd nesting is inside the polygon (CGAL's polygon_triangulation
// example).
void MarkDomains(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) {
    f->info().nesting = -1;
  }
  std::list<CDT::Edge> border;
  auto mark = [&](CDT::Face_handle start, int index) {
    std::list<CDT::Face_handle> queue = {start};
    while (!queue.empty()) {
      CDT::Face_handle fh = queue.front();
      queue.pop_front();
      if (fh->info().nesting != -1) continue;
      fh->info().nesting = index;
      for (int i = 0; i < 3; ++i) {
        CDT::Edge e(fh, i);
        CDT::Face_handle n = fh->neighbor(i);
        if (n->info().nesting == -1) {
          if (cdt.is_constrained(e)) {
            border.push_back(e);
          } else {
            queue.push_back(n);
          }
        }
      }
    }
  };
  mark(cdt.infinite_face(), 0);
  while (!border.empty()) {
    CDT::Edge e = border.front();
    border.pop_front();
    CDT::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting == -1) {
      mark(n, e.first->info().nesting + 1);
    }
  }
}

bool AddRing(CDT& cdt, const std::vector<Vec2>& ring, uint32_t first_index) {
  std::vector<CDT::Vertex_handle> vh;
  for (size_t i = 0; i < ring.size(); ++i) {
    if (!std::isfinite(ring[i].x) || !std::isfinite(ring[i].y)) return false;
    auto v = cdt.insert(Point(ring[i].x, ring[i].y));
    v->info() = first_index + static_cast<uint32_t>(i);
    vh.push_back(v);
  }
  for (size_t i = 0; i < vh.size(); ++i) {
    auto a = vh[i], b = vh[(i + 1) % vh.size()];
    if (a != b) cdt.insert_constraint(a, b);
  }
  return true;
}

bool Triangulate(const std::vector<std::vector<Vec2>>& rings, std::vector<uint32_t>& triangles) {
  try {
    CDT cdt;
    uint32_t offset = 0;
    for (const auto& ring : rings) {
      if (!AddRing(cdt, ring, offset)) return false;
      offset += static_cast<uint32_t>(ring.size());
    }
    // Collinear or repeated points: no face to mark (and, below two
    // dimensions, faces without neighbours).
    if (cdt.dimension() != 2) return false;
    MarkDomains(cdt);
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (!f->info().inside()) continue;
      // Points inserted twice keep the first index; constraint intersections
      // create new vertices that the caller cannot name, so they fail.
      for (int i = 0; i < 3; ++i) {
        if (f->vertex(i)->info() >= offset) return false;
      }
      triangles.push_back(f->vertex(0)->info());
      triangles.push_back(f->vertex(1)->info());
      triangles.push_back(f->vertex(2)->info());
    }
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

Polygon ToPolygon(const std::vector<Vec2>& pts) {
  Polygon poly;
  for (const Vec2& p : pts) poly.push_back(Point(p.x, p.y));
  return poly;
}

}  // namespace

bool TriangulatePolygon(const std::vector<Vec2>& pts, std::vector<uint32_t>& triangles) {
  return Triangulate({pts}, triangles);
}

bool TriangulatePolygonWithHoles(const std::vector<Vec2>& outer, const std::vector<std::vector<Vec2>>& holes,
                                 std::vector<Vec2>& points, std::vector<uint32_t>& triangles) {
  std::vector<std::vector<Vec2>> rings = {outer};
  points = outer;
  for (const auto& h : holes) {
    rings.push_back(h);
    points.insert(points.end(), h.begin(), h.end());
  }
  return Triangulate(rings, triangles);
}

bool StraightSkeleton(const std::vector<Vec2>& ccw, std::vector<SkeletonFace>& faces, std::string& error) {
  Polygon poly = ToPolygon(ccw);
  if (!poly.is_simple()) {
    error = "the footprint crosses itself";
    return false;
  }
  if (poly.is_clockwise_oriented()) {
    poly.reverse_orientation();
  }
  try {
    auto ss = CGAL::create_interior_straight_skeleton_2(poly.vertices_begin(), poly.vertices_end(), K());
    if (!ss) {
      error = "CGAL could not build the straight skeleton of the footprint";
      return false;
    }
    // Input edge index by its source point.
    std::map<std::pair<double, double>, int> edge_of;
    for (size_t i = 0; i < ccw.size(); ++i) edge_of[{ccw[i].x, ccw[i].y}] = static_cast<int>(i);
    for (auto f = ss->faces_begin(); f != ss->faces_end(); ++f) {
      SkeletonFace sf;
      auto h = f->halfedge();
      auto contour = h->defining_contour_edge();
      auto src = contour->opposite()->vertex()->point();
      auto it = edge_of.find({CGAL::to_double(src.x()), CGAL::to_double(src.y())});
      sf.edge = it == edge_of.end() ? 0 : it->second;
      auto start = h;
      do {
        auto v = h->vertex();
        sf.points.push_back({CGAL::to_double(v->point().x()), CGAL::to_double(v->point().y())});
        sf.distance.push_back(v->is_contour() ? 0.0 : CGAL::to_double(v->time()));
        h = h->next();
      } while (h != start);
      faces.push_back(std::move(sf));
    }
    std::stable_sort(faces.begin(), faces.end(), [](const SkeletonFace& a, const SkeletonFace& b) { return a.edge < b.edge; });
  } catch (const std::exception& e) {
    error = std::string("straight skeleton failed: ") + e.what();
    return false;
  }
  return true;
}

bool InsetPolygon(const std::vector<Vec2>& ccw, double d, std::vector<std::vector<Vec2>>& out, std::string& error) {
  Polygon poly = ToPolygon(ccw);
  if (!poly.is_simple()) {
    error = "the face crosses itself";
    return false;
  }
  if (poly.is_clockwise_oriented()) {
    poly.reverse_orientation();
  }
  try {
    auto polys = CGAL::create_interior_skeleton_and_offset_polygons_2(d, poly, K());
    for (const auto& p : polys) {
      std::vector<Vec2> ring;
      for (auto v = p->vertices_begin(); v != p->vertices_end(); ++v) {
        ring.push_back({CGAL::to_double(v->x()), CGAL::to_double(v->y())});
      }
      out.push_back(std::move(ring));
    }
  } catch (const std::exception& e) {
    error = std::string("offset failed: ") + e.what();
    return false;
  }
  return true;
}

std::vector<Vec2> ConvexHull(const std::vector<Vec2>& pts) {
  std::vector<Point> in;
  in.reserve(pts.size());
  for (const Vec2& p : pts) in.emplace_back(p.x, p.y);
  std::vector<Point> hull;
  CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(hull));
  std::vector<Vec2> out;
  out.reserve(hull.size());
  for (const Point& p : hull) out.push_back({p.x(), p.y()});
  return out;
}

}  // namespace sg::geo
