// Operations that replace a shape's geometry: i (an asset) and the primitives.

#include <cmath>
#include <memory>

#include "runtime/geometry/primitives.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

bool Insert(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  Value v = w.Eval(*in.args[0].value, ctx);
  if (!op.Check()) return false;
  auto missing = [&](const std::string& why) {
    if (!w.shared().options.missing_assets_warn) {
      w.shared().Fail(DiagKind::AssetError, in.span, fmt::format("cannot insert `{}`: {}", v.text(), why));
      return false;
    }
    w.shared().Warn(
        DiagKind::MissingAsset, in.span,
        fmt::format("cannot insert `{}`: {}; the shape gets no geometry (--missing-assets warn)", v.text(), why));
    cur.geom = geo::Geometry();
    return true;
  };
  std::shared_ptr<const Asset> asset;
  std::string error;
  if (v.text() == "builtin:cube" || v.text() == "builtin:cube:notex") {
    // CityEngine's built-in unit cube.
    static const auto cube = std::make_shared<const Asset>(Asset{geo::Box({1, 1, 1}), {1, 1, 1}, nullptr});
    asset = cube;
  } else {
    Project::Resolved where = ResolveAsset(w.program(), in.span.file, v.text());
    if (!where.ok()) return missing(where.error);
    asset = w.shared().assets.Get(where.path, error);
    if (!asset) return missing(error);
  }
  // i(asset, upAxis, mode): KeywordsOf(Insert) in the checker lists yUp, zUp,
  // alignSizeAndPosition, keepSizeAndPosition, keepSizeAlignPosition in that order.
  bool z_up = in.args.size() > 1 && in.args[1].keyword == 1;
  int mode = in.args.size() > 2 ? in.args[2].keyword : 2;
  geo::Geometry geom = asset->geometry;
  cur.geom_materials = asset->materials;
  Vec3 size = asset->size;
  if (z_up) {
    // The asset's z is up: turn it so that it is y, minimum back at the origin.
    for (Vec3& p : geom.verts) p = {p.x, p.z, size.y - p.y};
    size = {size.x, size.z, size.y};
  }
  if (mode != 2) {
    // Kept at its own size: keepSizeAlignPosition centres it in the scope's x
    // and z; keepSizeAndPosition leaves its minimum at the scope origin (assets
    // are read with their minimum at the origin).
    if (mode == 4) {
      cur.scope.origin +=
          cur.scope.axis[0] * ((cur.scope.size.x - size.x) / 2) + cur.scope.axis[2] * ((cur.scope.size.z - size.z) / 2);
    }
    cur.scope.size = size;
    cur.geom = std::move(geom);
    return true;
  }
  // Scale each axis to the scope; an axis where the scope is flat keeps the
  // asset's proportions (the mean scale of the other axes).
  Vec3 f;
  double sum = 0;
  int nonzero = 0;
  for (int k = 0; k < 3; ++k) {
    if (cur.scope.size[k] > 1e-12 && size[k] > 1e-12) {
      f[k] = cur.scope.size[k] / size[k];
      sum += f[k];
      ++nonzero;
    }
  }
  double mean = nonzero > 0 ? sum / nonzero : 1.0;
  for (int k = 0; k < 3; ++k) {
    if (!(cur.scope.size[k] > 1e-12 && size[k] > 1e-12)) {
      f[k] = mean;
      cur.scope.size[k] = size[k] * mean;
    }
  }
  cur.geom = std::move(geom);
  geo::ScaleAxes(cur.geom, f);
  return true;
}

// primitiveCube and primitiveQuad.
bool PrimitiveBox(OpCall& op) {
  // primitiveCube(w, h, d) and primitiveQuad(w, l) also set the scope's size.
  for (size_t k = 0; k < op.in.args.size(); ++k) {
    double v = op.Arg(k);
    if (!op.Check()) return false;
    op.cur.scope.size[op.in.op == ir::OpKind::PrimitiveQuad && k == 1 ? 1 : static_cast<int>(k)] = v;
  }
  op.cur.geom = op.in.op == ir::OpKind::PrimitiveCube ? geo::Box(op.cur.scope.size) : geo::Rectangle(op.cur.scope.size);
  return true;
}

// primitiveCylinder, primitiveCone, primitiveSphere and primitiveDisk.
bool PrimitiveRound(OpCall& op) {
  // The first argument (or two, for a sphere) counts sides; the rest set
  // the scope's size (radius: x and z, height: y).
  bool sphere = op.in.op == ir::OpKind::PrimitiveSphere;
  bool disk = op.in.op == ir::OpKind::PrimitiveDisk;
  double n = op.in.args.empty() ? 16 : op.Arg(0);
  double m = sphere && op.in.args.size() > 1 ? op.Arg(1) : 16;
  size_t sizes = sphere ? 2 : 1;
  double radius = op.in.args.size() > sizes ? op.Arg(sizes) : -1;
  double height = !sphere && !disk && op.in.args.size() > 2 ? op.Arg(2) : -1;
  if (!op.Check()) return false;
  if (!(n >= 3 && n <= 4096) || !(m >= 3 && m <= 4096)) {
    return op.FailGeometry(fmt::format("needs 3 to 4096 sides, not {}", n < 3 || n > 4096 ? n : m));
  }
  if (radius >= 0) {
    op.cur.scope.size.x = 2 * radius;
    (disk ? op.cur.scope.size.y : op.cur.scope.size.z) = 2 * radius;
    if (sphere) op.cur.scope.size.y = 2 * radius;
  }
  if (height >= 0) op.cur.scope.size.y = height;
  int sides = static_cast<int>(std::lround(n));
  op.cur.geom = op.in.op == ir::OpKind::PrimitiveCylinder ? geo::Cylinder(op.cur.scope.size, sides)
                : op.in.op == ir::OpKind::PrimitiveCone   ? geo::Cone(op.cur.scope.size, sides)
                : sphere ? geo::Sphere(op.cur.scope.size, sides, static_cast<int>(std::lround(m)))
                         : geo::Disk(op.cur.scope.size, sides);
  return true;
}

}  // namespace ops

}  // namespace sg::interp
