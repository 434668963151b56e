// The look of a shape: color, material, resetMaterial, texture, and the
// operations on its texture coordinates.

#include <algorithm>
#include <cmath>
#include <memory>

#include "compiler/ir/eval.h"
#include "runtime/geometry/uv_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

bool Color(OpCall& op) {
  if (op.in.args.size() == 1) {
    Value v = op.w.Eval(*op.in.args[0].value, op.ctx);
    if (!op.Check()) return false;
    float rgb[3];
    if (!ir::ParseColor(v.text(), rgb)) {
      op.w.shared().Fail(DiagKind::BadColor, op.in.span,
                         fmt::format("`{}` is not a colour; write `\"#rrggbb\"`", v.text()));
      return false;
    }
    op.cur.color = {rgb[0], rgb[1], rgb[2]};
  } else {
    // All three first: an argument may read the colour (material.color.r).
    const double rgb[3] = {op.Arg(0), op.Arg(1), op.Arg(2)};
    if (!op.Check()) return false;
    for (int k = 0; k < 3; ++k) op.cur.color[k] = static_cast<float>(std::clamp(rgb[k], 0.0, 1.0));
  }
  op.cur.color_set = true;
  return true;
}

bool Material(OpCall& op) {
  Value v = op.w.Eval(*op.in.args[0].value, op.ctx);
  if (!op.Check()) return false;
  op.cur.material = v.text().empty() ? nullptr : std::make_shared<const std::string>(v.text());
  return true;
}

bool ResetMaterial(OpCall& op) {
  ShapeState fresh;
  op.cur.color = fresh.color;
  op.cur.color_set = false;
  op.cur.material = nullptr;
  op.cur.texture = nullptr;
  return true;
}

// texture(path): the colour map of the shape and its successors.
bool Texture(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  Value v = w.Eval(*in.args[0].value, ctx);
  if (!op.Check()) return false;
  if (v.text().empty()) {
    cur.texture = nullptr;
    return true;
  }
  Project::Resolved where = ResolveAsset(w.program(), in.span.file, v.text());
  if (!where.ok()) {
    w.shared().Warn(DiagKind::MissingAsset, in.span,
                    fmt::format("texture `{}` is not used: {}; the shape keeps its colour", v.text(), where.error));
    cur.texture = nullptr;
    return true;
  }
  cur.texture = std::make_shared<const std::string>(where.path);
  return true;
}

namespace {

// A texture tile's size across a `span`, as setupProjection and tileUV take
// it: ' relative to the span, ~ the nearest whole number of tiles across it.
double TileSize(const ir::Arg& a, double size, double span) {
  if (a.relative) size *= span;
  if (a.floating && std::fabs(size) > 1e-12 && span > 1e-12) {
    size = std::copysign(span / std::max(1.0, std::round(span / std::fabs(size))), size);
  }
  return size;
}

// tileUV(0, w, h): one texture tile per w x h world units on the geometry.
// Geometry without coordinates that span an area keeps what it has.
bool TileUV(OpCall& op) {
  const ir::Instr& in = op.in;
  double size[2] = {op.Arg(1), op.Arg(2)};
  if (!op.Check()) return false;
  for (double s : size) {
    if (!std::isfinite(s)) {
      op.w.shared().Fail(DiagKind::RuntimeTypeError, in.span, fmt::format("`tileUV`: a tile of {} is not a size", s));
      return false;
    }
  }
  geo::UvExtent extent;
  if (!geo::MeasureUV(op.cur.geom, extent)) return true;
  double factor[2] = {1, 1};
  for (int k = 0; k < 2; ++k) {
    const ir::Arg& a = in.args[static_cast<size_t>(1 + k)];
    const double span = extent.metres_per[k] * (extent.hi[k] - extent.lo[k]);
    size[k] = TileSize(a, size[k], span);
    // 0: this axis as it is.
    if (std::fabs(size[k]) > 1e-12) factor[k] = extent.metres_per[k] / size[k];
  }
  geo::ScaleUV(op.cur.geom, factor[0], factor[1]);
  return true;
}

}  // namespace

// The uv operations, on uv set 0 (the checker warns of others).
bool UvOperation(OpCall& op) {
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  const double set = op.Arg(0);
  if (!op.Check()) return false;
  if (std::lround(set) != 0) return true;
  switch (in.op) {
    case ir::OpKind::SetupProjection: {
      const int axes = in.args[1].keyword;
      double size[2] = {op.Arg(2), op.Arg(3)};
      const double off_u = op.Arg(4), off_v = op.Arg(5);
      if (!op.Check()) return false;
      for (int k = 0; k < 2; ++k) {
        const ir::Arg& a = in.args[static_cast<size_t>(2 + k)];
        size[k] = TileSize(a, size[k], cur.scope.size[geo::ProjectionAxis(axes, k)]);
      }
      geo::UvProjection proj;
      if (!geo::SetupProjection(cur.scope, axes, size[0], size[1], off_u, off_v, proj)) {
        op.w.shared().Fail(DiagKind::RuntimeTypeError, in.span,
                           fmt::format("`setupProjection`: a texture tile of {} x {} is not a size", size[0], size[1]));
        return false;
      }
      cur.projection = std::make_shared<const geo::UvProjection>(proj);
      return true;
    }
    case ir::OpKind::ProjectUV:
      // Without a projection, every coordinate is (0, 0), as in CityEngine.
      geo::ProjectUV(cur.geom, cur.scope, cur.projection ? *cur.projection : geo::UvProjection{});
      return true;
    case ir::OpKind::ScaleUV:
      geo::ScaleUV(cur.geom, op.Arg(1), op.Arg(2));
      return op.Check();
    case ir::OpKind::TranslateUV:
      geo::TranslateUV(cur.geom, op.Arg(1), op.Arg(2));
      return op.Check();
    case ir::OpKind::RotateUV:
      geo::RotateUV(cur.geom, op.Arg(1));
      return op.Check();
    case ir::OpKind::DeleteUV:
      cur.geom.uvs.clear();
      return true;
    case ir::OpKind::TileUV:
      return TileUV(op);
    case ir::OpKind::NormalizeUV:
      geo::NormalizeUV(cur.geom, static_cast<geo::UvNormalize>(in.args[1].keyword), in.args[2].keyword == 4);
      return true;
    default:
      return true;
  }
}

}  // namespace ops

}  // namespace sg::interp
