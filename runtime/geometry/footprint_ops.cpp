#include "runtime/geometry/footprint_ops.h"

#include <algorithm>
#include <cmath>

#include "runtime/geometry/polygons.h"

namespace sg::geo {

namespace {

constexpr double kEps = 1e-9;

// A face's own 2-D frame: origin at its first vertex, u along its first edge,
// n its normal, v = n x u (so a counter-clockwise face stays counter-clockwise).
struct Frame2 {
  Vec3 origin, u, v, n;

  Vec2 To2(const Vec3& p) const {
    Vec3 d = p - origin;
    return {Dot(d, u), Dot(d, v)};
  }
  Vec3 To3(const Vec2& p, double h = 0) const { return origin + u * p.x + v * p.y + n * h; }
};

bool MakeFrame(const Vec3* pts, uint32_t n, Frame2& f) {
  f.n = PolygonNormal(pts, n);
  if (Length(f.n) < 0.5) {
    return false;
  }
  f.origin = pts[0];
  for (uint32_t i = 0; i < n; ++i) {
    Vec3 e = pts[(i + 1) % n] - pts[i];
    e = e - f.n * Dot(e, f.n);
    if (Length(e) > kEps) {
      f.u = Normalized(e);
      f.v = Cross(f.n, f.u);
      return true;
    }
  }
  return false;
}

std::vector<Vec2> Flatten(const Vec3* pts, uint32_t n, const Frame2& f) {
  std::vector<Vec2> out(n);
  for (uint32_t i = 0; i < n; ++i) {
    out[i] = f.To2(pts[i]);
  }
  return out;
}

double SignedArea(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& s = p[i];
    const Vec2& t = p[(i + 1) % p.size()];
    a += s.x * t.y - t.x * s.y;
  }
  return 0.5 * a;
}

void AddFace3(Geometry& out, const std::vector<Vec3>& pts, FaceTag tag = FaceTag::None) {
  out.AddFace(pts.data(), static_cast<uint32_t>(pts.size()), tag);
}

// Inward unit normal of edge i of a counter-clockwise polygon.
Vec2 InwardNormal(const std::vector<Vec2>& p, size_t i) {
  const Vec2& a = p[i];
  const Vec2& b = p[(i + 1) % p.size()];
  double dx = b.x - a.x, dy = b.y - a.y;
  double l = std::hypot(dx, dy);
  if (l < kEps) {
    return {0, 0};
  }
  return {-dy / l, dx / l};
}

// Removes repeated points (which clipping and skeletons can leave behind).
std::vector<Vec2> Clean(const std::vector<Vec2>& p) {
  std::vector<Vec2> out;
  for (const Vec2& q : p) {
    if (out.empty() || std::hypot(q.x - out.back().x, q.y - out.back().y) > 1e-9) {
      out.push_back(q);
    }
  }
  while (out.size() > 1 && std::hypot(out[0].x - out.back().x, out[0].y - out.back().y) <= 1e-9) {
    out.pop_back();
  }
  return out;
}

// Applies fn to each face as a cleaned counter-clockwise 2-D polygon.
template <typename Fn>
bool ForEachFace(const Geometry& in, std::string& error, Fn fn) {
  for (const Face& face : in.faces) {
    Frame2 f;
    if (!MakeFrame(in.FaceVerts(face), face.count, f)) {
      continue;
    }
    std::vector<Vec2> p = Clean(Flatten(in.FaceVerts(face), face.count, f));
    if (p.size() < 3) {
      continue;
    }
    if (SignedArea(p) < 0) {
      std::reverse(p.begin(), p.end());
    }
    if (!fn(f, p)) {
      if (error.empty()) error = "the face could not be processed";
      return false;
    }
  }
  return true;
}

bool IsRectangle(const std::vector<Vec2>& p) {
  if (p.size() != 4) {
    return false;
  }
  for (size_t i = 0; i < 4; ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % 4];
    const Vec2& c = p[(i + 2) % 4];
    double dot = (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y);
    double la = std::hypot(b.x - a.x, b.y - a.y), lb = std::hypot(c.x - b.x, c.y - b.y);
    if (la < kEps || lb < kEps || std::fabs(dot) > 1e-6 * la * lb) {
      return false;
    }
  }
  return true;
}

void LiftSkeleton(const Frame2& f, const std::vector<SkeletonFace>& faces, double slope, Geometry& out) {
  for (const SkeletonFace& sf : faces) {
    std::vector<Vec3> pts;
    for (size_t i = 0; i < sf.points.size(); ++i) {
      pts.push_back(f.To3(sf.points[i], sf.distance[i] * slope));
    }
    AddFace3(out, pts);
  }
}

}  // namespace

namespace {

// Miter offset (each vertex where the neighbouring offset edge lines meet),
// each edge moved inwards by its own distance; false when an edge flips or
// vanishes, i.e. the outline changes topology.
bool MiterOffset(const std::vector<Vec2>& p, const std::vector<double>& inset, std::vector<Vec2>& q) {
  size_t n = p.size();
  q.assign(n, {});
  for (size_t i = 0; i < n; ++i) {
    size_t prev = (i + n - 1) % n;
    Vec2 n0 = InwardNormal(p, prev), n1 = InwardNormal(p, i);
    // Solve dot(x - p_prev, n0) = inset[prev] and dot(x - p_i, n1) = inset[i].
    double c0 = inset[prev] + p[prev].x * n0.x + p[prev].y * n0.y;
    double c1 = inset[i] + p[i].x * n1.x + p[i].y * n1.y;
    double det = n0.x * n1.y - n0.y * n1.x;
    if (std::fabs(det) < 1e-12) {
      q[i] = {p[i].x + n1.x * inset[i], p[i].y + n1.y * inset[i]};
    } else {
      q[i] = {(c0 * n1.y - c1 * n0.y) / det, (n0.x * c1 - n1.x * c0) / det};
    }
  }
  for (size_t i = 0; i < n; ++i) {
    size_t j = (i + 1) % n;
    double ox = p[j].x - p[i].x, oy = p[j].y - p[i].y;
    double nx = q[j].x - q[i].x, ny = q[j].y - q[i].y;
    if (ox * nx + oy * ny <= 1e-12) {
      return false;
    }
  }
  return SignedArea(q) > 0;
}

bool MiterOffset(const std::vector<Vec2>& p, double inset, std::vector<Vec2>& q) {
  return MiterOffset(p, std::vector<double>(p.size(), inset), q);
}

// A roof with overhangs is the roof over the outline grown by each edge's
// overhang (measured on the roof plane, so horizontally cos(angle) of it),
// lowered so that its planes pass through the original eaves: the frame the
// roof is built in, and the grown outline.
bool Overhang(const Frame2& f, const std::vector<Vec2>& p, const std::vector<double>& along_roof, double angle_deg,
              double drop_overhang, Frame2& lowered, std::vector<Vec2>& q, std::string& error) {
  double c = std::cos(angle_deg * M_PI / 180.0), s = std::sin(angle_deg * M_PI / 180.0);
  std::vector<double> inset(p.size());
  for (size_t i = 0; i < p.size(); ++i) inset[i] = -along_roof[i] * c;
  if (!MiterOffset(p, inset, q)) {
    error = "the overhang folds the outline over itself";
    return false;
  }
  lowered = f;
  lowered.origin = f.origin - f.n * (drop_overhang * s);
  return true;
}

}  // namespace

bool RoofHip(const Geometry& in, double angle_deg, Geometry& out, std::string& error, double overhang) {
  double slope = std::tan(angle_deg * M_PI / 180.0);
  return ForEachFace(in, error, [&](const Frame2& f0, const std::vector<Vec2>& p0) {
    Frame2 f = f0;
    std::vector<Vec2> p = p0;
    if (overhang > 0 && !Overhang(f0, p0, std::vector<double>(p0.size(), overhang), angle_deg, overhang, f, p, error)) {
      return false;
    }
    std::vector<SkeletonFace> faces;
    if (!StraightSkeleton(p, faces, error)) {
      return false;
    }
    LiftSkeleton(f, faces, slope, out);
    return true;
  });
}

bool RoofGable(const Geometry& in, double angle_deg, Geometry& out, std::string& error, int ridge_edge,
               double overhang_x, double overhang_y) {
  double slope = std::tan(angle_deg * M_PI / 180.0);
  return ForEachFace(in, error, [&](const Frame2& f, const std::vector<Vec2>& p0) {
    if (IsRectangle(p0)) {
      // Ridge along the longer pair of sides (the first edge when square),
      // or along the edge asked for. Turning the polygon counter-clockwise
      // keeps the parity of a quadrilateral's edge numbers.
      double l0 = std::hypot(p0[1].x - p0[0].x, p0[1].y - p0[0].y);
      double l1 = std::hypot(p0[2].x - p0[1].x, p0[2].y - p0[1].y);
      int s = ridge_edge >= 0 ? ridge_edge % 2 : l1 > l0 + 1e-9 ? 1 : 0;
      // The roof planes run over the rectangle grown by overhangX at the eaves
      // (edges s and s + 2) and overhangY at the gable ends; the gable
      // triangles stay on the original ends, under the ridge.
      Frame2 fr = f;
      std::vector<Vec2> p = p0;
      if (overhang_x > 0 || overhang_y > 0) {
        double c = std::cos(angle_deg * M_PI / 180.0);
        std::vector<double> along(4);
        for (int k = 0; k < 4; ++k) along[k] = (k % 2 == s) ? overhang_x : overhang_y / c;
        if (!Overhang(f, p0, along, angle_deg, overhang_x, fr, p, error)) return false;
      }
      const Vec2 &a = p[s], &b = p[(s + 1) % 4], &c = p[(s + 2) % 4], &d = p[(s + 3) % 4];
      double half = 0.5 * (s == 0 ? l1 : l0);
      double h = half * slope;
      double grown = h + (overhang_x > 0 ? overhang_x * std::cos(angle_deg * M_PI / 180.0) * slope : 0.0);
      Vec2 m0{(a.x + d.x) / 2, (a.y + d.y) / 2};
      Vec2 m1{(b.x + c.x) / 2, (b.y + c.y) / 2};
      AddFace3(out, {fr.To3(a), fr.To3(b), fr.To3(m1, grown), fr.To3(m0, grown)});
      AddFace3(out, {fr.To3(c), fr.To3(d), fr.To3(m0, grown), fr.To3(m1, grown)});
      const Vec2 &oa = p0[s], &ob = p0[(s + 1) % 4], &oc = p0[(s + 2) % 4], &od = p0[(s + 3) % 4];
      Vec2 o0{(oa.x + od.x) / 2, (oa.y + od.y) / 2};
      Vec2 o1{(ob.x + oc.x) / 2, (ob.y + oc.y) / 2};
      AddFace3(out, {f.To3(ob), f.To3(oc), f.To3(o1, h)});
      AddFace3(out, {f.To3(od), f.To3(oa), f.To3(o0, h)});
      return true;
    }
    Frame2 fr = f;
    std::vector<Vec2> p = p0;
    if (overhang_x > 0 &&
        !Overhang(f, p0, std::vector<double>(p0.size(), overhang_x), angle_deg, overhang_x, fr, p, error)) {
      return false;
    }
    std::vector<SkeletonFace> faces;
    if (!StraightSkeleton(p, faces, error)) {
      return false;
    }
    // Hip ends (triangular skeleton faces) become vertical gables: their apex
    // moves onto the edge's line, shortest edges first, each apex once.
    std::vector<size_t> order(faces.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto edge_len = [&](const SkeletonFace& sf) {
      const Vec2& a = p[sf.edge];
      const Vec2& b = p[(sf.edge + 1) % p.size()];
      return std::hypot(b.x - a.x, b.y - a.y);
    };
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return edge_len(faces[x]) < edge_len(faces[y]); });
    std::vector<std::pair<Vec2, Vec2>> moves;
    for (size_t i : order) {
      const SkeletonFace& sf = faces[i];
      if (sf.points.size() != 3) continue;
      size_t apex = 0;
      for (size_t k = 0; k < 3; ++k) {
        if (sf.distance[k] > sf.distance[apex]) apex = k;
      }
      Vec2 q = sf.points[apex];
      bool taken = std::any_of(moves.begin(), moves.end(), [&](auto& m) {
        return std::hypot(m.first.x - q.x, m.first.y - q.y) < 1e-7;
      });
      if (taken) continue;
      const Vec2& a = p[sf.edge];
      const Vec2& b = p[(sf.edge + 1) % p.size()];
      double dx = b.x - a.x, dy = b.y - a.y;
      double t = ((q.x - a.x) * dx + (q.y - a.y) * dy) / (dx * dx + dy * dy);
      moves.push_back({q, Vec2{a.x + dx * t, a.y + dy * t}});
    }
    for (SkeletonFace& sf : faces) {
      for (Vec2& q : sf.points) {
        for (auto& [from, to] : moves) {
          if (std::hypot(from.x - q.x, from.y - q.y) < 1e-7) {
            q = to;
            break;
          }
        }
      }
    }
    LiftSkeleton(fr, faces, slope, out);
    return true;
  });
}

bool RoofPyramid(const Geometry& in, double angle_deg, Geometry& out, std::string& error) {
  double slope = std::tan(angle_deg * M_PI / 180.0);
  return ForEachFace(in, error, [&](const Frame2& f, const std::vector<Vec2>& p) {
    // Area centroid; the height follows the slope from the nearest edge line.
    double a = 0, cx = 0, cy = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec2& s = p[i];
      const Vec2& t = p[(i + 1) % p.size()];
      double w = s.x * t.y - t.x * s.y;
      a += w;
      cx += (s.x + t.x) * w;
      cy += (s.y + t.y) * w;
    }
    Vec2 c{cx / (3 * a), cy / (3 * a)};
    double dmin = 1e300;
    for (size_t i = 0; i < p.size(); ++i) {
      Vec2 nrm = InwardNormal(p, i);
      dmin = std::min(dmin, (c.x - p[i].x) * nrm.x + (c.y - p[i].y) * nrm.y);
    }
    if (dmin <= 0) {
      error = "the footprint's centroid lies outside it, so a pyramid cannot rise over it";
      return false;
    }
    Vec3 apex = f.To3(c, dmin * slope);
    for (size_t i = 0; i < p.size(); ++i) {
      AddFace3(out, {f.To3(p[i]), f.To3(p[(i + 1) % p.size()]), apex});
    }
    return true;
  });
}

bool RoofShed(const Geometry& in, double angle_deg, int edge, Geometry& out, std::string& error) {
  double slope = std::tan(angle_deg * M_PI / 180.0);
  return ForEachFace(in, error, [&](const Frame2& f, const std::vector<Vec2>& p) {
    size_t e = static_cast<size_t>(((edge % static_cast<int>(p.size())) + p.size()) % p.size());
    Vec2 nrm = InwardNormal(p, e);
    std::vector<double> h(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      h[i] = std::max(0.0, (p[i].x - p[e].x) * nrm.x + (p[i].y - p[e].y) * nrm.y) * slope;
    }
    std::vector<Vec3> top;
    for (size_t i = 0; i < p.size(); ++i) top.push_back(f.To3(p[i], h[i]));
    AddFace3(out, top);
    for (size_t i = 0; i < p.size(); ++i) {
      size_t j = (i + 1) % p.size();
      std::vector<Vec3> wall = {f.To3(p[i]), f.To3(p[j])};
      if (h[j] > kEps) wall.push_back(f.To3(p[j], h[j]));
      if (h[i] > kEps) wall.push_back(f.To3(p[i], h[i]));
      if (wall.size() >= 3) AddFace3(out, wall);
    }
    return true;
  });
}

bool Offset(const Geometry& in, double d, OffsetKeep keep, Geometry& out, std::string& error) {
  bool want_inside = keep != OffsetKeep::Border;
  bool want_border = keep != OffsetKeep::Inside;
  return ForEachFace(in, error, [&](const Frame2& f, const std::vector<Vec2>& p) {
    std::vector<Vec2> q;
    auto lift = [&](const std::vector<Vec2>& poly) {
      std::vector<Vec3> pts;
      for (const Vec2& v : poly) pts.push_back(f.To3(v));
      return pts;
    };
    // For d > 0 the outline grows: the old outline is the inner one.
    const std::vector<Vec2>* inner = &q;
    const std::vector<Vec2>* outer = &p;
    if (MiterOffset(p, -d, q)) {
      if (d > 0) std::swap(inner, outer);
      if (want_inside) AddFace3(out, lift(d > 0 ? *outer : *inner), FaceTag::Inside);
      if (want_border) {
        for (size_t i = 0; i < p.size(); ++i) {
          size_t j = (i + 1) % p.size();
          AddFace3(out, lift({(*outer)[i], (*outer)[j], (*inner)[j], (*inner)[i]}), FaceTag::Border);
        }
      }
      return true;
    }
    if (d > 0) {
      error = "the outline changes shape when grown by this distance";
      return false;
    }
    // The inset changes topology: the straight skeleton gives the inner
    // outlines and a constrained triangulation the ring around them.
    std::vector<std::vector<Vec2>> insets;
    if (!InsetPolygon(p, -d, insets, error)) {
      return false;
    }
    if (want_inside) {
      for (const auto& poly : insets) AddFace3(out, lift(poly), FaceTag::Inside);
    }
    if (want_border) {
      std::vector<Vec2> all = p;
      std::vector<uint32_t> tris;
      if (!TriangulatePolygonWithHoles(p, insets, all, tris)) {
        error = "the border of the offset could not be triangulated";
        return false;
      }
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        AddFace3(out, lift({all[tris[t]], all[tris[t + 1]], all[tris[t + 2]]}), FaceTag::Border);
      }
    }
    return true;
  });
}

std::vector<Vec3> EdgeOutwardNormals(const Geometry& in) {
  std::vector<Vec3> out;
  if (in.faces.empty()) {
    return out;
  }
  const Face& face = in.faces[0];
  const Vec3* pts = in.FaceVerts(face);
  Vec3 n = PolygonNormal(pts, face.count);
  for (uint32_t i = 0; i < face.count; ++i) {
    out.push_back(Normalized(Cross(pts[(i + 1) % face.count] - pts[i], n)));
  }
  return out;
}

bool Setback(const Geometry& in, double d, const std::vector<bool>& selected, std::vector<SetbackPiece>& pieces,
             std::string& error) {
  return Setback(in, std::vector<double>{d}, selected, pieces, error);
}

bool Setback(const Geometry& in, const std::vector<double>& distances, const std::vector<bool>& selected,
             std::vector<SetbackPiece>& pieces, std::string& error) {
  if (in.faces.empty()) {
    return true;
  }
  const Face& face = in.faces[0];
  Frame2 f;
  if (!MakeFrame(in.FaceVerts(face), face.count, f)) {
    error = "the shape's face is degenerate";
    return false;
  }
  std::vector<Vec2> p = Flatten(in.FaceVerts(face), face.count, f);
  // Edge indices refer to the face as given; keep its order (it is CCW by frame).
  std::vector<Vec3> poly;
  for (const Vec2& v : p) poly.push_back({v.x, v.y, 0});
  auto half = [&](size_t i, bool within, const std::vector<Vec3>& src, std::vector<Vec3>& dst) {
    Vec2 nrm = InwardNormal(p, i);
    Vec3 n3{nrm.x, nrm.y, 0};
    double d = distances.empty() ? 0.0 : distances.size() == 1 ? distances[0] : distances[std::min(i, distances.size() - 1)];
    double base = d + p[i].x * nrm.x + p[i].y * nrm.y;
    if (within) {
      ClipHalfSpace(src, n3, base, dst);
    } else {
      ClipHalfSpace(src, -n3, -base, dst);
    }
  };
  auto lift = [&](const std::vector<Vec3>& q) {
    std::vector<Vec3> pts;
    for (const Vec3& v : q) pts.push_back(f.To3({v.x, v.y}));
    return pts;
  };
  std::vector<Vec3> rest = poly, tmp, strip;
  for (size_t i = 0; i < p.size() && i < selected.size(); ++i) {
    if (!selected[i]) continue;
    half(i, true, rest, strip);
    if (strip.size() >= 3 && PolygonArea(strip.data(), static_cast<uint32_t>(strip.size())) > 1e-12) {
      pieces.push_back({static_cast<int>(i), lift(strip)});
    }
    half(i, false, rest, tmp);
    rest.swap(tmp);
  }
  if (rest.size() >= 3 && PolygonArea(rest.data(), static_cast<uint32_t>(rest.size())) > 1e-12) {
    pieces.push_back({-1, lift(rest)});
  }
  return true;
}

}  // namespace sg::geo
