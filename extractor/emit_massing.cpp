// The massing form of an extracted grammar (issue #14): the footprint is the
// start lot, extruded to the eave; comp(f) gives each side a facade rule
// whose body is the face cut into splits (facade.h), rows of equal cells
// written as floating repeats (the cells' rules: emit_facade.cpp); the roof
// is the operation FindMassing matched;
// the parts neither a face nor the roof took are placed in the mass's scope,
// following its scope as the placement form's children do (attach.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "extractor/emit_builder.h"
#include "extractor/emit_rules.h"

namespace sg::extract::detail {

namespace {

std::vector<int> Closure(const Discovery& d, std::vector<int> labels) {
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  std::set<int> seen(labels.begin(), labels.end());
  for (size_t i = 0; i < labels.size(); ++i) {
    const LabelRule& r = d.rules[static_cast<size_t>(labels[i])];
    std::vector<int> next;
    for (const Placement& s : r.singles) next.push_back(d.nodes[static_cast<size_t>(s.node)].label);
    for (const Pattern& p : r.patterns) next.push_back(p.label);
    for (int l : next) {
      if (l >= 0 && seen.insert(l).second) labels.push_back(l);
    }
  }
  std::sort(labels.begin(), labels.end());
  return labels;
}

}  // namespace

std::string Builder::NewRuleName(const std::string& base) {
  std::string name = base;
  for (int i = 2; rule_names_.count(name); ++i) name = base + std::to_string(i);
  rule_names_.insert(name);
  return name;
}

ast::Decl Builder::Rule(const std::string& name, std::vector<ast::Element> body) {
  ast::Decl d;
  d.kind = ast::DeclKind::Rule;
  d.name = name;
  if (body.empty()) body.push_back(Nil());
  d.body = Seq(std::move(body));
  return d;
}

geo::Bounds Builder::NodeBox(int node, const Frame& f) const {
  return PartBounds(m_, seg_.components[static_cast<size_t>(d_.nodes[static_cast<size_t>(node)].component)], f);
}

// Nodes placed in a scope of size `scope` whose frame is `parent`, `boxes`
// their bounds in it: each follows the scope's maps (attach.h), so what
// touched still touches when the scope is resized; those `large` of a span or
// more stretch along it (a cell's items only where they span it: a window
// keeps its width in a wider bay). One element list per node.
std::vector<std::vector<ast::Element>> Builder::PlaceIn(const std::vector<int>& nodes, const Frame& parent,
                                                        const Vec3& scope, const std::vector<geo::Bounds>& boxes,
                                                        double large) {
  std::vector<Box6> box;
  std::vector<double> yaw;
  std::vector<Axes> can, tiled(nodes.size(), Axes{false, false, false}), stretch;
  for (size_t i = 0; i < nodes.size(); ++i) {
    yaw.push_back(WrapDegrees(d_.nodes[static_cast<size_t>(nodes[i])].frame.yaw - parent.yaw));
    box.push_back({boxes[i].min.x, boxes[i].min.y, boxes[i].min.z, boxes[i].max.x, boxes[i].max.y, boxes[i].max.z});
    can.push_back({OwnAxis(yaw[i], 0, kStretchTurn) >= 0, true, OwnAxis(yaw[i], 2, kStretchTurn) >= 0});
  }
  const std::array<AxisMap, 3> maps = AxisMaps(box, can, tiled, scope, Tiny(), large, stretch);
  std::vector<std::vector<ast::Element>> out(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = d_.nodes[static_cast<size_t>(nodes[i])];
    const Vec3 o = parent.ToLocal(n.frame.origin);
    std::vector<ast::ExprPtr> t;
    std::array<ast::ExprPtr, 3> sizes;
    Follow(maps, scope, box[i], o, yaw[i], n.frame.size, stretch[i], nullptr, t, sizes);
    Place(out[i], n.label, o, yaw[i], n.frame.size, std::move(t), std::move(sizes));
  }
  return out;
}

// The faces' parts of comp(f), written one per face index (`k : Facade2`,
// the bottom is face 0) until equal rules are merged: then `side` for the
// body most faces have, after the faces that differ from it (comp(f) gives a
// face to the first selector that takes it, as CGA's does), each under its
// side's selector (front, right, back, left) where that side's faces are
// alike, else under its index (an L block's two fronts).
void Builder::GroupFaces(const std::vector<MassingFace>& faces, ast::Element& comp) const {
  std::vector<ast::Part> parts = std::move(comp.parts);
  comp.parts.clear();
  // Each face's body, taken before any part moves to comp.
  std::vector<std::string> keys;
  for (size_t i = 0; i < faces.size(); ++i) {
    const ast::Element& e = parts[i].body->elements.front();
    keys.push_back(fmt::format("{}|{}|{}", static_cast<int>(e.kind), e.name, e.leaf));
  }
  auto key = [&](size_t i) -> const std::string& { return keys[i]; };
  auto as = [&](size_t i, ast::ExprPtr selector) {
    parts[i].key = std::move(selector);
    comp.parts.push_back(std::move(parts[i]));
  };
  // The most common body (the first face's on a tie) goes to `side`; with
  // every face its own, none does.
  size_t common = faces.size();
  int most = 1;
  for (size_t i = 0; i < faces.size(); ++i) {
    int n = 0;
    for (size_t j = 0; j < faces.size(); ++j) n += keys[j] == keys[i];
    if (n > most) most = n, common = i;
  }
  const std::string common_key = common < faces.size() ? key(common) : std::string();
  for (int side = 0; side < 4; ++side) {
    std::vector<size_t> of;
    for (size_t i = 0; i < faces.size(); ++i) {
      if (static_cast<int>(faces[i].side) == side && key(i) != common_key) of.push_back(i);
    }
    if (of.empty()) continue;
    bool whole = true;  // every face of this side is here, with one body
    for (size_t i = 0; i < faces.size(); ++i) {
      if (static_cast<int>(faces[i].side) == side) whole &= key(i) == key(of[0]);
    }
    if (whole) {
      as(of[0], Name(kSideName[side]));
    } else {
      for (size_t i : of) as(i, Num(faces[i].index + 1));
    }
  }
  if (common < faces.size()) as(common, Name("side"));
  for (size_t i = faces.size(); i < parts.size(); ++i) comp.parts.push_back(std::move(parts[i]));
}

// The faces cut into splits (face_of: the massing's faces, whose walls may
// become parts).
std::vector<FacadeCell> Builder::CutFaces(std::vector<MassingFace>& face_of) {
  const size_t faces = face_of.size();
  std::vector<FacadeCell> trees(faces);
  for (size_t i = 0; i < faces; ++i) {
    MassingFace& f = face_of[i];
    trees[i] = SplitFacade(f.items, f.frame.size.x, f.frame.size.y, cut_eps_, 1);
    // A face whose walls leave openings in the cells between its parts (a
    // curtain wall of panes and spandrels) has no background: its walls are
    // parts like the others, cut into the splits. So has a face of several
    // walls that no one colour or projected texture shows as they were (two
    // storeys textured apart): each is its own part, not the whole face one
    // asset of its own.
    if (!f.walls.empty() && f.shared_walls.empty() && (!AllWalled(f, trees[i]) || UnlikeWalls(f))) {
      for (int n : f.walls) {
        const geo::Bounds b = NodeBox(n, f.frame);
        FacadeItem item;
        item.node = n;
        item.label = d_.nodes[static_cast<size_t>(n)].label;
        item.lo[0] = std::max(0.0, b.min.x);
        item.hi[0] = std::min(f.frame.size.x, b.max.x);
        item.lo[1] = std::max(0.0, b.min.y);
        item.hi[1] = std::min(f.frame.size.y, b.max.y);
        f.items.push_back(item);
      }
      f.walls.clear();
      f.wall_triangles.clear();
      f.wall_label = -1;
      trees[i] = SplitFacade(f.items, f.frame.size.x, f.frame.size.y, cut_eps_, 1);
    }
  }
  return trees;
}

// The labels placed (the faces' parts as cut, and the residual) and those
// their rules place in turn, with their assets and rule names.
std::vector<int> Builder::PlacedLabels(const Massing& ms, const std::vector<MassingFace>& face_of) {
  std::vector<int> used;
  for (const MassingFace& f : face_of) {
    for (const FacadeItem& it : f.items) used.push_back(d_.nodes[static_cast<size_t>(it.node)].label);
  }
  for (int n : ms.residual) used.push_back(d_.nodes[static_cast<size_t>(n)].label);
  std::vector<int> labels = Closure(d_, used);
  MakeAssets(labels);
  for (int l : labels) rule_names_.insert(d_.rules[static_cast<size_t>(l)].name);
  for (const char* n : {"Lot", "Mass", "Roof"}) rule_names_.insert(n);
  return labels;
}

// Storey lines from the face with the longest run of storeys; a face with
// none (its ground floor differs and one storey is above it) is cut along
// them, and its storeys above the ground floor are a run even when one.
void Builder::ImposeStoreys(const std::vector<MassingFace>& face_of, std::vector<FacadeCell>& trees) {
  const size_t faces = face_of.size();
  std::vector<double> floor_lines;
  size_t most = 1;
  for (const FacadeCell& t : trees) {
    if (t.axis != 1) continue;
    for (const FacadeRun& r : FindRuns(t, cut_eps_, 2)) {
      if (r.count <= most || r.span > 1) continue;  // a period's lines are not storeys
      most = r.count;
      floor_lines.clear();
      for (size_t k = 0; k <= r.count; ++k) floor_lines.push_back(r.start + static_cast<double>(k) * r.step);
    }
  }
  floors_imposed_.assign(faces, 0);
  for (size_t i = 0; i < faces; ++i) {
    if (floor_lines.empty()) continue;
    bool has_run = false;
    if (trees[i].axis == 1) has_run = !FindRuns(trees[i], cut_eps_, 2).empty();
    if (has_run || trees[i].wall()) continue;
    bool along_lines = false;
    const MassingFace& f = face_of[i];
    FacadeCell again = SplitFacade(f.items, f.frame.size.x, f.frame.size.y, cut_eps_, 1, &floor_lines, &along_lines);
    if (along_lines) {
      trees[i] = std::move(again);
      floors_imposed_[i] = 1;
    }
  }
}

// Facades: one rule per distinct face (its cuts and its wall), each face's
// part of the mass's comp(f) in `comp`.
void Builder::FacadeRules(const std::vector<MassingFace>& face_of, const std::vector<FacadeCell>& trees,
                          ast::Element& comp) {
  const size_t faces = face_of.size();
  // Faces of one cut, wall and projection (within a thousandth of its size:
  // a round tower's faces measure their texture's offset apart by 1e-4) are
  // one facade rule.
  struct FacadeKey {
    std::string cut;
    const SurfaceLook* look = nullptr;
    std::string name;
  };
  std::vector<SurfaceLook> looks(faces);
  std::vector<FacadeKey> facade_rule;
  auto same_projection = [](const SurfaceLook& a, const SurfaceLook& b) {
    if ((a.material >= 0) != (b.material >= 0)) return false;
    if (a.material < 0) return true;
    const double tu = 1e-3 * std::fabs(a.width), tv = 1e-3 * std::fabs(a.height);
    return a.material == b.material && std::fabs(a.width - b.width) <= tu && std::fabs(a.off_u - b.off_u) <= tu &&
           std::fabs(a.height - b.height) <= tv && std::fabs(a.off_v - b.off_v) <= tv;
  };
  const char* facade_base[4] = {"Facade", "SideFacade", "BackFacade", "SideFacade"};
  std::vector<std::vector<ast::Element>> face_body(faces);
  for (size_t i = 0; i < faces; ++i) {
    const MassingFace& f = face_of[i];
    const char* base = facade_base[static_cast<int>(f.side)];
    wall_terminal_ = f.wall_label >= 0 ? NameBase(d_.rules[static_cast<size_t>(f.wall_label)].name) : "";
    // The wall's look: its colour, and a texture projected over the face.
    std::vector<int> wall_nodes = f.walls;
    wall_nodes.insert(wall_nodes.end(), f.shared_walls.begin(), f.shared_walls.end());
    SurfaceLook& look = looks[i];
    look = WallLook(f, wall_nodes);
    std::vector<ast::Element>& body = face_body[i];
    if (trees[i].wall() && NoOneLook(look)) {
      // A whole-wall face that neither one colour nor one projected texture
      // shows as it was: the wall's own triangles, with their materials and
      // texture coordinates, as an asset the face stretches.
      body.push_back(Successor(WallAsset(base, f.frame, look.triangles)));
      continue;
    }
    wall_terminal_ = Looked(wall_terminal_, look);
    if (!trees[i].wall() || !wall_terminal_.empty()) {
      const std::string key = trees[i].signature + "/" + wall_terminal_;
      auto it = std::find_if(facade_rule.begin(), facade_rule.end(), [&](const FacadeKey& k) {
        return k.cut == key && same_projection(*k.look, look);
      });
      std::string name;
      if (it != facade_rule.end()) {
        name = it->name;
      } else {
        name = NewRuleName(base);
        facade_rule.push_back({key, &look, name});
        std::vector<ast::Element> cells = CellBody(f, trees[i], kFacade);
        if (look.material >= 0) cells.insert(cells.begin(), Projection(look));
        rules_.push_back(Rule(name, std::move(cells)));
      }
      body.push_back(Successor(name));
    } else {
      body.push_back(Nil());
    }
  }
  for (size_t i = 0; i < faces; ++i) {
    comp.parts.push_back(Sized(ast::SizeKind::Absolute, Num(face_of[i].index + 1), std::move(face_body[i])));
  }
}

// The top face's body: the roof operation and its surface's rules, or NIL.
std::vector<ast::Element> Builder::RoofBody(const Massing& ms) {
  std::vector<ast::Element> body;
  if (ms.roof != RoofKind::None) {
    std::vector<ast::Element> roof;
    std::string surface =
        ms.roof_label >= 0 ? NameBase(d_.rules[static_cast<size_t>(ms.roof_label)].name) : "RoofSurface";
    // A flat roof is the top face itself: its texture may be one projection
    // over that face's scope, set up before the roof's surface applies it.
    SurfaceLook roof_look;
    if (ms.roof == RoofKind::Flat) {
      const geo::Scope top = TopFaceScope(ms);
      roof_look = LookOf(m_, seg_, d_, ms.roof_nodes, &top, cut_eps_);
      if (roof_look.material >= 0 && (roof_look.agreement < 0.99 || TexturePath(roof_look.material).empty())) {
        // Not reproduced by the projection: its colour only.
        roof_look = LookOf(m_, seg_, d_, ms.roof_nodes, nullptr, cut_eps_);
      }
      if (roof_look.material >= 0) roof.push_back(Projection(roof_look));
    } else {
      // The sloped planes only: the gable ends have a look of their own.
      roof_look = LookOf(m_, seg_, d_, ms.roof_nodes, nullptr, cut_eps_, 2e-3, [&](uint32_t t) { return !Vertical(t); });
    }
    surface = Looked(surface, roof_look);
    if (ms.roof != RoofKind::Flat) {
      std::vector<ast::ExprPtr> args;
      args.push_back(Name(AddAttr("roof_angle", ms.roof_angle, "pitch of the roof, degrees")));
      if (ms.roof == RoofKind::Shed) args.push_back(Num(ms.roof_edge));
      roof.push_back(Op(RoofName(ms.roof), std::move(args)));
    }
    if (ms.gable_label >= 0) {
      ast::Element split = Block("comp", {"f"});
      std::vector<ast::Element> gable, all;
      const std::string gable_name = NameBase(d_.rules[static_cast<size_t>(ms.gable_label)].name);
      // The gable ends: the upright triangles above the eave, in the roof's
      // parts or welded to a wall.
      std::vector<int> gable_nodes = ms.roof_nodes;
      gable_nodes.insert(gable_nodes.end(), ms.roof_end_label_nodes.begin(), ms.roof_end_label_nodes.end());
      const double eave = ms.lot.origin.y + ms.lot.size.y - cut_eps_;
      const std::string gable_rule =
          Looked(gable_name, LookOf(m_, seg_, d_, gable_nodes, nullptr, cut_eps_, 2e-3, [&](uint32_t t) {
                   if (!Vertical(t)) return false;
                   for (uint32_t v : m_.triangles[t]) {
                     if (m_.positions[v].y < eave) return false;
                   }
                   return true;
                 }));
      gable.push_back(Successor(gable_rule, !look_key_.count(gable_rule)));
      all.push_back(Successor(surface, !look_key_.count(surface)));
      split.parts.push_back(Sized(ast::SizeKind::Absolute, Name("vertical"), std::move(gable)));
      split.parts.push_back(Sized(ast::SizeKind::Absolute, Name("all"), std::move(all)));
      roof.push_back(std::move(split));
    } else {
      roof.push_back(Successor(surface, !look_key_.count(surface)));
    }
    rules_.push_back(Rule("Roof", std::move(roof)));
    body.push_back(Successor("Roof"));
  } else {
    body.push_back(Nil());
  }
  return body;
}

EmitResult Builder::RunMassing(const Massing& ms) {
  cut_eps_ = std::max(1e-4 * m_.diagonal, 4 * seg_.noise);
  // The faces cut into splits; recurring cells counted first, so that the
  // second use of a cell finds the rule the first made.
  std::vector<MassingFace> face_of = ms.faces;
  std::vector<FacadeCell> trees = CutFaces(face_of);
  std::vector<int> labels = PlacedLabels(ms, face_of);
  ImposeStoreys(face_of, trees);
  for (const FacadeCell& t : trees) {
    ForEachCell(t, [&](const FacadeCell& c) {
      if (!c.wall()) ++cell_uses_[c.signature];
    });
  }
  TileSteps(trees.data(), trees.size());
  std::vector<ast::Element> mass;
  ast::Element comp = Block("comp", {"f"});
  FacadeRules(face_of, trees, comp);
  comp.parts.push_back(Sized(ast::SizeKind::Absolute, Name("top"), RoofBody(ms)));
  {
    std::vector<ast::Element> body;
    if (ms.bottom_label >= 0) {
      const std::string bottom = Looked(NameBase(d_.rules[static_cast<size_t>(ms.bottom_label)].name),
                                        LookOf(m_, seg_, d_, ms.bottom_nodes, nullptr, cut_eps_));
      body.push_back(Successor(bottom, !look_key_.count(bottom)));
    } else {
      body.push_back(Nil());
    }
    comp.parts.push_back(Sized(ast::SizeKind::Absolute, Name("bottom"), std::move(body)));
  }
  // What no face or roof took, in the mass's scope.
  {
    std::vector<geo::Bounds> boxes;
    for (int n : ms.residual) boxes.push_back(NodeBox(n, ms.lot));
    for (std::vector<ast::Element>& one : PlaceIn(ms.residual, ms.lot, ms.lot.size, boxes, 0.25))
      mass.push_back(Push(std::move(one)));
  }
  mass.push_back(std::move(comp));
  std::vector<ast::Decl> root = MassingRoot(ms, std::move(mass));
  std::vector<ast::Decl> label_rules;
  for (int l : labels) label_rules.push_back(RuleDecl(d_.rules[static_cast<size_t>(l)]));
  // Order: the root rules, the facades and their cells, the roof, the labels' rules.
  // Equal structure merges (the labels' rules keep their input names).
  std::vector<ast::Decl> all = std::move(root);
  for (ast::Decl& r : rules_) all.push_back(std::move(r));
  for (ast::Decl& r : look_rules_) all.push_back(std::move(r));
  MergeEqualRules(all);
  InlineChains(all, label_rules);
  std::set<std::string> label_names;
  for (ast::Decl& r : label_rules) {
    label_names.insert(r.name);
    all.push_back(std::move(r));
  }
  MergeEqualRules(all, label_names);
  // The faces grouped by selector once every rule that prints alike is one
  // (two faces whose walls are labels that place one asset are one facade).
  for (ast::Decl& r : all) {
    if (r.kind == ast::DeclKind::Rule && r.name == "Mass") GroupFaces(face_of, r.body->elements.back());
  }
  CompactNames(all, {"Facade", "SideFacade", "BackFacade"});
  rules_ = std::move(all);
  return Finish(rules_.size());
}

// Whether a triangle of the model stands upright (its normal within about
// 6 degrees of horizontal).
bool Builder::Vertical(uint32_t t) const {
  const auto& tri = m_.triangles[t];
  const Vec3 n = geo::Normalized(geo::Cross(m_.positions[tri[1]] - m_.positions[tri[0]], m_.positions[tri[2]] - m_.positions[tri[0]]));
  return std::fabs(n.y) < 0.1;
}

// The scope comp(f) gives the mass's top face: x along the lot's first edge,
// z up, y = z x x, its origin at the lowest corner of the face in x and y.
geo::Scope Builder::TopFaceScope(const Massing& ms) const {
  geo::Scope s;
  s.axis[0] = ms.lot.Axis(0);
  s.axis[2] = Vec3{0, 1, 0};
  s.axis[1] = geo::Cross(s.axis[2], s.axis[0]);
  const double eave = ms.lot.origin.y + ms.lot.size.y;
  const std::vector<std::array<double, 2>> corners = ms.Footprint();
  Vec3 first{corners[0][0], eave, corners[0][1]};
  double lo[2] = {1e300, 1e300};
  for (const auto& c : corners) {
    const Vec3 d = Vec3{c[0], eave, c[1]} - first;
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], geo::Dot(d, s.axis[k]));
  }
  s.origin = first + s.axis[0] * lo[0] + s.axis[1] * lo[1];
  return s;
}

// The grammar's file for a material's texture, written once
// (`assets/<stem>/texture<k>.png`); "" when it cannot be read.
std::string Builder::TexturePath(int material) {
  auto it = texture_path_.find(material);
  if (it != texture_path_.end()) return it->second;
  std::string bytes, extension, why;
  std::string path;
  if (TextureFile(m_.materials[static_cast<size_t>(material)], bytes, extension, why)) {
    path = fmt::format("assets/{}/texture{}.{}", stem_, textures_.size(), extension);
    AssetOut a;
    a.path = path;
    a.bytes = std::move(bytes);
    a.texture_of = m_.materials[static_cast<size_t>(material)];
    textures_.push_back(std::move(a));
  }
  texture_path_[material] = path;
  return path;
}

// A rule inserting the triangles of a face's wall (in the face's frame) as an
// asset of their own: `Name --> i("assets/<stem>/Name.glb")`.
std::string Builder::WallAsset(const std::string& base, const Frame& frame, const std::vector<uint32_t>& triangles) {
  const std::string name = NewRuleName(base);
  Component wall;
  wall.triangles = triangles;
  AssetOut a;
  a.path = fmt::format("assets/{}/{}.glb", stem_, name);
  a.mesh = AssetMesh(name, frame, wall);
  textures_.push_back(std::move(a));
  std::vector<ast::ExprPtr> file;
  file.push_back(Str(fmt::format("assets/{}/{}.glb", stem_, name)));
  std::vector<ast::Element> body;
  body.push_back(Op("i", std::move(file)));
  rules_.push_back(Rule(name, std::move(body)));
  return name;
}

// setupProjection(0, scope.xy, width, height, off_u, off_v): the projection a
// face's look has, made on the face's scope before its cuts.
ast::Element Builder::Projection(const SurfaceLook& look) const {
  std::vector<ast::ExprPtr> args;
  args.push_back(Num(0));
  args.push_back(Name("scope.xy"));
  args.push_back(Num(look.width));
  args.push_back(Num(look.height));
  args.push_back(Num(look.off_u));
  args.push_back(Num(look.off_v));
  return Op("setupProjection", std::move(args));
}

// The rule a terminal becomes to show its look: `Name --> color("#rrggbb")`,
// or with a projected texture `Name --> texture("...") projectUV(0)
// color(...)`. A name already given another look gets a new one. Returns the
// rule's name, or the terminal's own when the look says nothing.
std::string Builder::Looked(const std::string& terminal, const SurfaceLook& look) {
  if (!look.found || terminal.empty()) return terminal;
  const std::string texture = look.material >= 0 ? TexturePath(look.material) : std::string();
  auto byte = [](float c) { return static_cast<int>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255)); };
  const std::string hex = fmt::format("#{:02x}{:02x}{:02x}", byte(look.color[0]), byte(look.color[1]), byte(look.color[2]));
  const std::string key = terminal + "|" + hex + "|" + texture;
  auto it = look_name_.find(key);
  if (it != look_name_.end()) return it->second;
  // A name some rule has already (the roof's `Roof`, a label's rule) or
  // that another look took gets a new one.
  std::string name = look_key_.count(terminal) || rule_names_.count(terminal) ? NewRuleName(terminal) : terminal;
  rule_names_.insert(name);
  look_key_[name] = key;
  look_name_[key] = name;
  std::vector<ast::Element> body;
  if (!texture.empty()) {
    std::vector<ast::ExprPtr> file;
    file.push_back(Str(texture));
    body.push_back(Op("texture", std::move(file)));
    std::vector<ast::ExprPtr> set;
    set.push_back(Num(0));
    body.push_back(Op("projectUV", std::move(set)));
  }
  std::vector<ast::ExprPtr> colour;
  colour.push_back(Str(hex));
  body.push_back(Op("color", std::move(colour)));
  look_rules_.push_back(Rule(name, std::move(body)));
  return name;
}

std::vector<ast::Decl> Builder::MassingRoot(const Massing& ms, std::vector<ast::Element> mass) {
  std::vector<ast::Element> body;
  if (std::fabs(Round(ms.lot.origin.y)) > 0) body.push_back(Op("t", Nums(0, ms.lot.origin.y, 0)));
  std::vector<ast::ExprPtr> h;
  h.push_back(Name(AddAttr("wall_height", ms.lot.size.y, "height of the walls up to the eaves")));
  body.push_back(Op("extrude", std::move(h)));
  body.push_back(Successor("Mass"));
  ast::Decl lot = Rule("Lot", std::move(body));
  ast::Annotation start;
  start.name = "StartRule";
  lot.annotations.push_back(std::move(start));
  ast::Annotation where;
  where.name = "StartLot";
  where.has_parens = true;
  std::string pts;
  for (const auto& p : ms.Footprint()) pts += (pts.empty() ? "" : " ") + NumText(p[0]) + "," + NumText(p[1]);
  where.args.push_back({"", Str(pts), {}});
  lot.annotations.push_back(std::move(where));
  lot.annotations.push_back(ExtractedAnnotation());
  std::vector<ast::Decl> out;
  out.push_back(std::move(lot));
  out.push_back(Rule("Mass", std::move(mass)));
  return out;
}

}  // namespace sg::extract::detail

namespace sg::extract {

EmitResult EmitMassing(const Model& model, const Segmentation& seg, const Discovery& d, const Params& params,
                       const std::string& stem, const Massing& ms) {
  return detail::Builder(model, seg, d, params, stem).RunMassing(ms);
}

}  // namespace sg::extract
