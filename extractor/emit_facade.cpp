// The massing form's facades (issue #14): each face's cells as CGA splits,
// rows of equal cells as floating repeats whose steps lay every run as it
// was, leaf cells' parts placed in their scopes, and parts standing out
// before others pushed over a split of the rest. RunMassing (emit_massing.cpp)
// calls these per face.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "extractor/emit_builder.h"

namespace sg::extract::detail {

namespace {

// A step that lays runs of lengths L as round(L / step) tiles for every step
// in (lo, hi): the roundest number (a multiple of 1, 0.5, 0.1, 0.05 or 0.01,
// the one nearest the middle) in the middle half of that interval in counts
// (1 / step), as a person would write it; else the middle. Kept off the
// interval's ends, so that a longer span still gets the count the source's
// step gave it.
double RoundStep(double lo, double hi) {
  const double a = 1 / hi, b = 1 / lo, mid = 0.5 * (a + b), q = 0.25 * (b - a);
  const double from = 1 / (mid + q), to = 1 / (mid - q);
  for (double unit : {1.0, 0.5, 0.1, 0.05, 0.01}) {
    // The multiples of unit on either side of the middle: the nearer (in
    // counts) of those inside [from, to].
    double best = 0;
    for (double r : {std::floor(1 / mid / unit) * unit, std::ceil(1 / mid / unit) * unit}) {
      if (r > 0 && r >= from && r <= to && (best == 0 || std::fabs(1 / r - mid) < std::fabs(1 / best - mid))) best = r;
    }
    if (best > 0) return best;
  }
  return 1 / mid;
}

}  // namespace

// Is a wall cell covered by the face's walls (five points spread over it,
// off its diagonals, where a quad's two triangles meet)? Else it is an
// opening: a curtain wall's cells between fins, a recessed entrance.
bool Builder::Walled(const MassingFace& face, const FacadeCell& cell) const {
  const double fx[5] = {0.47, 0.13, 0.83, 0.21, 0.71}, fy[5] = {0.61, 0.29, 0.19, 0.87, 0.93};
  for (int i = 0; i < 5; ++i) {
    if (!face.Covers(cell.lo[0] + fx[i] * cell.Size(0), cell.lo[1] + fy[i] * cell.Size(1))) return false;
  }
  return true;
}

SurfaceLook Builder::WallLook(const MassingFace& face, const std::vector<int>& nodes) {
  const geo::Scope scope = FrameScope(face.frame);
  SurfaceLook look = LookOf(m_, seg_, d_, nodes, &scope, cut_eps_);
  if (look.material >= 0 && TexturePath(look.material).empty()) look.material = -1;
  return look;
}

bool Builder::NoOneLook(const SurfaceLook& look) {
  return look.found && !look.one_colour && (look.material < 0 || look.agreement < 0.99);
}

bool Builder::UnlikeWalls(const MassingFace& face) {
  return face.walls.size() >= 2 && NoOneLook(WallLook(face, face.walls));
}

bool Builder::AllWalled(const MassingFace& face, const FacadeCell& cell) const {
  if (cell.wall()) return Walled(face, cell);
  for (const FacadeCell& p : cell.parts) {
    if (!AllWalled(face, p)) return false;
  }
  return true;
}

std::vector<ast::Element> Builder::CellBody(const MassingFace& face, const FacadeCell& cell, int role) {
  std::vector<ast::Element> body;
  if (cell.wall()) {
    if (!wall_terminal_.empty() && Walled(face, cell)) return WallBody();
    body.push_back(Nil());
    return body;
  }
  if (cell.axis >= 0) {
    body.push_back(SplitOf(face, cell, role));
    return body;
  }
  if (OverlaidCell(face, cell, role, body)) return body;
  return PlaceItems(face, cell, cell.items);
}

// The face's items `items` placed in a leaf cell's scope, each pushed when
// there are several.
std::vector<ast::Element> Builder::PlaceItems(const MassingFace& face, const FacadeCell& cell,
                                              const std::vector<int>& items) {
  std::vector<std::vector<ast::Element>> placed = PlacedItems(face, cell, items);
  if (placed.size() == 1) return std::move(placed[0]);
  std::vector<ast::Element> body;
  for (std::vector<ast::Element>& one : placed) body.push_back(Push(std::move(one)));
  return body;
}

// Each of the face's items `items` placed in a leaf cell's scope.
std::vector<std::vector<ast::Element>> Builder::PlacedItems(const MassingFace& face, const FacadeCell& cell,
                                                            const std::vector<int>& items) {
  Frame f = face.frame;
  f.origin = face.frame.ToWorld({cell.lo[0], cell.lo[1], 0});
  const Vec3 scope{cell.Size(0), cell.Size(1), 0};
  std::vector<int> nodes;
  std::vector<geo::Bounds> boxes;
  for (int index : items) {
    const FacadeItem& item = face.items[static_cast<size_t>(index)];
    geo::Bounds box = NodeBox(item.node, f);
    // Cut to the cell (the face's rectangle clamps what crosses its edge).
    for (int k = 0; k < 2; ++k) {
      if (std::fabs(box.min[k]) <= cut_eps_) box.min[k] = 0;
      if (std::fabs(box.max[k] - scope[k]) <= cut_eps_) box.max[k] = scope[k];
    }
    nodes.push_back(item.node);
    boxes.push_back(box);
  }
  return PlaceIn(nodes, f, scope, boxes, 1);
}

namespace {

// How many depths of parts standing out OverlaidCell tries to lift off a cell.
constexpr size_t kMaxOverlayTiers = 8;

// A cell tree cut over a sub-rectangle, moved by (dx, dy) and its items
// renumbered through `index`.
void MoveCells(FacadeCell& c, double dx, double dy, const std::vector<int>& index) {
  c.lo[0] += dx;
  c.hi[0] += dx;
  c.lo[1] += dy;
  c.hi[1] += dy;
  for (int& i : c.items) i = index[static_cast<size_t>(i)];
  for (FacadeCell& p : c.parts) MoveCells(p, dx, dy, index);
}

}  // namespace

// A leaf whose parts no line separates because some stand out in front of
// the others across their cuts (a balcony's slab and railing before its door
// and the wall beside it, a column before a window): the parts standing out
// farthest (those out at least as far as the fewest depths that do) are
// pushed so that the cell is cut again without them, and the wall behind them is derived as wall. A CGA writer puts a
// balcony so: `[ BalconySlab ] split(x) { ... }`. A cell of parts that all
// stand out (the railing's side) before wall gets the wall behind them.
// False when neither holds or the face has no wall there.
bool Builder::OverlaidCell(const MassingFace& face, const FacadeCell& cell, int role, std::vector<ast::Element>& body) {
  if (wall_terminal_.empty()) return false;
  // The parts standing out, farthest first.
  std::vector<std::pair<double, int>> out;
  for (int index : cell.items) {
    const geo::Bounds b = NodeBox(face.items[static_cast<size_t>(index)].node, face.frame);
    // Out of the wall for the most part (a capital sunk a little into it).
    if (b.max.z > cut_eps_ && b.min.z + b.max.z > 0) out.push_back({-Round(b.max.z), index});
  }
  if (out.empty()) return false;
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  auto push_front = [&](const std::vector<int>& front) {
    for (std::vector<ast::Element>& one : PlacedItems(face, cell, front)) body.push_back(Push(std::move(one)));
  };
  // The parts standing out at least as far as each depth in turn, nearest
  // the front first (a few depths at most: the cuts are tried that often).
  std::vector<size_t> tiers;
  for (size_t k = 1; k <= out.size(); ++k) {
    if (k == out.size() || out[k].first != out[k - 1].first) tiers.push_back(k);
  }
  if (tiers.size() > kMaxOverlayTiers) tiers.resize(kMaxOverlayTiers);
  for (size_t k : tiers) {
    if (k >= cell.items.size()) break;
    std::vector<int> front, rest;
    for (size_t i = 0; i < k; ++i) front.push_back(out[i].second);
    for (int index : cell.items) {
      if (std::find(front.begin(), front.end(), index) == front.end()) rest.push_back(index);
    }
    std::vector<FacadeItem> sub;
    for (int index : rest) {
      FacadeItem item = face.items[static_cast<size_t>(index)];
      for (int a = 0; a < 2; ++a) {
        item.lo[a] = std::max(0.0, item.lo[a] - cell.lo[a]);
        item.hi[a] = std::min(cell.Size(a), item.hi[a] - cell.lo[a]);
      }
      sub.push_back(item);
    }
    FacadeCell behind = SplitFacade(sub, cell.Size(0), cell.Size(1), cut_eps_, 1);
    if (behind.axis < 0) continue;
    MoveCells(behind, cell.lo[0], cell.lo[1], rest);
    bool walled = false;
    ForEachCell(behind, [&](const FacadeCell& c) { walled |= c.wall() && Walled(face, c); });
    if (!walled) continue;
    push_front(front);
    body.push_back(SplitOf(face, behind, role));
    return true;
  }
  if (out.size() < cell.items.size() || !Walled(face, cell)) return false;
  std::vector<int> front;
  for (const auto& [depth, index] : out) front.push_back(index);
  push_front(front);
  for (ast::Element& e : WallBody()) body.push_back(std::move(e));
  return true;
}

// A wall cell's body: the face's wall terminal, or NIL for a face with none.
std::vector<ast::Element> Builder::WallBody() const {
  std::vector<ast::Element> body;
  body.push_back(wall_terminal_.empty() ? Nil() : Successor(wall_terminal_, !look_key_.count(wall_terminal_)));
  return body;
}

// A cell's rule named by its role: parts with wall between them along x are
// a row (of bays or windows), along y a column (sill, window, head); parts
// with no wall between them (frame, pane, frame) are a window.
std::string Builder::RoleName(const FacadeCell& cell) const {
  bool walls = false;
  for (const FacadeCell& p : cell.parts) walls |= p.wall();
  if (!walls) return "Window";
  return cell.axis == 0 ? "Row" : "Column";
}

// A content cell that recurs (same signature elsewhere) is a rule of its own.
std::vector<ast::Element> Builder::SharedCell(const MassingFace& face, const FacadeCell& cell, int role,
                                              const std::string& base) {
  if (cell.axis < 0 || (cell_uses_[cell.signature] < 2 && base.empty())) return CellBody(face, cell, role);
  auto it = cell_rule_.find(cell.signature);
  std::string name;
  if (it != cell_rule_.end()) {
    name = it->second;
  } else {
    name = NewRuleName(base.empty() ? RoleName(cell) : base);
    cell_rule_[cell.signature] = name;
    std::vector<ast::Element> body = CellBody(face, cell, role);
    rules_.push_back(Rule(name, std::move(body)));
  }
  std::vector<ast::Element> call;
  call.push_back(Successor(name));
  return call;
}

// One tile of a run: the cell with its share of the wall on each side,
// `split(axis) { ~before : Wall | size : Cell | ~after : Wall }`.
std::vector<ast::Element> Builder::TileOf(const MassingFace& face, const FacadeCell& split, const FacadeRun& run, int role) {
  if (run.span > 1) return PeriodTile(face, split, run);
  const FacadeCell& cell = split.parts[run.first];
  const int k = split.axis;
  const double w = cell.Size(k), before = run.offset, after = run.step - w - run.offset;
  const std::string inner = role == kFacade ? "Floor" : k == 0 ? "Window" : "";
  std::vector<ast::Element> body = SharedCell(face, cell, kInner, Round(before) > 0 || Round(after) > 0 ? "" : inner);
  if (Round(before) <= 0 && Round(after) <= 0) return body;
  ast::Element e = Block("split", {kAxisName[k]});
  // The walls float in the ratio they had (the first is 1): a tile shared by
  // spans of other lengths stretches them alike.
  const double unit = Round(before) > 0 ? before : after;
  if (Round(before) > 0) e.parts.push_back(Sized(ast::SizeKind::Floating, Num(1), WallBody()));
  e.parts.push_back(Sized(ast::SizeKind::Absolute, Num(w), std::move(body)));
  if (Round(after) > 0) e.parts.push_back(Sized(ast::SizeKind::Floating, Num(RoundRatio(after / unit)), WallBody()));
  std::vector<ast::Element> out;
  out.push_back(std::move(e));
  return out;
}

// One tile of a period run: its share of the wall on each side floating in
// the ratio they had, its parts at their sizes between; flush, its walls
// float in their ratio (with none, its largest part).
std::vector<ast::Element> Builder::PeriodTile(const MassingFace& face, const FacadeCell& split, const FacadeRun& run) {
  const int k = split.axis;
  const size_t end = run.first + run.span;
  const double w = RunWidth(split, run);
  const double before = run.offset, after = run.step - w - run.offset;
  const bool flush = Round(before) <= 0 && Round(after) <= 0;
  double unit = Round(before) > 0 ? before : after;
  bool inner_wall = false;
  size_t largest = run.first;
  for (size_t i = run.first; i < end; ++i) {
    const FacadeCell& p = split.parts[i];
    if (p.wall() && !inner_wall && flush) unit = p.Size(k);
    inner_wall |= p.wall();
    if (p.Size(k) > split.parts[largest].Size(k)) largest = i;
  }
  ast::Element e = Block("split", {kAxisName[k]});
  if (Round(before) > 0) e.parts.push_back(Sized(ast::SizeKind::Floating, Num(1), WallBody()));
  for (size_t i = run.first; i < end; ++i) {
    const FacadeCell& p = split.parts[i];
    const bool floats = flush && (inner_wall ? p.wall() : i == largest);
    ast::ExprPtr size = Num(floats && p.wall() ? RoundRatio(p.Size(k) / unit) : p.Size(k));
    e.parts.push_back(Sized(floats ? ast::SizeKind::Floating : ast::SizeKind::Absolute, std::move(size),
                            p.wall() ? WallBody() : SharedCell(face, p, kInner, "")));
  }
  if (Round(after) > 0) e.parts.push_back(Sized(ast::SizeKind::Floating, Num(RoundRatio(after / unit)), WallBody()));
  std::vector<ast::Element> out;
  out.push_back(std::move(e));
  return out;
}

// A wall ratio in steps of a thousandth (tiles of spans that differ by a
// rounding are one).
double Builder::RoundRatio(double r) const { return std::round(r * 1000) / 1000; }

// Tiles alike: one axis, one cell, the cell flush, centred or with its walls
// in one ratio; their spans may differ (the walls float).
std::string Builder::TileKey(const FacadeCell& split, const FacadeRun& run) const {
  if (run.span > 1) {
    // A period: its walls' ratio and its parts, each by its signature (their
    // sizes are in them).
    const double w = RunWidth(split, run);
    const double before = run.offset, after = run.step - w - run.offset;
    std::string key = fmt::format("P{}|{}|{}|", split.axis, Round(before) > 0,
                                  Round(after) > 0 ? RoundRatio(after / (Round(before) > 0 ? before : after)) : 0);
    for (size_t i = run.first; i < run.first + run.span; ++i) key += split.parts[i].signature + "|";
    return key;
  }
  const FacadeCell& cell = split.parts[run.first];
  const double w = cell.Size(split.axis), before = run.offset, after = run.step - w - run.offset;
  std::string layout = Round(before) <= 0 && Round(after) <= 0 ? "flush"
                       : Round(before) <= 0                    ? "start"
                       : Round(after) <= 0                     ? "end"
                                                               : fmt::format("{}", RoundRatio(after / before));
  std::string key = fmt::format("T{}|{}|", split.axis, layout) + cell.signature;
  auto split_by_step = tile_split_.find(key);
  if (split_by_step != tile_split_.end()) key += fmt::format("|{}", Round(run.step));
  return key;
}

// Each tile's step: one that lays every run of it as many times as it had at
// its span (round(L / step) = n for each): the step measured where every run
// has it, else a round number well inside that interval (RoundStep). Tiles
// whose runs allow no common step are keyed by their step.
void Builder::TileSteps(const FacadeCell* trees, size_t count) {
  // Every split's runs, found once; the second pass keys them again.
  std::vector<std::pair<const FacadeCell*, FacadeRun>> runs;
  for (size_t t = 0; t < count; ++t) {
    ForEachCell(trees[t], [&](const FacadeCell& c) {
      if (c.axis < 0) return;
      for (const FacadeRun& run : FindRuns(c, cut_eps_, 2)) runs.push_back({&c, run});
    });
  }
  using Runs = std::vector<std::pair<double, size_t>>;  // (length, count)
  // The step for runs of a tile, or 0 when none lays them all.
  auto step_of = [&](const Runs& obs) {
    double lo = 0, hi = 1e300;
    for (const auto& [length, n] : obs) {
      lo = std::max(lo, length / (static_cast<double>(n) + 0.5));
      hi = std::min(hi, length / (static_cast<double>(n) - 0.5));
    }
    if (lo >= hi) return 0.0;
    const double measured = obs[0].first / static_cast<double>(obs[0].second);
    bool one_step = true;
    for (const auto& [length, n] : obs) {
      one_step = one_step && Round(length / static_cast<double>(n)) == Round(measured);
    }
    return one_step ? measured : RoundStep(lo, hi);
  };
  std::map<std::string, Runs> seen;
  for (int pass = 0; pass < 2; ++pass) {
    seen.clear();
    for (const auto& [cell, run] : runs) seen[TileKey(*cell, run)].push_back({run.end - run.start, run.count});
    bool split = false;
    for (const auto& [key, obs] : seen) {
      if (const double step = step_of(obs); step > 0) {
        tile_step_[key] = step;
      } else {
        tile_split_.insert(key);
        split = true;
      }
    }
    if (!split) break;
  }
  // Bays of several tiles (a storey's windows, the ground floor's beside the
  // door) take one step where one lays all their runs: one bay_width, as the
  // source would have it.
  Runs bays;
  std::vector<std::string> bay_keys;
  for (const auto& [key, obs] : seen) {
    if (key.rfind("T0|", 0) != 0 || !tile_step_.count(key)) continue;
    bay_keys.push_back(key);
    bays.insert(bays.end(), obs.begin(), obs.end());
  }
  if (bay_keys.size() < 2) return;
  if (const double step = step_of(bays); step > 0) {
    for (const std::string& key : bay_keys) tile_step_[key] = step;
  }
}

// `{ ~step : Tile }*` for a run: the tile rule shared by equal runs.
ast::Part Builder::RunGroup(const MassingFace& face, const FacadeCell& split, const FacadeRun& run, int role) {
  const int k = split.axis;
  const bool floors = role == kFacade && k == 1;
  const std::string key = TileKey(split, run);
  const auto nominal = tile_step_.find(key);
  const double value = nominal != tile_step_.end() ? nominal->second : run.step;
  const char* attr = floors ? "floor_height" : k == 0 ? "bay_width" : "row_height";
  const char* about = floors   ? "height of a storey (a repeat: a taller facade gets more)"
                      : k == 0 ? "width of a bay (a repeat: a wider facade gets more)"
                               : "height of a row (a repeat)";
  // A storey of several parts (a band of windows and its ledge) is still a
  // storey.
  if (run.span > 1 && !floors) {
    attr = k == 0 ? "unit_width" : "unit_height";
    about = k == 0 ? "width of a unit of several parts (a repeat: a wider facade gets more)"
                   : "height of a unit of several parts (a repeat: a taller facade gets more)";
  }
  const std::string step = AddAttr(attr, value, about);
  ast::Part tile = Sized(ast::SizeKind::Floating, Name(step), {});
  const std::string tile_rule = floors ? "Floor" : run.span > 1 ? "Unit" : k == 0 ? "Bay" : "Row";
  std::vector<ast::Element> body = TileOf(face, split, run, role);
  const bool call = body.size() == 1 && body[0].kind == ast::ElementKind::Call && body[0].args.empty() &&
                    !body[0].has_block && !body[0].leaf;
  if (!call) {
    const std::string sig = key;
    auto it = cell_rule_.find(sig);
    std::string name;
    if (it != cell_rule_.end()) {
      name = it->second;
    } else {
      name = NewRuleName(tile_rule);
      cell_rule_[sig] = name;
      rules_.push_back(Rule(name, std::move(body)));
    }
    body.clear();
    body.push_back(Successor(name));
  }
  tile.body = Seq(std::move(body));
  ast::Part group;
  group.kind = ast::Part::Kind::Group;
  group.group.push_back(std::move(tile));
  return group;
}

ast::Element Builder::SplitOf(const MassingFace& face, const FacadeCell& cell, int role) {
  const int k = cell.axis;
  const bool imposed = role == kFacade && k == 1 && floors_imposed_[static_cast<size_t>(face.index)];
  std::vector<FacadeRun> runs = FindRuns(cell, cut_eps_, imposed ? 1 : 2);
  // Of a face cut along storey lines, the storeys above its first band.
  if (imposed) {
    std::vector<FacadeRun> upper;
    for (const FacadeRun& r : runs) {
      if (r.first > 0 && r.Last() + 1 == cell.parts.size()) upper.push_back(r);
    }
    runs = std::move(upper);
  }
  std::sort(runs.begin(), runs.end(), [](const FacadeRun& a, const FacadeRun& b) { return a.first < b.first; });
  ast::Element e = Block("split", {kAxisName[k]});
  // The parts that float where nothing repeats: the walls, but an opening
  // (a wall cell the face does not cover) only where no part with something
  // in it is wider: a tower's panel beside the gap of its chamfered corner
  // stretches, the gap keeps its width (and the corner part beyond it stays
  // against the panel); a curtain wall's openings between its fins float.
  size_t largest = 0;
  double widest_item = 0;
  for (size_t i = 0; i < cell.parts.size(); ++i) {
    if (!cell.parts[i].wall()) widest_item = std::max(widest_item, cell.parts[i].Size(k));
    if (cell.parts[i].Size(k) > cell.parts[largest].Size(k)) largest = i;
  }
  std::vector<char> float_wall(cell.parts.size(), 0);
  bool any_float = false;
  for (size_t i = 0; i < cell.parts.size(); ++i) {
    const FacadeCell& p = cell.parts[i];
    float_wall[i] = p.wall() && (Walled(face, p) || p.Size(k) >= widest_item - cut_eps_);
    any_float |= float_wall[i] != 0;
  }
  // The repeats first, then the fixed parts between them: a repeat's attrs
  // take the plain names (`bay_width` for a storey's bays, not for the
  // ground floor's shop windows beside them).
  std::vector<ast::Part> repeats;
  for (const FacadeRun& run : runs) {
    if (runs.size() == 1) {
      // One run: its repeat is a group of this split, between fixed parts.
      repeats.push_back(RunGroup(face, cell, run, role));
    } else {
      // Several: each is a floating part that repeats its tiles.
      const std::string sig =
          fmt::format("R{}|{}|{}|", run.count, Round(run.step), Round(run.offset)) + TileKey(cell, run);
      auto it = cell_rule_.find(sig);
      std::string name;
      if (it != cell_rule_.end()) {
        name = it->second;
      } else {
        name = NewRuleName(k == 0 ? "Bays" : "Rows");
        cell_rule_[sig] = name;
        ast::Element inner = Block("split", {kAxisName[k]});
        inner.parts.push_back(RunGroup(face, cell, run, role));
        std::vector<ast::Element> body;
        body.push_back(std::move(inner));
        rules_.push_back(Rule(name, std::move(body)));
      }
      std::vector<ast::Element> call;
      call.push_back(Successor(name));
      repeats.push_back(Sized(ast::SizeKind::Floating, Num(run.end - run.start), std::move(call)));
    }
  }
  size_t next = 0;  // the next run
  for (size_t i = 0; i < cell.parts.size(); ++i) {
    const FacadeCell& p = cell.parts[i];
    if (next < runs.size() && i == runs[next].first) {
      e.parts.push_back(std::move(repeats[next]));
      i = runs[next++].Last();
      continue;
    }
    double lo = p.lo[k], hi = p.hi[k];
    for (const FacadeRun& r : runs) {
      const size_t last = r.Last();
      if (i + 1 == r.first) hi = std::min(hi, r.start);
      if (i == last + 1) lo = std::max(lo, r.end);
    }
    if (Round(hi - lo) <= 0) continue;
    // Fixed parts beside a repeat; with none, the walls float (else the
    // largest part), so the split fills any size.
    const bool floats = runs.empty() && (any_float ? float_wall[i] != 0 : i == largest);
    ast::ExprPtr size = Num(hi - lo);
    if (role == kFacade && k == 1 && !runs.empty() && i < runs[0].first && i == 0 && !p.wall()) {
      size = Name(AddAttr("ground_floor_height", hi - lo, "height of the ground floor"));
    }
    std::string base;
    if (!p.wall() && role == kFacade && k == 1) base = i == 0 ? "GroundFloor" : "Band";
    e.parts.push_back(Sized(floats ? ast::SizeKind::Floating : ast::SizeKind::Absolute, std::move(size),
                            p.wall() ? CellBody(face, p, role) : SharedCell(face, p, kInner, base)));
  }
  return e;
}

}  // namespace sg::extract::detail
