// The roofs: gable, hip, pyramid and shed over a shape's faces.

#include <algorithm>

#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/polygons.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {}  // namespace ops

namespace {

// Turns a scope about its x axis so that y points along `up` (local), as CGA
// roofs have y along the footprint's normal; the geometry stays in place.
void UpAlignScope(ShapeState& s, const Vec3& up) {
  if (geo::Length(up) < 0.5 || up.y > 1 - 1e-12) {
    geo::FitScope(s.scope, s.geom);
    return;
  }
  Vec3 y = geo::Normalized(up);
  Vec3 x = Vec3{1, 0, 0} - y * y.x;
  if (geo::Length(x) < 1e-9) x = Vec3{0, 0, 1} - y * y.z;
  x = geo::Normalized(x);
  Vec3 z = geo::Cross(x, y);
  Scope next = s.scope;
  next.axis[0] = s.scope.DirToWorld(x);
  next.axis[1] = s.scope.DirToWorld(y);
  next.axis[2] = s.scope.DirToWorld(z);
  for (Vec3& v : s.geom.verts) v = {geo::Dot(v, x), geo::Dot(v, y), geo::Dot(v, z)};
  s.scope = next;
  geo::FitScope(s.scope, s.geom);
}

}  // namespace

namespace ops {

bool Roof(OpCall& op) {
  double angle = op.Arg(0);
  int edge = static_cast<int>(op.Arg(1));
  // roofGable(angle, overhangX, overhangY, even, index), overhangY
  // defaulting to overhangX; roofHip(angle, overhang).
  bool gable = op.in.op == ir::OpKind::RoofGable;
  double over_x = gable || op.in.op == ir::OpKind::RoofHip ? op.Arg(1) : 0.0;
  double over_y = gable && op.in.args.size() > 2 ? op.Arg(2) : over_x;
  int ridge = gable && op.in.args.size() > 4 ? static_cast<int>(op.Arg(4)) : -1;
  if (!op.Check()) return false;
  if (!(angle > 0 && angle < 90))
    return op.FailGeometry(fmt::format("roof angle {} is not between 0 and 90 degrees", angle));
  if (over_x < 0 || over_y < 0)
    return op.FailGeometry(fmt::format("a roof overhang of {} is negative", std::min(over_x, over_y)));
  Geometry out;
  std::string error;
  bool ok = gable ? geo::RoofGable(op.cur.geom, angle, out, error, ridge < 0 ? -1 : ridge, over_x, over_y)
            : op.in.op == ir::OpKind::RoofHip     ? geo::RoofHip(op.cur.geom, angle, out, error, over_x)
            : op.in.op == ir::OpKind::RoofPyramid ? geo::RoofPyramid(op.cur.geom, angle, out, error)
                                                  : geo::RoofShed(op.cur.geom, angle, edge, out, error);
  if (!ok) return op.FailGeometry(error);
  Vec3 up = op.cur.geom.faces.empty()
                ? Vec3{0, 1, 0}
                : geo::PolygonNormal(op.cur.geom.FaceVerts(op.cur.geom.faces[0]), op.cur.geom.faces[0].count);
  op.cur.geom = std::move(out);
  UpAlignScope(op.cur, up);
  return true;
}

}  // namespace ops

}  // namespace sg::interp
