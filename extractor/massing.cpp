#include "extractor/massing.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "extractor/outline.h"
#include "extractor/verify.h"
#include "runtime/compare/compare.h"
#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/polygons.h"

namespace sg::extract {

using geo::Vec3;

namespace {

constexpr double kMaxResidualShare = 0.25;
constexpr double kPi = 3.14159265358979323846;

double TriangleArea(const Model& m, uint32_t t, Vec3* normal = nullptr) {
  const auto& tri = m.triangles[t];
  Vec3 n = geo::Cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
  const double a = 0.5 * geo::Length(n);
  if (normal) *normal = a > 0 ? n * (0.5 / a) : Vec3{};
  return a;
}

// The walls' heading: the area-weighted mode of the vertical triangles'
// headings modulo a quarter turn, in degrees in [-45, 45).
double WallHeading(const Model& m) {
  constexpr int kBins = 360;  // quarter-degree bins over 90 degrees
  std::vector<double> hist(kBins, 0.0);
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    Vec3 n;
    const double a = TriangleArea(m, t, &n);
    if (a <= 0 || std::fabs(n.y) > 0.1) continue;
    double h = std::atan2(n.x, n.z) * 180 / kPi;
    h = std::fmod(std::fmod(h, 90.0) + 90.0, 90.0);
    hist[static_cast<size_t>(std::min(kBins - 1, static_cast<int>(h / 90.0 * kBins)))] += a;
  }
  size_t best = 0;
  double best_w = -1;
  for (size_t i = 0; i < hist.size(); ++i) {
    const double w = hist[i] + 0.5 * (hist[(i + 1) % kBins] + hist[(i + kBins - 1) % kBins]);
    if (w > best_w) {
      best_w = w;
      best = i;
    }
  }
  // Refine: the area-weighted mean within a degree of the mode (circular).
  const double mode = (static_cast<double>(best) + 0.5) * 90.0 / kBins;
  double sum = 0, wsum = 0;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    Vec3 n;
    const double a = TriangleArea(m, t, &n);
    if (a <= 0 || std::fabs(n.y) > 0.1) continue;
    double h = std::atan2(n.x, n.z) * 180 / kPi;
    double d = std::fmod(std::fmod(h - mode, 90.0) + 135.0, 90.0) - 45.0;
    if (std::fabs(d) > 1.0) continue;
    sum += a * d;
    wsum += a;
  }
  double heading = mode + (wsum > 0 ? sum / wsum : 0.0);
  heading = std::fmod(heading + 45.0, 90.0) - 45.0;
  if (std::fabs(heading) < 1e-9) heading = 0;
  return heading;
}

struct Plane {
  double offset = 0, area = 0, top = -1e300, bottom = 1e300;
};

// Per side of the frame (+x, -x, +z, -z: the normal within ~10 degrees), the
// plane offset along that axis with the most area (triangles within eps of
// each other), with the height its triangles reach.
bool WallPlanes(const Model& m, const Frame& f, double eps, Plane out[4]) {
  struct Sample {
    double offset, area, lo, hi;
  };
  std::vector<Sample> side[4];
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    Vec3 n;
    const double a = TriangleArea(m, t, &n);
    if (a <= 0) continue;
    const Vec3 nl{geo::Dot(n, f.Axis(0)), n.y, geo::Dot(n, f.Axis(2))};
    const int s = WallSide(nl.x, nl.z);
    if (s < 0) continue;
    Vec3 c{0, 0, 0};
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = f.ToLocal(m.positions[m.triangles[t][k]]);
      c += p * (1.0 / 3);
      lo = std::min(lo, p.y);
      hi = std::max(hi, p.y);
    }
    side[s].push_back({s < 2 ? c.x : c.z, a, lo, hi});
  }
  for (int s = 0; s < 4; ++s) {
    auto& v = side[s];
    if (v.empty()) return false;
    std::sort(v.begin(), v.end(), [](const Sample& a, const Sample& b) { return a.offset < b.offset; });
    double best = -1;
    for (size_t i = 0, j = 0; i < v.size(); ++i) {
      // The window [v[i], v[i] + eps].
      if (j < i) j = i;
      while (j + 1 < v.size() && v[j + 1].offset - v[i].offset <= eps) ++j;
      double area = 0, moment = 0, top = -1e300, bottom = 1e300;
      for (size_t k = i; k <= j; ++k) {
        area += v[k].area;
        moment += v[k].area * v[k].offset;
        top = std::max(top, v[k].hi);
        bottom = std::min(bottom, v[k].lo);
      }
      if (area > best) {
        best = area;
        out[s] = {moment / area, area, top, bottom};
      }
    }
  }
  return true;
}

// A geometry's faces as triangles (nine numbers each): a fan for a convex
// face, a constrained triangulation in its plane for a concave one (the top
// of an L-shaped lot), as the derivation writes them.
std::vector<double> Triangles(const geo::Geometry& g) {
  std::vector<double> out;
  std::vector<uint32_t> tris;
  std::vector<geo::Vec2> flat;
  for (const geo::Face& f : g.faces) {
    const Vec3* v = g.FaceVerts(f);
    const Vec3 n = geo::PolygonNormal(v, f.count);
    tris.clear();
    if (!geo::IsConvex(v, f.count, n)) {
      const Vec3 u = geo::Normalized(v[1] - v[0]), w = geo::Cross(n, u);
      flat.clear();
      for (uint32_t i = 0; i < f.count; ++i) flat.push_back({geo::Dot(v[i], u), geo::Dot(v[i], w)});
      if (!geo::TriangulatePolygon(flat, tris)) tris.clear();
    }
    if (tris.empty()) {
      for (uint32_t i = 1; i + 1 < f.count; ++i) tris.insert(tris.end(), {0, i, i + 1});
    }
    for (uint32_t i : tris) out.insert(out.end(), {v[i].x, v[i].y, v[i].z});
  }
  return out;
}

bool MakeRoof(RoofKind kind, const geo::Geometry& top, double angle, int edge, geo::Geometry& out) {
  std::string error;
  out = geo::Geometry();
  switch (kind) {
    case RoofKind::Flat:
      out = top;
      return true;
    case RoofKind::Gable:
      return geo::RoofGable(top, angle, out, error);
    case RoofKind::Hip:
      return geo::RoofHip(top, angle, out, error);
    case RoofKind::Pyramid:
      return geo::RoofPyramid(top, angle, out, error);
    case RoofKind::Shed:
      return geo::RoofShed(top, angle, edge, out, error);
    case RoofKind::None:
      return false;
  }
  return false;
}

// The roof operation that derives the roof parts: each kind (and each edge of
// a shed), at the angle that gives the height of one of the largest roof
// parts, made on the top face. A candidate holds the parts that lie on it
// (within `tol`; a chimney does not, and is placed as it is), which must be
// most of the roof's area, and it must lie on them (with the roof ends welded
// to the walls) within `tol`. The nearest such is kept.
void FitRoof(const Model& m, const Segmentation& seg, const Discovery& d, Massing& ms, double tol) {
  if (ms.roof_nodes.empty()) return;
  struct Part {
    int node;
    double area;
    std::vector<double> triangles;
    double top;
  };
  std::vector<Part> parts;
  double total = 0;
  for (int n : ms.roof_nodes) {
    const Component& c = seg.components[static_cast<size_t>(d.nodes[static_cast<size_t>(n)].component)];
    parts.push_back({n, c.desc.area, TrianglesOf(m, c), c.box.max.y});
    total += c.desc.area;
  }
  std::vector<double> heights;
  {
    std::vector<Part*> by_area;
    for (Part& p : parts) by_area.push_back(&p);
    std::sort(by_area.begin(), by_area.end(), [](const Part* a, const Part* b) { return a->area > b->area; });
    for (size_t i = 0; i < by_area.size() && i < 4; ++i) heights.push_back(by_area[i]->top);
    std::sort(heights.begin(), heights.end());
    heights.erase(std::unique(heights.begin(), heights.end(), [&](double x, double y) { return std::fabs(x - y) <= tol; }),
                  heights.end());
  }
  const double eave = ms.lot.origin.y + ms.lot.size.y;
  std::vector<Vec3> corners;
  for (const auto& p : ms.Footprint()) corners.push_back({p[0], eave, p[1]});
  geo::Geometry top;
  top.AddFace(corners.data(), static_cast<uint32_t>(corners.size()));
  double best = tol;
  std::vector<int> best_off;
  for (RoofKind kind : {RoofKind::Flat, RoofKind::Gable, RoofKind::Hip, RoofKind::Pyramid, RoofKind::Shed}) {
    for (size_t hi = 0; hi < (kind == RoofKind::Flat ? 1 : heights.size()); ++hi) {
      for (int edge = 0; edge < (kind == RoofKind::Shed ? 4 : 1); ++edge) {
        double angle = 0;
        geo::Geometry roof;
        if (kind != RoofKind::Flat) {
          const double h = heights[hi] - eave;
          if (h <= tol) continue;
          // Heights grow with the angle's tangent: one roof at 45 degrees gives it.
          if (!MakeRoof(kind, top, 45, edge, roof)) continue;
          const double h45 = BoundsOf(roof).max.y - eave;
          if (h45 <= 0) continue;
          angle = std::atan(h / h45) * 180 / kPi;
          if (!(angle > 0.5 && angle < 89.5)) continue;
          angle = std::round(angle * 1e4) / 1e4;
        }
        if (!MakeRoof(kind, top, angle, edge, roof)) continue;
        const std::vector<double> theirs = Triangles(roof);
        if (theirs.empty()) continue;
        SurfaceDistance to_roof(theirs);
        std::vector<double> on = ms.roof_ends;
        std::vector<int> off;
        double on_area = 0, dev = 0;
        for (const Part& p : parts) {
          const double dist = to_roof.FarthestOf(p.triangles);
          if (dist <= tol) {
            on.insert(on.end(), p.triangles.begin(), p.triangles.end());
            on_area += p.area;
            dev = std::max(dev, dist);
          } else {
            off.push_back(p.node);
          }
        }
        if (on.empty() || on_area < 0.5 * total) continue;
        dev = std::max(dev, SurfaceDistance(on).FarthestOf(theirs));
        if (dev < best) {
          best = dev;
          best_off = off;
          ms.roof = kind;
          ms.roof_angle = angle;
          ms.roof_edge = edge;
          ms.roof_deviation = dev;
          ms.roof_cover = on_area / std::max(geo::Area(roof), 1e-300);
        }
      }
    }
  }
  // What the roof does not derive is placed as it is.
  for (int n : best_off) {
    ms.roof_nodes.erase(std::find(ms.roof_nodes.begin(), ms.roof_nodes.end(), n));
    ms.residual.push_back(n);
  }
}

// A part that is wall on more than one face (walls welded at a corner), or
// wall up to the eave with the roof's vertical end above it (a gable or a
// shed's side welded to the wall below): each triangle lies flat in one
// face's plane, inside it or above the eave over it. Its triangles join each
// face's wall (and the roof's ends); false when one triangle fits none.
bool SpreadWall(const Model& m, const Component& c, int node, double flat, double eps, Massing& ms) {
  std::vector<std::pair<int, std::array<double, 6>>> walls;
  std::vector<double> ends;
  std::set<int> faces;
  for (uint32_t t : c.triangles) {
    int found = -1;
    bool above = false;
    std::array<double, 6> tri{};
    for (int i = 0; i < static_cast<int>(ms.faces.size()) && found < 0; ++i) {
      const MassingFace& face = ms.faces[static_cast<size_t>(i)];
      bool in_plane = true, inside = true, over = true;
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = face.frame.ToLocal(m.positions[m.triangles[t][k]]);
        in_plane = in_plane && std::fabs(p.z) <= flat;
        const bool along = p.x >= -eps && p.x <= face.frame.size.x + eps;
        inside = inside && along && p.y >= -eps && p.y <= face.frame.size.y + eps;
        over = over && along && p.y >= face.frame.size.y - eps;
        tri[static_cast<size_t>(2 * k)] = p.x;
        tri[static_cast<size_t>(2 * k + 1)] = p.y;
      }
      if (in_plane && (inside || over)) {
        found = i;
        above = !inside;
      }
    }
    if (found < 0) return false;
    if (above) {
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = m.positions[m.triangles[t][k]];
        ends.insert(ends.end(), {p.x, p.y, p.z});
      }
    } else {
      walls.push_back({found, tri});
      faces.insert(found);
    }
  }
  if (walls.empty()) return false;
  for (const auto& [i, tri] : walls) ms.faces[static_cast<size_t>(i)].wall_triangles.push_back(tri);
  for (int i : faces) ms.faces[static_cast<size_t>(i)].shared_walls.push_back(node);
  ms.roof_ends.insert(ms.roof_ends.end(), ends.begin(), ends.end());
  if (!ends.empty()) ms.roof_end_label_nodes.push_back(node);
  return true;
}

// The label of the largest (by area) of some nodes.
int LargestLabel(const Discovery& d, const Segmentation& seg, const std::vector<int>& nodes) {
  int best = -1;
  double area = -1;
  for (int n : nodes) {
    const Node& node = d.nodes[static_cast<size_t>(n)];
    const double a = seg.components[static_cast<size_t>(node.component)].desc.area;
    if (a > area) {
      area = a;
      best = node.label;
    }
  }
  return best;
}

}  // namespace

bool MassingFace::Covers(double x, double y) const {
  for (const auto& t : wall_triangles) {
    const double d1 = (x - t[2]) * (t[1] - t[3]) - (t[0] - t[2]) * (y - t[3]);
    const double d2 = (x - t[4]) * (t[3] - t[5]) - (t[2] - t[4]) * (y - t[5]);
    const double d3 = (x - t[0]) * (t[5] - t[1]) - (t[4] - t[0]) * (y - t[1]);
    // On an edge (within round-off of twice the area) counts as inside.
    const double e = 1e-9 * std::fabs((t[2] - t[0]) * (t[5] - t[1]) - (t[4] - t[0]) * (t[3] - t[1]));
    const bool neg = d1 < -e || d2 < -e || d3 < -e, pos = d1 > e || d2 > e || d3 > e;
    if (!(neg && pos)) return true;
  }
  return false;
}

geo::Bounds PartBounds(const Model& m, const Component& c, const Frame& f) {
  geo::Bounds b;
  for (uint32_t t : c.triangles) {
    for (int k = 0; k < 3; ++k) b.Add(f.ToLocal(m.positions[m.triangles[t][k]]));
  }
  return b;
}

const char* RoofName(RoofKind k) {
  switch (k) {
    case RoofKind::None:
      return "none";
    case RoofKind::Flat:
      return "flat";
    case RoofKind::Gable:
      return "roofGable";
    case RoofKind::Hip:
      return "roofHip";
    case RoofKind::Pyramid:
      return "roofPyramid";
    case RoofKind::Shed:
      return "roofShed";
  }
  return "none";
}

std::vector<std::array<double, 2>> Massing::Footprint() const {
  std::vector<std::array<double, 2>> out;
  for (const auto& c : outline) {
    const Vec3 p = lot.ToWorld({c[0], 0, c[1]});
    out.push_back({p.x, p.z});
  }
  return out;
}

namespace {

// How a footprint hypothesis fared.
enum class Fit { Found, Refused };

// Face i on outline edge i: x along the edge, y up, z out of the mass, its
// origin at the edge's first corner; its comp(f) selector from its normal.
void SetFaces(Massing& ms) {
  const size_t n = ms.outline.size();
  ms.faces.assign(n, MassingFace());
  for (size_t i = 0; i < n; ++i) {
    const auto& a = ms.outline[i];
    const auto& b = ms.outline[(i + 1) % n];
    const double dx = b[0] - a[0], dz = b[1] - a[1];
    MassingFace& face = ms.faces[i];
    face.index = static_cast<int>(i);
    // The outward normal is (-dz, dx) for edges taken clockwise in (x, z).
    face.side = -dz > std::fabs(dx) ? Side::Right : dz > std::fabs(dx) ? Side::Left : dx > 0 ? Side::Front : Side::Back;
    face.frame.SetYaw(WrapDegrees(ms.lot.yaw + std::atan2(-dz + 0.0, dx) * 180 / kPi));
    face.frame.origin = ms.lot.ToWorld({a[0], 0, a[1]});
    face.frame.size = {std::hypot(dx, dz), ms.lot.size.y, 0};
  }
}

// Whether every vertex of a component lies over the footprint (within tol).
bool OverFootprint(const Model& m, const Component& c, const Massing& ms, double tol) {
  for (uint32_t t : c.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = ms.lot.ToLocal(m.positions[m.triangles[t][k]]);
      if (ms.Outside(p.x, p.z) > tol) return false;
    }
  }
  return true;
}

// Sorts the instance tree's nodes under the root into the faces' walls and
// parts, the roof, the bottom and the residual, for the footprint set in ms.
void ClassifyNodes(const Model& m, const Segmentation& seg, const Discovery& d, double eps, double flat, double band,
                   Massing& ms) {
  const double height = ms.lot.size.y;
  std::vector<int> todo(d.nodes[0].children.rbegin(), d.nodes[0].children.rend());
  auto descend = [&](const Node& node) {
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) todo.push_back(*it);
  };
  while (!todo.empty()) {
    const int n = todo.back();
    todo.pop_back();
    const Node& node = d.nodes[static_cast<size_t>(n)];
    const Component& c = seg.components[static_cast<size_t>(node.component)];
    int best = -1;
    double best_depth = 1e300;
    geo::Bounds best_box;
    for (size_t i = 0; i < ms.faces.size(); ++i) {
      const MassingFace& face = ms.faces[i];
      const geo::Bounds b = PartBounds(m, c, face.frame);
      // A solid standing out from the wall may reach past the face's ends by
      // as far as it stands out (a ledge or fin that meets its neighbour at
      // the corner); a sheet (a fascia board) may not.
      const double reach = b.max.z - b.min.z > flat ? std::max(eps, b.max.z) : eps;
      const bool inside = b.min.x >= -reach && b.max.x <= face.frame.size.x + reach && b.min.y >= -eps &&
                          b.max.y <= height + eps && b.min.z >= -band && b.max.z <= band;
      const double centre = std::fabs(0.5 * (b.min.z + b.max.z));
      if (inside && centre < best_depth) {
        best = static_cast<int>(i);
        best_depth = centre;
        best_box = b;
      }
    }
    if (best >= 0) {
      MassingFace& face = ms.faces[static_cast<size_t>(best)];
      if (best_box.max.z - best_box.min.z <= flat && std::fabs(best_box.min.z) <= flat) {
        face.walls.push_back(n);
        for (uint32_t t : c.triangles) {
          std::array<double, 6> tri;
          for (int k = 0; k < 3; ++k) {
            const Vec3 p = face.frame.ToLocal(m.positions[m.triangles[t][k]]);
            tri[static_cast<size_t>(2 * k)] = p.x;
            tri[static_cast<size_t>(2 * k + 1)] = p.y;
          }
          face.wall_triangles.push_back(tri);
        }
        descend(node);
      } else if (SpreadWall(m, c, n, flat, eps, ms)) {
        // Flat in two faces' planes (a strip of wall round a corner): wall of
        // both, not a part of one that would leave the other a hole.
        descend(node);
      } else {
        FacadeItem item;
        item.node = n;
        item.label = node.label;
        item.lo[0] = std::max(0.0, best_box.min.x);
        item.hi[0] = std::min(face.frame.size.x, best_box.max.x);
        item.lo[1] = std::max(0.0, best_box.min.y);
        item.hi[1] = std::min(height, best_box.max.y);
        face.items.push_back(item);
      }
      continue;
    }
    if (SpreadWall(m, c, n, flat, eps, ms)) {
      descend(node);
      continue;
    }
    const geo::Bounds lb = PartBounds(m, c, ms.lot);
    if (lb.min.y >= height - eps && OverFootprint(m, c, ms, eps)) {
      // Its children (the roof's other faces, a chimney) are classified in turn.
      ms.roof_nodes.push_back(n);
      descend(node);
    } else if (lb.max.y - lb.min.y <= eps && std::fabs(lb.min.y) <= eps && OverFootprint(m, c, ms, eps)) {
      ms.bottom_nodes.push_back(n);
      descend(node);
    } else {
      ms.residual.push_back(n);
    }
  }
}

// A residual node's rule places its children: none of them is placed again
// (a block on a roof that no roof operation derives goes to the residual
// after its children were classified, as part of the roof).
void DropPlacedTwice(const Discovery& d, Massing& ms) {
  std::set<int> under;
  std::vector<int> stack;
  for (int n : ms.residual) {
    for (int c : d.nodes[static_cast<size_t>(n)].children) stack.push_back(c);
  }
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (!under.insert(n).second) continue;
    for (int c : d.nodes[static_cast<size_t>(n)].children) stack.push_back(c);
  }
  if (under.empty()) return;
  auto drop = [&](std::vector<int>& v) {
    v.erase(std::remove_if(v.begin(), v.end(), [&](int n) { return under.count(n) > 0; }), v.end());
  };
  drop(ms.residual);
  drop(ms.roof_nodes);
  drop(ms.bottom_nodes);
}

// The roof's kind and labels, and the labels of the walls and the bottom.
void SettleRoof(const Model& m, const Segmentation& seg, const Discovery& d, double eps, Massing& ms) {
  for (MassingFace& face : ms.faces) {
    std::vector<int> all = face.walls;
    all.insert(all.end(), face.shared_walls.begin(), face.shared_walls.end());
    face.wall_label = LargestLabel(d, seg, all);
  }
  ms.bottom_label = LargestLabel(d, seg, ms.bottom_nodes);
  FitRoof(m, seg, d, ms, std::max(5e-3 * m.diagonal, 24 * seg.noise));
  if (ms.roof == RoofKind::None) {
    for (int n : ms.roof_nodes) ms.residual.push_back(n);
    ms.roof_nodes.clear();
    DropPlacedTwice(d, ms);
    return;
  }
  DropPlacedTwice(d, ms);
  std::vector<int> vertical, sloped;
  for (int n : ms.roof_nodes) {
    const Component& c = seg.components[static_cast<size_t>(d.nodes[static_cast<size_t>(n)].component)];
    (c.box.max.y - c.box.min.y > eps && c.desc.normals[2] + c.desc.normals[3] < 0.05 ? vertical : sloped).push_back(n);
  }
  ms.roof_label = LargestLabel(d, seg, sloped);
  ms.gable_label = LargestLabel(d, seg, vertical);
  // Ends welded to the walls below them are named after those walls.
  if (ms.gable_label < 0) ms.gable_label = LargestLabel(d, seg, ms.roof_end_label_nodes);
}

// The massing over the footprint set in ms (lot frame, outline): the nodes
// classified, the roof fitted, and the hypothesis checked.
Fit FitMassing(const Model& m, const Segmentation& seg, const Discovery& d, double eps, double flat, Massing& ms) {
  SetFaces(ms);
  const double w = ms.lot.size.x, depth = ms.lot.size.z, height = ms.lot.size.y;
  const double band = 0.15 * std::min(w, depth);
  ClassifyNodes(m, seg, d, eps, flat, band, ms);
  SettleRoof(m, seg, d, eps, ms);
  // Roof ends with no roof over them are not derived.
  if (ms.roof == RoofKind::None && !ms.roof_ends.empty()) {
    ms.why = "walls reach above the eave under no roof the operations make";
    return Fit::Refused;
  }
  int walls = 0;
  for (const MassingFace& face : ms.faces) walls += face.walls.empty() && face.shared_walls.empty() ? 0 : 1;
  if (walls == 0) {
    ms.why = "no part lies flat in a wall";
    return Fit::Refused;
  }
  // The prism must be the building, not one wing of it: nothing reaches
  // beyond the footprint by more than the depth band, and the parts placed
  // as they are (which a new lot does not move) hold at most a quarter of
  // the surface.
  for (const Vec3& p : m.positions) {
    const Vec3 l = ms.lot.ToLocal(p);
    if (ms.Outside(l.x, l.z) > band) {
      ms.why = ms.outline.size() == 4
                   ? fmt::format(
                         "the model reaches beyond the {:.4g} x {:.4g} footprint: it is not a prism over a rectangle",
                         w, depth)
                   : fmt::format("the model reaches beyond the footprint of {} corners", ms.outline.size());
      return Fit::Refused;
    }
  }
  // Parts on the roof (above the eave: plant, parapets) ride on the roof
  // as they are and are not counted; parts beside the walls are.
  double residual = 0;
  std::vector<int> stack;
  for (int n : ms.residual) {
    const Component& c = seg.components[static_cast<size_t>(d.nodes[static_cast<size_t>(n)].component)];
    if (PartBounds(m, c, ms.lot).min.y < height - eps) stack.push_back(n);
  }
  while (!stack.empty()) {
    const Node& node = d.nodes[static_cast<size_t>(stack.back())];
    stack.pop_back();
    residual += seg.components[static_cast<size_t>(node.component)].desc.area;
    for (int c : node.children) stack.push_back(c);
  }
  if (residual > kMaxResidualShare * m.area) {
    ms.why = fmt::format("{:.0f}% of the surface lies beside the walls in no face", 100 * residual / m.area);
    return Fit::Refused;
  }
  return Fit::Found;
}

// The rectangle between the four sides' largest wall planes.
Fit RectangleFootprint(const Model& m, const Frame& f, double eps, double flat, Massing& ms) {
  Plane planes[4];
  if (!WallPlanes(m, f, flat, planes)) {
    ms.why = "no wall faces each of four sides";
    return Fit::Refused;
  }
  const double x0 = planes[1].offset, x1 = planes[0].offset, z0 = planes[3].offset, z1 = planes[2].offset;
  double ground = 1e300, eave = 1e300;
  for (const Plane& p : planes) {
    ground = std::min(ground, p.bottom);
    eave = std::min(eave, p.top);
  }
  // The building stands on the ground, as over the other footprints: a
  // ground floor of shop windows set back behind its columns is part of the
  // facade, not a plinth under a mass that starts above it.
  for (const Vec3& p : m.positions) ground = std::min(ground, p.y);
  const double w = x1 - x0, depth = z1 - z0, height = eave - ground;
  if (w <= eps || depth <= eps || height <= eps) {
    ms.why = "the walls enclose no volume";
    return Fit::Refused;
  }
  const double side_length[4] = {depth, depth, w, w};
  for (int s = 0; s < 4; ++s) {
    if (planes[s].area < 0.3 * side_length[s] * height) {
      ms.why = fmt::format("the wall facing {} covers {:.0f}% of its side",
                           s < 2 ? (s ? "-x" : "+x") : (s == 2 ? "+z" : "-z"),
                           100 * planes[s].area / (side_length[s] * height));
      return Fit::Refused;
    }
  }
  ms.lot = f;
  ms.lot.origin = f.ToWorld({x0, 0, z0});
  ms.lot.origin.y = ground;
  ms.lot.size = {w, height, depth};
  ms.outline = {{0, depth}, {w, depth}, {w, 0}, {0, 0}};
  return Fit::Found;
}

// The lot of an outline (outline.h) in the frame f: the frame of its box.
void SetLot(const WallOutline& o, const Frame& f, Massing& ms) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& p : o.corners) {
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], p[static_cast<size_t>(k)]);
      hi[k] = std::max(hi[k], p[static_cast<size_t>(k)]);
    }
  }
  ms.lot = f;
  ms.lot.origin = f.ToWorld({lo[0], 0, lo[1]});
  ms.lot.origin.y = o.ground;
  ms.lot.size = {hi[0] - lo[0], o.eave - o.ground, hi[1] - lo[1]};
  ms.outline.clear();
  for (const auto& p : o.corners) ms.outline.push_back({p[0] - lo[0], p[1] - lo[1]});
}

// The rectilinear polygon the walls enclose, in the lot frame of its box.
Fit PolygonFootprint(const Model& m, const Frame& f, double eps, double flat, Massing& ms) {
  WallOutline o;
  if (!FindWallOutline(m, f, eps, flat, o)) {
    ms.why = o.why;
    return Fit::Refused;
  }
  SetLot(o, f, ms);
  return Fit::Found;
}

// The convex polygon of walls that leave the heading (a round tower), in the
// lot frame of its first edge.
Fit ConvexFootprint(const Model& m, const Frame& f, double eps, double flat, Massing& ms) {
  WallOutline o;
  double yaw = 0;
  if (!FindConvexOutline(m, f, eps, flat, o, yaw)) {
    ms.why = o.why;
    return Fit::Refused;
  }
  Frame lot;
  lot.SetYaw(WrapDegrees(yaw));
  SetLot(o, lot, ms);
  return Fit::Found;
}

}  // namespace

double Massing::Outside(double x, double z) const {
  // Inside (by crossings of the edges along x) is 0; else the nearest edge.
  bool in = false;
  double best = 1e300;
  const size_t n = outline.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& a = outline[i];
    const auto& b = outline[(i + 1) % n];
    if ((a[1] > z) != (b[1] > z) && x < a[0] + (z - a[1]) * (b[0] - a[0]) / (b[1] - a[1])) in = !in;
    const double ex = b[0] - a[0], ez = b[1] - a[1];
    if (ex == 0 || ez == 0) {
      // The distance along each axis to the edge's box (an edge along x or z).
      const double dx = std::max({0.0, std::min(a[0], b[0]) - x, x - std::max(a[0], b[0])});
      const double dz = std::max({0.0, std::min(a[1], b[1]) - z, z - std::max(a[1], b[1])});
      best = std::min(best, std::max(dx, dz));
    } else {
      // The distance to a slanted edge.
      const double u = std::clamp(((x - a[0]) * ex + (z - a[1]) * ez) / (ex * ex + ez * ez), 0.0, 1.0);
      best = std::min(best, std::hypot(x - a[0] - u * ex, z - a[1] - u * ez));
    }
  }
  return in ? 0.0 : best;
}

std::vector<Massing> FindMassings(const Model& m, const Segmentation& seg, const Discovery& d, const Params& params,
                                  Footprints which) {
  (void)params;
  std::vector<Massing> out;
  if (m.up != UpAxis::Y) {
    out.emplace_back();
    out.back().why = "the model is z-up";
    return out;
  }
  // `eps`: how far a part may cross a face's edges or the eave; `flat`: how
  // far a wall may leave its plane (a sash 5 cm proud of a 30 m block is not
  // wall, nor is a plane 5 cm behind it the same plane).
  const double eps = std::max(2e-3 * m.diagonal, 8 * seg.noise);
  const double flat = std::max(2e-5 * m.diagonal, 8 * seg.noise);
  Frame f;
  f.SetYaw(WallHeading(m));
  // The polygon the walls enclose, when it is more than a rectangle (an L,
  // T or U block: its rectangle would leave the wings' inner walls and the
  // roof as parts placed as they are), then a convex one with slanted edges,
  // then the rectangle between the four sides' largest walls.
  Massing poly;
  auto asked = [which](Footprints k) { return which == Footprints::Any || which == k; };
  if (asked(Footprints::Polygon) && PolygonFootprint(m, f, eps, flat, poly) == Fit::Found && poly.outline.size() > 4 &&
      FitMassing(m, seg, d, eps, flat, poly) == Fit::Found) {
    poly.found = true;
    poly.footprint = Footprints::Polygon;
    out.push_back(std::move(poly));
    poly = Massing();
  }
  // A convex polygon with slanted edges (a round or many-sided tower).
  Massing convex;
  if (asked(Footprints::Convex) && ConvexFootprint(m, f, eps, flat, convex) == Fit::Found &&
      FitMassing(m, seg, d, eps, flat, convex) == Fit::Found) {
    convex.found = true;
    convex.footprint = Footprints::Convex;
    out.push_back(std::move(convex));
    convex = Massing();
  }
  Massing rect;
  if (!asked(Footprints::Rectangle)) {
    rect.why = "not a rectangle";
  } else if (RectangleFootprint(m, f, eps, flat, rect) == Fit::Found &&
             FitMassing(m, seg, d, eps, flat, rect) == Fit::Found) {
    rect.found = true;
    rect.footprint = Footprints::Rectangle;
    out.push_back(std::move(rect));
  }
  if (out.empty()) {
    out.emplace_back();
    out.back().why = rect.why + (poly.why.empty() ? std::string() : "; over the walls' polygon: " + poly.why) +
                     (convex.why.empty() ? std::string() : "; over their convex hull: " + convex.why);
  }
  return out;
}

Massing FindMassing(const Model& m, const Segmentation& seg, const Discovery& d, const Params& params) {
  return std::move(FindMassings(m, seg, d, params).front());
}

}  // namespace sg::extract
