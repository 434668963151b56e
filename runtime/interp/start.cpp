// Start shapes a program records (@StartLot, @StartScope) and the lot a
// `--scope` gives a program that records one.
#include <algorithm>
#include <cmath>

#include "runtime/interp/derive.h"

namespace sg {

using geo::Vec3;

StartShape RecordedStart(const ir::Program& program) {
  StartShape s;
  if (!program.start_lot.empty()) {
    for (const auto& p : program.start_lot) s.footprint.push_back({p[0], 0, p[1]});
  } else if (program.start_scope) {
    const auto& b = *program.start_scope;
    s.box = {b[0], b[1], b[2]};
  } else {
    s.footprint = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10}};
  }
  return s;
}

StartShape ScopeStart(const ir::Program& program, const Vec3& box) {
  StartShape s;
  s.box = box;
  if (program.start_lot.size() < 3) return s;
  std::vector<Vec3> pts;
  for (const auto& p : program.start_lot) pts.push_back({p[0], 0, p[1]});
  // The lot's frame: x along its first edge with length, z across it.
  Vec3 x{1, 0, 0};
  for (size_t i = 0; i < pts.size(); ++i) {
    Vec3 e = pts[(i + 1) % pts.size()] - pts[i];
    if (geo::Length(e) > 1e-12) {
      x = geo::Normalized(e);
      break;
    }
  }
  const Vec3 z{-x.z, 0, x.x};
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const Vec3& p : pts) {
    const double u[2] = {geo::Dot(p - pts[0], x), geo::Dot(p - pts[0], z)};
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], u[k]);
      hi[k] = std::max(hi[k], u[k]);
    }
  }
  const double want[2] = {box.x, box.z};
  double scale[2];
  for (int k = 0; k < 2; ++k) scale[k] = hi[k] - lo[k] > 1e-12 && want[k] > 0 ? want[k] / (hi[k] - lo[k]) : 1.0;
  const Vec3 corner = pts[0] + x * lo[0] + z * lo[1];
  for (const Vec3& p : pts) {
    const double u = (geo::Dot(p - pts[0], x) - lo[0]) * scale[0], w = (geo::Dot(p - pts[0], z) - lo[1]) * scale[1];
    s.footprint.push_back(corner + x * u + z * w);
  }
  return s;
}

}  // namespace sg
