#include "runtime/geometry/scope_ops.h"

#include <algorithm>
#include <cmath>

namespace sg::geo {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

void TranslateScope(Scope& s, bool absolute, bool world, const Vec3& d) {
  Vec3 w = world ? d : s.DirToWorld(d);
  s.origin = absolute ? (world ? d : s.origin + w) : s.origin + w;
}

void RotateShape(Scope& s, bool absolute, bool world, const Vec3& degrees) {
  if (absolute) {
    Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a) {
      Vec3 about = axes[a];
      for (Vec3& ax : axes) ax = RotateAbout(ax, about, degrees[a] * kDegToRad);
    }
    for (int k = 0; k < 3; ++k) s.axis[k] = axes[k];
    return;
  }
  for (int a = 0; a < 3; ++a) {
    if (degrees[a] == 0) continue;
    Vec3 about = world ? Vec3{a == 0 ? 1.0 : 0.0, a == 1 ? 1.0 : 0.0, a == 2 ? 1.0 : 0.0} : s.axis[a];
    for (Vec3& ax : s.axis) ax = RotateAbout(ax, about, degrees[a] * kDegToRad);
    if (world) s.origin = RotateAbout(s.origin, about, degrees[a] * kDegToRad);
  }
}

void MirrorScope(Scope& s, Geometry& g, const bool flip[3]) {
  for (int k = 0; k < 3; ++k) {
    if (!flip[k]) continue;
    s.origin += s.axis[k] * s.size[k];
    s.axis[k] = s.axis[k] * -1.0;
    for (Vec3& v : g.verts) v[k] = s.size[k] - v[k];
  }
}

bool AlignScopeToGeometry(Scope& s, Geometry& g, bool z_up, int face, int edge, std::string& error) {
  if (g.faces.empty()) {
    error = "the shape has no faces";
    return false;
  }
  if (face < 0) {
    double best = -1;
    for (uint32_t f = 0; f < g.faces.size(); ++f) {
      double a = PolygonArea(g.FaceVerts(g.faces[f]), g.faces[f].count);
      if (a > best) best = a, face = static_cast<int>(f);
    }
  }
  if (face >= static_cast<int>(g.faces.size())) {
    error = "face index " + std::to_string(face) + " is past the shape's " + std::to_string(g.faces.size()) + " faces";
    return false;
  }
  const Face& f = g.faces[static_cast<uint32_t>(face)];
  const Vec3* p = g.FaceVerts(f);
  if (edge < 0) {
    double best = -1;
    for (uint32_t i = 0; i < f.count; ++i) {
      double l = Length(p[(i + 1) % f.count] - p[i]);
      if (l > best) best = l, edge = static_cast<int>(i);
    }
  }
  if (edge >= static_cast<int>(f.count)) {
    error = "edge index " + std::to_string(edge) + " is past the face's " + std::to_string(f.count) + " edges";
    return false;
  }
  Vec3 n = s.DirToWorld(PolygonNormal(p, f.count));
  Vec3 x = s.DirToWorld(p[(edge + 1) % f.count] - p[edge]);
  x = x - n * Dot(x, n);
  if (Length(n) < 0.5 || Length(x) < 1e-12) {
    error = "the face or its edge is degenerate";
    return false;
  }
  x = Normalized(x);
  Scope out;
  out.origin = s.origin;
  out.axis[0] = x;
  if (z_up) {
    out.axis[2] = n;
    out.axis[1] = Cross(n, x);
  } else {
    out.axis[1] = n;
    out.axis[2] = Cross(x, n);
  }
  for (Vec3& v : g.verts) v = out.ToLocal(s.ToWorld(v));
  out.size = s.size;
  s = out;
  FitScope(s, g);
  return true;
}

std::pair<double, double> WorldHeightRange(const Scope& s, const Geometry& g) {
  if (g.verts.empty()) return {0, 0};
  double low = INFINITY, high = -INFINITY;
  for (const Vec3& v : g.verts) {
    double y = s.ToWorld(v).y;
    low = std::min(low, y);
    high = std::max(high, y);
  }
  return {low, high};
}

}  // namespace sg::geo
