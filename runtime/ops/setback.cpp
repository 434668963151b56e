// setback and offset: strips along a footprint's edges, and faces inset or outset.

#include <cmath>

#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/polygons.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

bool Setback(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  // One distance for all edges, or an array with one per edge (missing ones 0).
  Value dv = w.Eval(*in.args[0].value, ctx);
  std::vector<double> d;
  if (dv.arr) {
    for (const Value& item : dv.arr->items) d.push_back(std::isfinite(item.num) ? item.num : 0.0);
  } else {
    d.push_back(w.Num(*in.args[0].value, ctx));
  }
  if (!op.Check()) return false;
  std::vector<Vec3> outward = geo::EdgeOutwardNormals(cur.geom);
  if (dv.arr) d.resize(outward.size(), 0.0);
  std::vector<int> owner(outward.size(), -1);
  const ir::SelectorCase* remainder = nullptr;
  for (size_t e = 0; e < outward.size(); ++e) {
    for (size_t c = 0; c < in.cases.size(); ++c) {
      ir::Selector sel = in.cases[c].selector;
      if (sel == ir::Selector::Remainder) continue;
      Vec3 n = in.cases[c].world ? cur.scope.DirToWorld(outward[e]) : outward[e];
      // For a setback, `side` means the left and right edges.
      bool m = sel == ir::Selector::Side ? SelectorMatches(ir::Selector::Left, 0, 0, n, {}) ||
                                               SelectorMatches(ir::Selector::Right, 0, 0, n, {})
                                         : SelectorMatches(sel, 0, 0, n, {});
      if (m) {
        owner[e] = static_cast<int>(c);
        break;
      }
    }
  }
  for (const ir::SelectorCase& c : in.cases) {
    if (c.selector == ir::Selector::Remainder) remainder = &c;
  }
  std::vector<bool> selected(outward.size());
  for (size_t e = 0; e < outward.size(); ++e) selected[e] = owner[e] >= 0;
  std::vector<geo::SetbackPiece> pieces;
  std::string error;
  if (!geo::Setback(cur.geom, d, selected, pieces, error)) {
    w.shared().Fail(DiagKind::RuntimeTypeError, in.span, "setback: " + error);
    return op.Ok();
  }
  int index = 0;
  for (const geo::SetbackPiece& piece : pieces) {
    const ir::SelectorCase* target = piece.edge < 0 ? remainder : &in.cases[owner[piece.edge]];
    if (target == nullptr) continue;
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.geom.AddFace(piece.polygon.data(), static_cast<uint32_t>(piece.polygon.size()));
    if (piece.edge >= 0) {
      // A strip's scope runs along its edge, the face normal as y.
      const geo::Face& f0 = cur.geom.faces[0];
      const Vec3* pts = cur.geom.FaceVerts(f0);
      Vec3 ex = geo::Normalized(pts[(piece.edge + 1) % f0.count] - pts[piece.edge]);
      Vec3 ny = geo::PolygonNormal(pts, f0.count);
      Vec3 ez = geo::Cross(ex, ny);
      Geometry local;
      std::vector<Vec3> q;
      for (const Vec3& v : piece.polygon) q.push_back({geo::Dot(v, ex), geo::Dot(v, ny), geo::Dot(v, ez)});
      local.AddFace(q.data(), static_cast<uint32_t>(q.size()));
      child.scope.axis[0] = cur.scope.DirToWorld(ex);
      child.scope.axis[1] = cur.scope.DirToWorld(ny);
      child.scope.axis[2] = cur.scope.DirToWorld(ez);
      child.geom = std::move(local);
    }
    geo::FitScope(child.scope, child.geom);
    child.split_index = index++;
    child.split_total = static_cast<int32_t>(pieces.size());
    op.AddChild(child, target->body.get());
  }
  return op.Ok();
}

bool Offset(OpCall& op) {
  double d = op.Arg(0);
  if (!op.Check()) return false;
  static const geo::OffsetKeep kKeep[] = {geo::OffsetKeep::All, geo::OffsetKeep::Inside, geo::OffsetKeep::Border};
  geo::OffsetKeep keep = op.in.args.size() > 1 ? kKeep[std::clamp(op.in.args[1].keyword, 0, 2)] : geo::OffsetKeep::All;
  Geometry out;
  std::string error;
  if (!geo::Offset(op.cur.geom, d, keep, out, error)) return op.FailGeometry(error);
  op.cur.geom = std::move(out);
  geo::FitScope(op.cur.scope, op.cur.geom);
  return true;
}

}  // namespace ops

}  // namespace sg::interp
