// comp: a shape into one shape per face, edge or vertex, by selectors; and
// the comp() function, which gives one value per face or edge.

#include <algorithm>
#include <cmath>

#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/polygons.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace ops {

// Classifies a face normal (in the parent scope's coordinates) for comp.
bool SelectorMatches(ir::Selector sel, int index, int face, const Vec3& n, geo::FaceTag tag) {
  using S = ir::Selector;
  constexpr double kTop = 0.70710678;
  bool top = n.y >= kTop, bottom = n.y <= -kTop;
  bool side = !top && !bottom;
  switch (sel) {
    case S::Top:
      return top;
    case S::Bottom:
      return bottom;
    case S::Side:
      return side;
    case S::Horizontal:
      return top || bottom;
    case S::Vertical:
      return std::fabs(n.y) < 0.1;
    case S::Front:
      return side && n.z >= std::fabs(n.x);
    case S::Back:
      return side && -n.z >= std::fabs(n.x);
    case S::Right:
      return side && n.x > std::fabs(n.z);
    case S::Left:
      return side && -n.x > std::fabs(n.z);
    case S::Inside:
      return tag == geo::FaceTag::Inside;
    case S::Border:
      return tag == geo::FaceTag::Border;
    case S::All:
      return true;
    case S::Index:
      return face == index;
    case S::Aslant:
      return n.y >= 0.1 && n.y < 0.995;
    case S::Nutant:
      return n.y <= -0.1 && n.y > -0.995;
    case S::Remainder:
    case S::Eave:
    case S::Ridge:
    case S::Hip:
    case S::Valley:
      // Edges only (CompEdgesOrVertices); no face is one.
      return false;
  }
  return false;
}

namespace {

bool IsEdgeSelector(ir::Selector s) {
  using S = ir::Selector;
  return s == S::Vertical || s == S::Horizontal || s == S::Eave || s == S::Ridge || s == S::Hip || s == S::Valley;
}

// An edge by its direction (world y of `dir`) and height: vertical, horizontal,
// eave (horizontal at the shape's bottom), ridge (horizontal at its top), hip
// and valley (sloped; splitgram does not tell the two apart).
bool EdgeMatches(ir::Selector sel, const Vec3& dir, double y, double low, double high) {
  using S = ir::Selector;
  double tol = 1e-6 * std::max(1.0, high - low);
  bool level = std::fabs(dir.y) < 0.1;
  switch (sel) {
    case S::Vertical:
      return std::fabs(dir.y) > 0.995;
    case S::Horizontal:
      return level;
    case S::Eave:
      return level && y <= low + tol;
    case S::Ridge:
      return level && y >= high - tol && high - low > tol;
    case S::Hip:
    case S::Valley:
      return !level && std::fabs(dir.y) <= 0.995;
    default:
      return false;
  }
}

// A face's own scope: x along its first edge, z along its normal, y = z x x,
// origin at the minimum corner of its bounds; `local` gets its vertices.
void FaceScope(const Scope& parent, const Vec3* pts, uint32_t n, Scope& scope, Geometry& local) {
  Vec3 nz = geo::PolygonNormal(pts, n);
  Vec3 nx;
  for (uint32_t i = 0; i < n; ++i) {
    Vec3 e = pts[(i + 1) % n] - pts[i];
    e = e - nz * geo::Dot(e, nz);
    if (geo::Length(e) > 1e-12) {
      nx = geo::Normalized(e);
      break;
    }
  }
  Vec3 ny = geo::Cross(nz, nx);
  scope.axis[0] = parent.DirToWorld(nx);
  scope.axis[1] = parent.DirToWorld(ny);
  scope.axis[2] = parent.DirToWorld(nz);
  scope.origin = parent.ToWorld(pts[0]);
  local.verts.clear();
  local.faces.clear();
  local.uvs.clear();
  Vec3 q[64];
  std::vector<Vec3> big;
  Vec3* dst = q;
  if (n > 64) {
    big.resize(n);
    dst = big.data();
  }
  for (uint32_t i = 0; i < n; ++i) {
    Vec3 d = pts[i] - pts[0];
    dst[i] = {geo::Dot(d, nx), geo::Dot(d, ny), geo::Dot(d, nz)};
  }
  local.AddFace(dst, n);
  geo::FitScope(scope, local);
}

// Gives the one face FaceScope made the tag, material and texture coordinates
// of the face it came from (its corners are the same, in the same order).
void CarryFaceLook(const Geometry& src, const geo::Face& from, Geometry& local) {
  if (local.faces.empty()) return;
  geo::Face& f = local.faces[0];
  f.tag = from.tag;
  f.material = from.material;
  const float* uv = src.FaceUvs(from);
  if (uv != nullptr && f.count == from.count) local.uvs.assign(uv, uv + 2 * static_cast<size_t>(from.count));
}

// comp(f): one shape per face, or one per selector that merges its faces.
void CompFaces(OpCall& op, const std::vector<int>& index) {
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  uint32_t nf = cur.geom.faces.size();
  std::vector<int> owner(nf, -1);
  std::vector<int> per_case(in.cases.size(), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    const geo::Face& face = cur.geom.faces[f];
    Vec3 n = geo::PolygonNormal(cur.geom.FaceVerts(face), face.count);
    Vec3 world = cur.scope.DirToWorld(n);
    for (size_t c = 0; c < in.cases.size(); ++c) {
      if (SelectorMatches(in.cases[c].selector, index[c], static_cast<int>(f), in.cases[c].world ? world : n,
                          face.tag)) {
        owner[f] = static_cast<int>(c);
        ++per_case[c];
        break;
      }
    }
  }
  // `selector = body`: one shape holding every face the selector took, in the
  // parent's scope orientation.
  for (size_t c = 0; c < in.cases.size(); ++c) {
    if (!in.cases[c].merged || per_case[c] == 0) continue;
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    for (uint32_t f = 0; f < nf; ++f) {
      if (owner[f] != static_cast<int>(c)) continue;
      const geo::Face& face = cur.geom.faces[f];
      child.geom.AddFaceFrom(cur.geom, face, cur.geom.FaceVerts(face), face.count);
    }
    geo::FitScope(child.scope, child.geom);
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_sel = &in.cases[c].name;
    op.AddChild(child, in.cases[c].body.get());
  }
  std::vector<int> seen(in.cases.size(), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    if (owner[f] < 0 || in.cases[owner[f]].merged) continue;
    const geo::Face& face = cur.geom.faces[f];
    ShapeState child = Successor(cur);
    FaceScope(cur.scope, cur.geom.FaceVerts(face), face.count, child.scope, child.geom);
    CarryFaceLook(cur.geom, face, child.geom);
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_index = seen[owner[f]]++;
    child.comp_total = per_case[owner[f]];
    child.comp_sel = &in.cases[owner[f]].name;
    op.AddChild(child, in.cases[owner[f]].body.get());
  }
}

// comp(e) and comp(v): one shape per edge or vertex, without geometry.
void CompEdgesOrVertices(OpCall& op, bool edges, const std::vector<int>& index) {
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  std::vector<geo::Element> elements = edges ? geo::Edges(cur.geom) : geo::Vertices(cur.geom);
  std::vector<int> owner(elements.size(), -1);
  std::vector<int> per_case(in.cases.size(), 0);
  // The shape's lowest and highest world y, for eave and ridge edges.
  auto [low, high] = geo::WorldHeightRange(cur.scope, cur.geom);
  for (size_t i = 0; i < elements.size(); ++i) {
    const geo::Element& el = elements[i];
    Vec3 world = cur.scope.DirToWorld(el.normal);
    geo::FaceTag tag = el.border ? geo::FaceTag::Border : geo::FaceTag::Inside;
    for (size_t c = 0; c < in.cases.size(); ++c) {
      const ir::SelectorCase& sc = in.cases[c];
      // An edge is vertical or horizontal by its direction, the rest by its normal.
      Vec3 dir = sc.world ? cur.scope.DirToWorld(el.x) : el.x;
      bool m = edges && IsEdgeSelector(sc.selector)
                   ? EdgeMatches(sc.selector, dir, cur.scope.ToWorld(el.origin).y, low, high)
                   : SelectorMatches(sc.selector, index[c], static_cast<int>(i), sc.world ? world : el.normal, tag);
      if (m) {
        owner[i] = static_cast<int>(c);
        ++per_case[c];
        break;
      }
    }
  }
  std::vector<int> seen(in.cases.size(), 0);
  for (size_t i = 0; i < elements.size(); ++i) {
    if (owner[i] < 0) continue;
    const geo::Element& el = elements[i];
    ShapeState child = Successor(cur);
    Vec3 z = el.normal, x = el.x;
    child.scope.axis[0] = cur.scope.DirToWorld(x);
    child.scope.axis[1] = cur.scope.DirToWorld(geo::Cross(z, x));
    child.scope.axis[2] = cur.scope.DirToWorld(z);
    child.scope.origin = cur.scope.ToWorld(el.origin);
    child.scope.size = {el.length, 0, 0};
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_index = seen[owner[i]]++;
    child.comp_total = per_case[owner[i]];
    child.comp_sel = &in.cases[owner[i]].name;
    op.AddChild(child, in.cases[owner[i]].body.get());
  }
}

// scatter(domain, n [, distribution [, centre, sigma]]) { Body }: KeywordsOf(Scatter)
}  // namespace

bool Comp(OpCall& op) {
  // Computed face indices (`inxe1+0= Body`) are evaluated for this shape first.
  std::vector<int> index;
  for (const ir::SelectorCase& sc : op.in.cases) {
    double i = sc.index_expr ? op.w.Num(*sc.index_expr, op.ctx) : sc.index;
    index.push_back(std::isfinite(i) && std::fabs(i) < 1e9 ? static_cast<int>(std::lround(i)) : -1);
  }
  if (!op.Check()) return false;
  if (op.in.args[0].keyword != 0) {
    CompEdgesOrVertices(op, op.in.args[0].keyword == 1, index);
  } else {
    CompFaces(op, index);
  }
  return true;
}

Value CompValues(Worker& w, const ir::Expr& e, EvalCtx& ctx) {
  const geo::Geometry& g = ctx.shape->geom;
  const geo::Scope& scope = ctx.shape->scope;
  std::vector<Vec3> normals;
  bool edges = e.index == 1;
  if (edges) {
    normals = geo::EdgeOutwardNormals(g);
  } else {
    for (const geo::Face& f : g.faces) normals.push_back(geo::PolygonNormal(g.FaceVerts(f), f.count));
  }
  std::vector<Value> out;
  for (size_t k = 0; k < normals.size(); ++k) {
    double v = 0;
    for (size_t i = 0; i + 1 < e.args.size(); i += 2) {
      int code = static_cast<int>(e.args[i]->constant.num);
      auto sel = static_cast<ir::Selector>(code / 2);
      Vec3 n = code % 2 ? scope.DirToWorld(normals[k]) : normals[k];
      bool m = edges && sel == ir::Selector::Side ? SelectorMatches(ir::Selector::Left, 0, 0, n, {}) ||
                                                        SelectorMatches(ir::Selector::Right, 0, 0, n, {})
                                                  : SelectorMatches(sel, 0, static_cast<int>(k), n, {});
      if (m) {
        v = w.Num(*e.args[i + 1], ctx);
        break;
      }
    }
    out.push_back(Value::Float(v));
  }
  return Value::MakeArray(ir::Type::Float, 1, std::move(out));
}

}  // namespace ops

}  // namespace sg::interp
