#include "runtime/geometry/scatter.h"

#include <algorithm>
#include <cmath>

namespace sg::geo {

namespace {

struct Triangle {
  Vec3 a, b, c;
};

}  // namespace

std::vector<Vec3> ScatterPoints(const Geometry& g, const Vec3& box, const ScatterSpec& spec,
                                const std::function<double()>& draw) {
  std::vector<Triangle> tris;
  std::vector<double> cumulative;
  double total = 0;
  if (spec.domain == ScatterDomain::Surface) {
    for (const Face& f : g.faces) {
      const Vec3* p = g.FaceVerts(f);
      for (uint32_t i = 1; i + 1 < f.count; ++i) {
        double area = 0.5 * Length(Cross(p[i] - p[0], p[i + 1] - p[0]));
        if (!(area > 0)) continue;
        tris.push_back({p[0], p[i], p[i + 1]});
        total += area;
        cumulative.push_back(total);
      }
    }
    if (tris.empty()) return {};
  }
  auto sample = [&]() {
    if (spec.domain == ScatterDomain::Box) return Vec3{box.x * draw(), box.y * draw(), box.z * draw()};
    double pick = draw() * total;
    size_t t = std::min(tris.size() - 1, static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) -
                                                             cumulative.begin()));
    double u = draw(), v = draw();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Triangle& tri = tris[t];
    return tri.a + (tri.b - tri.a) * u + (tri.c - tri.a) * v;
  };
  std::vector<Vec3> points;
  points.reserve(static_cast<size_t>(std::max(0, spec.count)));
  for (int i = 0; i < spec.count; ++i) {
    Vec3 p = sample();
    for (int tries = 1; spec.gaussian && tries < 64; ++tries) {
      double e = 0;
      for (int k = 0; k < 3; ++k) {
        if (spec.sigma[k] > 0) e += std::pow((p[k] - spec.center[k]) / spec.sigma[k], 2);
      }
      if (draw() < std::exp(-0.5 * e)) break;
      p = sample();
    }
    points.push_back(p);
  }
  return points;
}

}  // namespace sg::geo
