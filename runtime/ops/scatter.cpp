// scatter: successors at random points of the surface, the volume or the scope.

#include "runtime/geometry/scatter.h"

#include <algorithm>
#include <cmath>

#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

bool Scatter(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  double count = std::round(w.Num(*in.args[1].value, ctx));
  double sigma = in.args.size() > 4 ? w.Num(*in.args[4].value, ctx) : 0.16;
  if (!op.Check()) return false;
  if (!w.WithinCopyLimit("scatter", count, in.span)) return op.Ok();
  if (count < 1) return op.Ok();
  geo::ScatterSpec spec;
  spec.domain = in.args[0].keyword == 0 ? geo::ScatterDomain::Surface : geo::ScatterDomain::Box;
  spec.count = static_cast<int>(count);
  spec.gaussian = in.args.size() > 2 && in.args[2].keyword == 4;
  const Vec3& s = cur.scope.size;
  int where = in.args.size() > 3 ? in.args[3].keyword : 5;
  // centre, front (+z), back, left, right (+x), top (+y), bottom.
  const Vec3 centers[] = {s * 0.5,
                          {s.x / 2, s.y / 2, s.z},
                          {s.x / 2, s.y / 2, 0},
                          {0, s.y / 2, s.z / 2},
                          {s.x, s.y / 2, s.z / 2},
                          {s.x / 2, s.y, s.z / 2},
                          {s.x / 2, 0, s.z / 2}};
  spec.center = centers[std::clamp(where - 5, 0, 6)];
  spec.sigma = s * std::max(0.0, sigma);
  w.Tally(&in, in.span, static_cast<uint64_t>(count));
  std::vector<Vec3> points = geo::ScatterPoints(cur.geom, s, spec, [&] { return w.Rand01(ctx); });
  int index = 0;
  for (const Vec3& p : points) {
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.scope.origin = cur.scope.ToWorld(p);
    child.scope.size = {0, 0, 0};
    child.split_index = index++;
    child.split_total = static_cast<int32_t>(points.size());
    op.AddChild(child, in.cases[0].body.get());
  }
  return op.Ok();
}

}  // namespace ops

}  // namespace sg::interp
