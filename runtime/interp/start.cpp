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

namespace {

// A lot's frame: x along its first edge with length, z across it; the lot's
// box in it (lo, hi of each).
struct LotFrame {
  Vec3 x{1, 0, 0}, z{0, 0, 1};
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
};

LotFrame FrameOf(const std::vector<Vec3>& pts) {
  LotFrame f;
  for (size_t i = 0; i < pts.size(); ++i) {
    Vec3 e = pts[(i + 1) % pts.size()] - pts[i];
    if (geo::Length(e) > 1e-12) {
      f.x = geo::Normalized(e);
      break;
    }
  }
  f.z = {-f.x.z, 0, f.x.x};
  for (const Vec3& p : pts) {
    const double u[2] = {geo::Dot(p - pts[0], f.x), geo::Dot(p - pts[0], f.z)};
    for (int k = 0; k < 2; ++k) {
      f.lo[k] = std::min(f.lo[k], u[k]);
      f.hi[k] = std::max(f.hi[k], u[k]);
    }
  }
  return f;
}

std::vector<Vec3> LotPoints(const ir::Program& program) {
  std::vector<Vec3> pts;
  for (const auto& p : program.start_lot) pts.push_back({p[0], 0, p[1]});
  return pts;
}

}  // namespace

std::optional<Vec3> RecordedScope(const ir::Program& program) {
  if (program.start_lot.size() >= 3) {
    const LotFrame f = FrameOf(LotPoints(program));
    return Vec3{f.hi[0] - f.lo[0], 1, f.hi[1] - f.lo[1]};
  }
  if (program.start_scope) {
    const auto& b = *program.start_scope;
    return Vec3{b[0], b[1], b[2]};
  }
  return std::nullopt;
}

StartShape ScopeStart(const ir::Program& program, const Vec3& box) {
  StartShape s;
  s.box = box;
  if (program.start_lot.size() < 3) return s;
  const std::vector<Vec3> pts = LotPoints(program);
  const LotFrame f = FrameOf(pts);
  const double want[2] = {box.x, box.z};
  double scale[2];
  for (int k = 0; k < 2; ++k) {
    scale[k] = f.hi[k] - f.lo[k] > 1e-12 && want[k] > 0 ? want[k] / (f.hi[k] - f.lo[k]) : 1.0;
  }
  const Vec3 corner = pts[0] + f.x * f.lo[0] + f.z * f.lo[1];
  for (const Vec3& p : pts) {
    const double u = (geo::Dot(p - pts[0], f.x) - f.lo[0]) * scale[0],
                 w = (geo::Dot(p - pts[0], f.z) - f.lo[1]) * scale[1];
    s.footprint.push_back(corner + f.x * u + f.z * w);
  }
  return s;
}

}  // namespace sg
