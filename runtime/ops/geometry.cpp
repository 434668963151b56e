// Operations that remake a shape's geometry in its scope: extrude, taper,
// convexify, reverseNormals, deleteHoles.

#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/primitives.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

bool Extrude(OpCall& op) {
  // extrude([direction,] h): KeywordsOf(Extrude) in the checker orders
  // the directions so that odd ones are world up and 4.. level the top.
  bool directed = op.in.args.size() == 2;
  int keyword = directed ? op.in.args[0].keyword : 0;
  double h = op.Arg(directed ? 1 : 0);
  if (!op.Check()) return false;
  Vec3 up = op.cur.scope.DirToLocal({0, 1, 0});
  op.cur.geom = geo::Extrude(op.cur.geom, h, keyword % 2 == 1 ? &up : nullptr, keyword >= 4);
  geo::FitScope(op.cur.scope, op.cur.geom);
  return true;
}

bool Taper(OpCall& op) {
  double h = op.Arg(0);
  if (!op.Check()) return false;
  op.cur.geom = geo::Taper(op.cur.geom, h);
  geo::FitScope(op.cur.scope, op.cur.geom);
  return true;
}

bool Convexify(OpCall& op) {
  op.cur.geom = geo::Convexify(op.cur.geom);
  return true;
}

bool ReverseNormals(OpCall& op) {
  geo::ReverseNormals(op.cur.geom);
  return true;
}

// Faces have no holes in splitgram, so there is nothing to delete.
bool DeleteHoles(OpCall& op) { return true; }

}  // namespace ops

}  // namespace sg::interp
