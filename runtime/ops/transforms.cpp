// The transformations of a shape's scope: moving, turning, scaling, centring,
// mirroring and aligning it.

#include <algorithm>
#include <cmath>

#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

// t(x, y, z): the scope moves along its own axes.
bool Translate(OpCall& op) {
  Vec3 d;
  for (int k = 0; k < 3; ++k) d[k] = op.Arg(k) * (op.in.args[k].relative ? op.cur.scope.size[k] : 1.0);
  if (!op.Check()) return false;
  op.cur.scope.origin += op.cur.scope.DirToWorld(d);
  return true;
}

// r and rotateScope: the scope turns about its axes (r turns the geometry with it).
bool Rotate(OpCall& op) {
  // r(scopeCenter, x, y, z) turns about the scope's centre instead of its origin.
  size_t first = op.in.args.size() == 4 ? 1 : 0;
  bool about_center = first == 1 && op.in.args[0].keyword == 1;
  Vec3 angles{op.Arg(first), op.Arg(first + 1), op.Arg(first + 2)};
  if (!op.Check()) return false;
  Scope before = op.cur.scope;
  for (int a = 0; a < 3; ++a) {
    if (angles[a] == 0) continue;
    Vec3 about = op.cur.scope.axis[a];
    for (Vec3& ax : op.cur.scope.axis) ax = geo::RotateAbout(ax, about, angles[a] * kDegToRad);
  }
  if (about_center) {
    Vec3 center = before.ToWorld(before.size * 0.5);
    op.cur.scope.origin = center - op.cur.scope.DirToWorld(op.cur.scope.size * 0.5);
  }
  if (op.in.op == ir::OpKind::RotateScope) {
    // The geometry stays where it was in the world.
    for (Vec3& v : op.cur.geom.verts) v = op.cur.scope.ToLocal(before.ToWorld(v));
    geo::FitScope(op.cur.scope, op.cur.geom);
  }
  return true;
}

// s(x, y, z): the scope takes the size, the geometry scaled with it.
bool Scale(OpCall& op) {
  Vec3 size;
  for (int k = 0; k < 3; ++k) size[k] = op.Arg(k) * (op.in.args[k].relative ? op.cur.scope.size[k] : 1.0);
  if (!op.Check()) return false;
  Vec3 f;
  for (int k = 0; k < 3; ++k) f[k] = op.cur.scope.size[k] > 1e-12 ? size[k] / op.cur.scope.size[k] : 1.0;
  geo::ScaleAxes(op.cur.geom, f);
  op.cur.scope.size = size;
  return true;
}

// center(axes): the scope centred in the one of the last push.
bool Center(OpCall& op) {
  const Scope& ref = op.pushed.empty() ? op.w.entry_scope() : op.pushed.back().scope;
  Vec3 d = ref.ToWorld(ref.size * 0.5) - op.cur.scope.ToWorld(op.cur.scope.size * 0.5);
  Vec3 local = op.cur.scope.DirToLocal(d);
  static const int kMasks[] = {1, 2, 4, 3, 5, 6, 7};
  int mask = kMasks[std::clamp(op.in.args[0].keyword, 0, 6)];
  for (int k = 0; k < 3; ++k) {
    if (mask & (1 << k)) op.cur.scope.origin += op.cur.scope.axis[k] * local[k];
  }
  return true;
}

bool Mirror(OpCall& op) {
  bool flip[3];
  for (int k = 0; k < 3; ++k) flip[k] = op.Arg(static_cast<size_t>(k)) != 0;
  if (!op.Check()) return false;
  geo::MirrorAxes(op.cur.geom, op.cur.scope.size, flip);
  return true;
}

bool MirrorScope(OpCall& op) {
  bool flip[3];
  for (int k = 0; k < 3; ++k) {
    Value v = op.w.Eval(*op.in.args[k].value, op.ctx);
    flip[k] = v.truthy();
  }
  if (!op.Check()) return false;
  geo::MirrorScope(op.cur.scope, op.cur.geom, flip);
  return true;
}

bool AlignScopeToAxes(OpCall& op) {
  Scope world;
  world.origin = op.cur.scope.origin;
  if (!op.in.args.empty() && op.in.args[0].keyword == 1) {
    // Only y: keep the heading of x in the horizontal plane.
    Vec3 x = op.cur.scope.axis[0];
    x.y = 0;
    if (geo::Length(x) < 1e-9) x = {1, 0, 0};
    world.axis[0] = geo::Normalized(x);
    world.axis[1] = {0, 1, 0};
    world.axis[2] = geo::Cross(world.axis[0], world.axis[1]);
  }
  for (Vec3& v : op.cur.geom.verts) v = world.ToLocal(op.cur.scope.ToWorld(v));
  world.size = op.cur.scope.size;
  op.cur.scope = world;
  geo::FitScope(op.cur.scope, op.cur.geom);
  return true;
}

bool AlignScopeToGeometry(OpCall& op) {
  int face = op.in.args.size() > 1 ? static_cast<int>(std::lround(op.Arg(1))) : -1;
  int edge = op.in.args.size() > 2 ? static_cast<int>(std::lround(op.Arg(2))) : -1;
  if (!op.Check()) return false;
  std::string error;
  if (!geo::AlignScopeToGeometry(op.cur.scope, op.cur.geom, op.in.args[0].keyword == 1, face, edge, error)) {
    return op.FailGeometry(error);
  }
  return true;
}

// CGA's translate(mode, system, x, y, z) and rotate(mode, system, x, y, z).
bool TranslateOrRotateCga(OpCall& op) {
  // KeywordsOf in the checker: rel, abs, scope, world, object, pivot.
  bool absolute = op.in.args[0].keyword == 1, world = op.in.args[1].keyword == 3;
  Vec3 v{op.Arg(2), op.Arg(3), op.Arg(4)};
  if (!op.Check()) return false;
  if (op.in.op == ir::OpKind::TranslateCga) {
    geo::TranslateScope(op.cur.scope, absolute, world, v);
  } else {
    geo::RotateShape(op.cur.scope, absolute, world, v);
  }
  return true;
}

}  // namespace ops

}  // namespace sg::interp
