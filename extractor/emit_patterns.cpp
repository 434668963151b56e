// The builder's patterns: rows and grids that tile their parent as floating
// repeats (a tile's body, its split), rows of fixed count as repeat(), and
// interleaved rows: two 1-D patterns of one label along one axis, as many
// members at one step, the second half a step on (the beams of a hall turned
// alternately, found as two patterns because their turns differ), written as
// one floating repeat whose tile holds one of each, so a wider parent gets
// more pairs at the same spacing; as two patterns with their own margins they
// would grow apart.
#include "extractor/emit_builder.h"

namespace sg::extract::detail {

std::vector<ast::Element> Builder::TileBody(const Pattern& p, const Vec3& tile_start, const bool tiled[3],
                                            const double step[3], const Vec3& L, const Follower& follow,
                                            bool share_of_tile) {
  const Placement& f = p.first;
  Vec3 c = f.Centre();
  std::vector<ast::ExprPtr> t;
  bool along[3] = {false, false, false};
  for (int i = 0; i < p.dims; ++i) along[p.axis[i]] = true;
  std::array<ast::ExprPtr, 3> sizes;
  std::vector<ast::ExprPtr> other;
  if (follow.attach) {
    Follow(*follow.maps, L, BoxOf(f), f.origin, f.yaw, f.size, follow.stretch, along, other, sizes);
  } else {
    for (int k = 0; k < 3; ++k) {
      if (!along[k]) other.push_back(Num(f.origin[k]));
    }
  }
  size_t next = 0;
  for (int k = 0; k < 3; ++k) {
    if (!along[k]) {
      t.push_back(std::move(other[next++]));
      continue;
    }
    double o = f.origin[k] - tile_start[k];
    double tol = params_[ParamId::Ins] * step[k];
    // Near the middle: the offset from it is kept, so the tile of the
    // input's size places the instance exactly where it was (a sloped
    // strip 7 off the middle of a 28 tile is not centred).
    const double off_middle = c[k] - tile_start[k] - step[k] / 2;
    if (tiled[k] && share_of_tile) {
      // One of several in the tile: its middle keeps its share of the
      // tile, so the members stay evenly spaced when the tiles stretch.
      t.push_back(Offset(k, o, (c[k] - tile_start[k]) / step[k], step[k], false));
    } else if (tiled[k] && std::fabs(off_middle) <= tol) {
      const double back = c[k] - f.origin[k] - off_middle;
      t.push_back(Plus(Bin(ast::Op::Div, ScopeSize(k), Num(2)), -back));
    } else {
      t.push_back(Num(o));
    }
  }
  std::vector<ast::Element> body;
  Place(body, p.label, f.origin, f.yaw, f.size, std::move(t), std::move(sizes));
  return body;
}

bool Builder::TileSplit(int k, double length, double start, int count, double step, const std::string& step_attr,
                        std::vector<ast::Element> inner, ast::Element& out) {
  double rest = length - start - count * step;
  if (start < 0 || !TilesFit(length, count, step, params_[ParamId::Ins], Tiny())) return false;
  ast::Element split = Block("split", {kAxisName[k], "noAdjust"});
  ast::Part tile = Sized(ast::SizeKind::Floating, Name(step_attr), std::move(inner));
  if (Round(start) <= 0 && Round(rest) <= 0) {
    split.parts.push_back(std::move(tile));
    split.repeat = true;
  } else {
    if (Round(start) > 0) {
      std::vector<ast::Element> nil;
      nil.push_back(Nil());
      split.parts.push_back(Sized(ast::SizeKind::Absolute, Num(start), std::move(nil)));
    }
    ast::Part group;
    group.kind = ast::Part::Kind::Group;
    group.group.push_back(std::move(tile));
    split.parts.push_back(std::move(group));
    if (Round(rest) > 0) {
      std::vector<ast::Element> nil;
      nil.push_back(Nil());
      split.parts.push_back(Sized(ast::SizeKind::Absolute, Num(rest), std::move(nil)));
    }
  }
  out = std::move(split);
  return true;
}

bool Builder::Tiles(const Pattern& p, const Vec3& L, Vec3& start) const {
  if (p.dims == 1 && std::fabs(Round(p.yaw_step)) > 0) return false;
  const Vec3 c = p.first.Centre();
  for (int i = 0; i < p.dims; ++i) {
    const int a = p.axis[i];
    start[a] = std::clamp(c[a] - p.step[i] / 2, 0.0, std::max(0.0, L[a] - p.count[i] * p.step[i]));
    if (!TilesFit(L[a], p.count[i], p.step[i], params_[ParamId::Ins], Tiny())) return false;
  }
  return true;
}

ast::Element Builder::RepeatRow(const Pattern& p, const std::string& step_attr, const std::string& count_attr,
                                const Vec3& L, const Follower& follow) {
  int k = p.axis[0];
  Vec3 c = p.first.Centre();
  double start = c[k] - p.step[0] / 2;
  Vec3 tile_start;
  tile_start[k] = start;
  std::vector<ast::Element> push;
  // Its members are rigid along k (RuleDecl maps each): the first moves
  // with the map where it lies, and the step takes up the share of the
  // resize between the first two (two wings at the ends of a block move
  // apart with them).
  const Box6 first = BoxOf(p.first);
  double c0 = 0, ds = 0;
  if (follow.attach) {
    const AxisMap& m = (*follow.maps)[static_cast<size_t>(k)];
    c0 = RigidShare(m, first[k], first[3 + k], L[k]);
    if (p.count[0] > 1) ds = RigidShare(m, first[k] + p.step[0], first[3 + k] + p.step[0], L[k]) - c0;
  }
  ast::ExprPtr at = follow.attach ? Offset(k, start, c0, L[k], false) : Num(start);
  auto step_expr = [&]() -> ast::ExprPtr {
    const double d = std::round(ds * 1e4) / 1e4;
    if (d == 0) return Name(step_attr);
    auto grown = Bin(ast::Op::Sub, ScopeSize(k), Num(L[k]));
    if (d != 1) grown = Bin(ast::Op::Mul, std::move(grown), ShareNumber(d));
    return Bin(ast::Op::Add, Name(step_attr), std::move(grown));
  };
  if (!(at->kind == ast::ExprKind::Number && at->number == 0)) {
    std::vector<ast::ExprPtr> t;
    for (int a = 0; a < 3; ++a) t.push_back(a == k ? std::move(at) : Num(0));
    push.push_back(Op("t", std::move(t)));
  }
  std::vector<ast::ExprPtr> args;
  args.push_back(Name(kAxisName[k]));
  args.push_back(Name(count_attr));
  args.push_back(step_expr());
  if (std::fabs(Round(p.yaw_step)) > 0) {
    args.push_back(Num(0));
    args.push_back(Num(p.yaw_step));
    args.push_back(Num(0));
  }
  ast::Element rep = Op("repeat", std::move(args));
  rep.has_block = true;
  bool tiled[3] = {false, false, false};
  double step[3] = {0, 0, 0};
  rep.parts.push_back(Sized(ast::SizeKind::Absolute, Name(step_attr), TileBody(p, tile_start, tiled, step, L, follow)));
  push.push_back(std::move(rep));
  return Push(std::move(push));
}

void Builder::EmitPattern(const LabelRule& parent, const Pattern& p, const Follower& follow,
                          std::vector<ast::Element>& out) {
  const LabelRule& child = d_.rules[static_cast<size_t>(p.label)];
  std::string base = Snake(child.name);
  const Vec3& L = ScopeOf(parent);
  const char* what[3] = {"spacing along x", "spacing up (floor height)", "spacing along z"};
  std::string step_attr[2];
  for (int i = 0; i < p.dims; ++i) {
    step_attr[i] = AddAttr(base + "_spacing_" + kAxisName[p.axis[i]], p.step[i],
                           fmt::format("{} {} of the {} {} in {}", child.name, what[p.axis[i]], p.count[i],
                                       p.dims == 2 ? (i == 0 ? "columns" : "rows") : "instances", parent.name));
  }
  Vec3 tile_start;
  const bool tiles = Tiles(p, L, tile_start);
  bool tiled[3] = {false, false, false};
  double step[3] = {0, 0, 0};
  for (int i = 0; i < p.dims; ++i) {
    tiled[p.axis[i]] = true;
    step[p.axis[i]] = p.step[i];
  }
  if (tiles && p.dims == 1) {
    const int k = p.axis[0];
    ast::Element split;
    if (TileSplit(k, L[k], tile_start[k], p.count[0], p.step[0], step_attr[0],
                  TileBody(p, tile_start, tiled, step, L, follow), split)) {
      out.push_back(Push(Vec(std::move(split))));
      return;
    }
  } else if (tiles) {
    const int a = p.axis[0], b = p.axis[1];
    ast::Element inner, outer;
    // The inner split runs in a row tile, whose origin along a is the parent's.
    if (TileSplit(a, L[a], tile_start[a], p.count[0], p.step[0], step_attr[0],
                  TileBody(p, tile_start, tiled, step, L, follow), inner) &&
        TileSplit(b, L[b], tile_start[b], p.count[1], p.step[1], step_attr[1], Vec(std::move(inner)), outer)) {
      out.push_back(Push(Vec(std::move(outer))));
      return;
    }
  }
  if (p.dims == 2) {
    // Tiles do not fit: one repeat per row.
    const int b = p.axis[1];
    for (int row = 0; row < p.count[1]; ++row) {
      Pattern r = p;
      r.dims = 1;
      r.first.origin[b] += row * p.step[1];
      out.push_back(
          RepeatRow(r, step_attr[0], AddAttr(base + "_count", p.count[0], "instances per row", true), L, follow));
    }
    return;
  }
  std::string count_attr =
      AddAttr(base + "_count", p.count[0], fmt::format("number of {} in {}", child.name, parent.name), true);
  out.push_back(RepeatRow(p, step_attr[0], count_attr, L, follow));
}

std::vector<int> Builder::Partners(const LabelRule& r, const Vec3& L, std::vector<double>& start) const {
  const size_t n = r.patterns.size();
  std::vector<int> partner(n, -1);
  start.assign(n, 0);
  const double ins = params_[ParamId::Ins];
  // Rows that do not turn, as Tiles takes them (the step rounded as written).
  auto row = [&](const Pattern& p) { return p.dims == 1 && std::fabs(Round(p.yaw_step)) == 0 && p.count[0] >= 2; };
  for (size_t i = 0; i < n; ++i) {
    const Pattern& a = r.patterns[i];
    if (partner[i] >= 0 || !row(a)) continue;
    for (size_t j = i + 1; j < n; ++j) {
      const Pattern& b = r.patterns[j];
      if (partner[j] >= 0 || !row(b) || b.label != a.label || b.axis[0] != a.axis[0] || b.count[0] != a.count[0])
        continue;
      const int k = a.axis[0];
      const double s = a.step[0];
      if (std::fabs(b.step[0] - s) > ins * s) continue;
      const double ca = a.first.Centre()[k], cb = b.first.Centre()[k];
      if (std::fabs(std::fabs(cb - ca) - 0.5 * s) > ins * s) continue;
      // Each tile holds the lower member a quarter step in and the other
      // three quarters in.
      const double at = std::clamp(std::min(ca, cb) - 0.25 * s, 0.0, std::max(0.0, L[k] - a.count[0] * s));
      if (!TilesFit(L[k], a.count[0], s, ins, Tiny())) continue;
      partner[i] = static_cast<int>(j);
      partner[j] = static_cast<int>(i);
      start[i] = start[j] = at;
      break;
    }
  }
  return partner;
}

bool Builder::EmitPair(const LabelRule& parent, const Pattern& a, const Pattern& b, double start, const Follower& fa,
                       const Follower& fb, std::vector<ast::Element>& out) {
  const LabelRule& child = d_.rules[static_cast<size_t>(a.label)];
  const Vec3& L = ScopeOf(parent);
  const int k = a.axis[0];
  const std::string step_attr = AddAttr(
      Snake(child.name) + "_spacing_" + kAxisName[k], a.step[0],
      fmt::format("{} spacing along {} of the {} pairs in {}", child.name, kAxisName[k], a.count[0], parent.name));
  Vec3 tile_start;
  tile_start[k] = start;
  bool tiled[3] = {false, false, false};
  double step[3] = {0, 0, 0};
  tiled[k] = true;
  step[k] = a.step[0];
  std::vector<ast::Element> inner;
  inner.push_back(Push(TileBody(a, tile_start, tiled, step, L, fa, true)));
  inner.push_back(Push(TileBody(b, tile_start, tiled, step, L, fb, true)));
  ast::Element split;
  if (!TileSplit(k, L[k], start, a.count[0], a.step[0], step_attr, std::move(inner), split)) return false;
  out.push_back(Push(Vec(std::move(split))));
  return true;
}

}  // namespace sg::extract::detail
