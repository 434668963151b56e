// The emitter's builder, shared by the placement form (emit.cpp) and the
// massing form (emit_massing.cpp): ast helpers, attrs, placements, assets.
// Internal to the extractor.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>

#include "compiler/ast/ast_print.h"
#include "extractor/attach.h"
#include "extractor/emit.h"
#include "extractor/looks.h"
#include "extractor/massing.h"

namespace sg::extract::detail {

namespace fs = std::filesystem;
using geo::Vec3;

// Where a facade cell is cut (emit_facade.cpp): the face itself (its cut
// across y is storeys), or a cell inside it.
enum Role { kFacade = 0, kInner = 1 };
// CamelCase as snake_case: a word starts at a capital after a lower-case
// letter, or at the last capital of a run before a lower-case letter
// (`OFFRoot` is `off_root`); none after a digit (`Floor2Bay` is `floor2bay`).
inline std::string Snake(const std::string& camel) {
  std::string out;
  auto is = [&](size_t i, int (*f)(int)) { return i < camel.size() && f(static_cast<unsigned char>(camel[i])) != 0; };
  for (size_t i = 0; i < camel.size(); ++i) {
    char c = camel[i];
    if (std::isupper(static_cast<unsigned char>(c))) {
      if (i > 0 && (is(i - 1, std::islower) || (is(i - 1, std::isupper) && is(i + 1, std::islower)))) out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out;
}

inline constexpr const char* kAxisName[3] = {"x", "y", "z"};
inline constexpr const char* kSizeName[3] = {"width", "height", "depth"};

class Builder {
 public:
  Builder(const Model& m, const Segmentation& seg, const Discovery& d, const Params& params, std::string stem)
      : m_(m), seg_(seg), d_(d), params_(params), stem_(std::move(stem)) {
    decimals_ = static_cast<int>(std::lround(-std::log10(NumberQuantum(m.diagonal))));
  }

  EmitResult Run() {
    std::vector<int> labels = ReachableLabels(d_);
    // Sizes of every placed label become attrs.
    for (int l : labels) {
      if (l == d_.root_label) continue;
      const LabelRule& r = d_.rules[static_cast<size_t>(l)];
      for (int k = 0; k < 3; ++k) {
        if (r.mean_size[k] > Tiny()) {
          size_attr_[{l, k}] = AddAttr(Snake(r.name) + "_" + kSizeName[k], r.mean_size[k],
                                       fmt::format("{} of {} (mean of {} instances)", kSizeName[k], r.name, r.instances));
        }
      }
    }
    MakeAssets(labels);
    for (int l : labels) rules_.push_back(RuleDecl(d_.rules[static_cast<size_t>(l)]));
    return Finish(labels.size());
  }

  // The massing form (emit_massing.cpp): the lot extruded, comp(f) facades
  // cut into splits with repeats, the roof operation, and the parts no face
  // or roof took placed in the mass's scope.
  EmitResult RunMassing(const Massing& ms);
  // RunMassing's stages (emit_massing.cpp).
  std::vector<FacadeCell> CutFaces(std::vector<MassingFace>& face_of);
  std::vector<int> PlacedLabels(const Massing& ms, const std::vector<MassingFace>& face_of);
  void ImposeStoreys(const std::vector<MassingFace>& face_of, std::vector<FacadeCell>& trees);
  void FacadeRules(const std::vector<MassingFace>& face_of, const std::vector<FacadeCell>& trees, ast::Element& comp);
  std::vector<ast::Element> RoofBody(const Massing& ms);

 private:
  // One asset per surface (labels whose representatives are one surface
  // scaled share it), named after its labels when they share a name, else
  // Shared<n>.
  void MakeAssets(const std::vector<int>& labels) {
    std::vector<std::vector<std::string>> users;
    for (int l : labels) {
      if (l == d_.root_label) continue;
      const LabelRule& r = d_.rules[static_cast<size_t>(l)];
      int mirror = 0;
      size_t a = AssetIndex(r, mirror);
      asset_of_[l] = a;
      mirror_of_[l] = mirror;
      users.resize(assets_.size());
      users[a].push_back(r.name);
    }
    std::set<std::string> names;
    for (int l : labels) names.insert(d_.rules[static_cast<size_t>(l)].name);
    auto base = [](const std::string& n) { return n.substr(0, n.find_last_not_of("0123456789") + 1); };
    int shared = 0;
    for (size_t a = 0; a < assets_.size(); ++a) {
      std::string name = users[a].front();
      for (const std::string& u : users[a]) {
        if (base(u) != base(name)) {
          do {
            name = fmt::format("Shared{}", ++shared);
          } while (names.count(name));
          break;
        }
      }
      assets_[a].path = fmt::format("assets/{}/{}.glb", stem_, name);
    }
  }

  // The file: attrs, then rules; `rules` of them are rules.
  EmitResult Finish(size_t rules) {
    EmitResult out;
    ast::File file;
    for (ast::Decl& a : attrs_) file.decls.push_back(std::move(a));
    for (ast::Decl& r : rules_) file.decls.push_back(std::move(r));
    SourceFile empty(stem_ + ".sg", "");
    out.text = ast::Print(file, empty);
    out.assets = std::move(assets_);
    for (AssetOut& t : textures_) out.assets.push_back(std::move(t));
    out.attrs = file.decls.size() - rules;
    return out;
  }

  // `@Extracted(source=..., name=value, ...)`: the model and Θ the grammar came from.
  ast::Annotation ExtractedAnnotation() const {
    ast::Annotation ex;
    ex.name = "Extracted";
    ex.has_parens = true;
    ex.args.push_back({"source", Str(fs::path(m_.path).filename().string()), {}});
    for (int i = 0; i < kParamCount; ++i) {
      auto n = ast::MakeNumber(params_.values[static_cast<size_t>(i)]);
      n->text = fmt::format("{}", params_.values[static_cast<size_t>(i)]);
      ex.args.push_back({InfoOf(static_cast<ParamId>(i)).name, std::move(n), {}});
    }
    return ex;
  }

  // emit_massing.cpp
  std::string NewRuleName(const std::string& base);
  ast::Decl Rule(const std::string& name, std::vector<ast::Element> body);
  std::vector<ast::Element> CellBody(const MassingFace& face, const FacadeCell& cell, int role);
  std::vector<ast::Element> PlaceItems(const MassingFace& face, const FacadeCell& cell, const std::vector<int>& items);
  std::vector<std::vector<ast::Element>> PlacedItems(const MassingFace& face, const FacadeCell& cell,
                                                     const std::vector<int>& items);
  bool OverlaidCell(const MassingFace& face, const FacadeCell& cell, int role, std::vector<ast::Element>& body);
  ast::Element SplitOf(const MassingFace& face, const FacadeCell& cell, int role);
  bool Walled(const MassingFace& face, const FacadeCell& cell) const;
  std::string RoleName(const FacadeCell& cell) const;
  std::vector<ast::Element> WallBody() const;
  bool AllWalled(const MassingFace& face, const FacadeCell& cell) const;
  // The look of some of a face's walls in its frame (a texture the grammar
  // cannot name counts as none).
  SurfaceLook WallLook(const MassingFace& face, const std::vector<int>& nodes);
  // Whether neither one colour nor one projected texture shows a look as it was.
  static bool NoOneLook(const SurfaceLook& look);
  // Whether a face's several walls look unlike one surface (NoOneLook).
  bool UnlikeWalls(const MassingFace& face);
  ast::Part RunGroup(const MassingFace& face, const FacadeCell& split, const FacadeRun& run, int role);
  double RoundRatio(double r) const;
  std::string TileKey(const FacadeCell& split, const FacadeRun& run) const;
  void TileSteps(const FacadeCell* trees, size_t count);
  void GroupFaces(const std::vector<MassingFace>& faces, ast::Element& comp) const;
  std::map<std::string, double> tile_step_;  // tile key -> the step its attr gets
  std::set<std::string> tile_split_;         // tile keys whose runs need steps of their own
  std::vector<char> floors_imposed_;  // per face: cut along another face's storey lines
  std::vector<ast::Element> TileOf(const MassingFace& face, const FacadeCell& split, const FacadeRun& run, int role);
  std::vector<ast::Element> PeriodTile(const MassingFace& face, const FacadeCell& split, const FacadeRun& run);
  std::vector<ast::Element> SharedCell(const MassingFace& face, const FacadeCell& cell, int role, const std::string& base);
  std::vector<std::vector<ast::Element>> PlaceIn(const std::vector<int>& nodes, const Frame& parent, const Vec3& scope,
                                                 const std::vector<geo::Bounds>& boxes, double large);
  geo::Bounds NodeBox(int node, const Frame& f) const;
  std::vector<ast::Decl> MassingRoot(const Massing& ms, std::vector<ast::Element> mass);
  std::set<std::string> rule_names_;
  std::map<std::string, std::string> cell_rule_;  // signature -> rule
  std::map<std::string, int> cell_uses_;          // signature -> content cells with it
  double cut_eps_ = 0;
  std::string wall_terminal_;
  // Looks of the surfaces operations make (emit_massing.cpp): the rule each
  // look's terminal became (look key -> name, and the key of each name), the
  // rules themselves, and the texture file written for each material.
  std::map<std::string, std::string> look_name_, look_key_;
  std::vector<ast::Decl> look_rules_;
  std::map<int, std::string> texture_path_;
  // Files besides the labels' assets (textures, whole-wall assets).
  std::vector<AssetOut> textures_;
  std::string Looked(const std::string& terminal, const SurfaceLook& look);
  std::string TexturePath(int material);
  ast::Element Projection(const SurfaceLook& look) const;
  std::string WallAsset(const std::string& base, const Frame& frame, const std::vector<uint32_t>& triangles);
  geo::Scope TopFaceScope(const Massing& ms) const;
  bool Vertical(uint32_t triangle) const;

  double Tiny() const { return NumberQuantum(m_.diagonal); }

  double Round(double v) const {
    double q = Tiny();
    double r = std::round(v / q) * q;
    return r == 0 ? 0.0 : r;  // no -0
  }

  // A number as the grammar writes it: rounded to the quantum, no trailing
  // zeros, no -0.
  std::string NumText(double v) const {
    std::string text = fmt::format("{:.{}f}", Round(v), decimals_);
    if (text.find('.') != std::string::npos) {
      while (text.back() == '0') text.pop_back();
      if (text.back() == '.') text.pop_back();
    }
    return text == "-0" ? "0" : text;
  }

  ast::ExprPtr Num(double v) const {
    v = Round(v);
    const std::string text = NumText(v);
    if (text[0] == '-') {
      auto e = std::make_unique<ast::Expr>();
      e->kind = ast::ExprKind::Unary;
      e->op = ast::Op::Neg;
      auto n = ast::MakeNumber(-v);
      n->text = text.substr(1);
      e->args.push_back(std::move(n));
      return e;
    }
    auto e = ast::MakeNumber(v);
    e->text = text;
    return e;
  }

  static ast::ExprPtr Name(const std::string& n) { return ast::MakeName(n); }
  // scope.sx, scope.sy or scope.sz.
  static ast::ExprPtr ScopeSize(int k) { return Name(std::string("scope.s") + kAxisName[k]); }
  static ast::ExprPtr Str(const std::string& s) {
    auto e = std::make_unique<ast::Expr>();
    e->kind = ast::ExprKind::String;
    e->text = s;
    return e;
  }
  static ast::ExprPtr Bin(ast::Op op, ast::ExprPtr a, ast::ExprPtr b) {
    auto e = std::make_unique<ast::Expr>();
    e->kind = ast::ExprKind::Binary;
    e->op = op;
    e->args.push_back(std::move(a));
    e->args.push_back(std::move(b));
    return e;
  }

  static ast::Element Op(const std::string& name, std::vector<ast::ExprPtr> args) {
    ast::Element el;
    el.kind = ast::ElementKind::Call;
    el.name = name;
    el.has_parens = true;
    for (ast::ExprPtr& a : args) {
      ast::Arg arg;
      arg.value = std::move(a);
      el.args.push_back(std::move(arg));
    }
    return el;
  }
  // An operation whose arguments are names and whose parts are to come:
  // `split(x) { }`, `split(x, noAdjust) { }`, `comp(f) { }`.
  static ast::Element Block(const std::string& name, std::initializer_list<const char*> names) {
    std::vector<ast::ExprPtr> args;
    for (const char* n : names) args.push_back(Name(n));
    ast::Element el = Op(name, std::move(args));
    el.has_block = true;
    return el;
  }
  static ast::Element Successor(const std::string& name, bool leaf = false) {
    ast::Element el;
    el.kind = ast::ElementKind::Call;
    el.name = name;
    el.leaf = leaf;
    return el;
  }
  static ast::Element Nil() {
    ast::Element el;
    el.kind = ast::ElementKind::Nil;
    return el;
  }
  static ast::Element Push(std::vector<ast::Element> children) {
    ast::Element el;
    el.kind = ast::ElementKind::Push;
    el.children = std::move(children);
    return el;
  }
  static ast::BodyPtr Seq(std::vector<ast::Element> els) {
    auto b = std::make_unique<ast::Body>();
    b->kind = ast::Body::Kind::Sequence;
    b->elements = std::move(els);
    return b;
  }
  static ast::Part Sized(ast::SizeKind kind, ast::ExprPtr size, std::vector<ast::Element> body) {
    ast::Part p;
    p.kind = ast::Part::Kind::Sized;
    p.size_kind = kind;
    p.key = std::move(size);
    p.body = Seq(std::move(body));
    return p;
  }

  std::string UniqueAttrName(std::string base) {
    std::string name = base;
    for (int i = 2; attr_names_.count(name); ++i) name = base + "_" + std::to_string(i);
    attr_names_.insert(name);
    return name;
  }

  // An attr for a discovered dimension; one already made for the same
  // quantity with the same value is reused.
  std::string AddAttr(const std::string& base, double value, const std::string& description, bool integer = false) {
    auto key = std::make_pair(base, Round(value));
    auto found = attr_by_value_.find(key);
    if (found != attr_by_value_.end()) return found->second;
    std::string name = UniqueAttrName(base);
    attr_by_value_[key] = name;
    ast::Decl d;
    d.kind = ast::DeclKind::Attr;
    d.name = name;
    d.value = Num(value);
    ast::Annotation desc;
    desc.name = "Description";
    desc.has_parens = true;
    desc.args.push_back({"", Str(description), {}});
    ast::Annotation range;
    range.name = "Range";
    range.has_parens = true;
    double v = Round(value);
    double lo = integer ? 1 : Round(v * 0.5), hi = integer ? std::max(4 * v, v + 4) : Round(v * 2);
    range.args.push_back({"min", Num(lo), {}});
    range.args.push_back({"max", Num(hi), {}});
    d.annotations.push_back(std::move(desc));
    d.annotations.push_back(std::move(range));
    attrs_.push_back(std::move(d));
    return name;
  }

  ast::ExprPtr SizeExpr(int label, int k, double fallback) {
    auto it = size_attr_.find({label, k});
    if (it != size_attr_.end()) return Name(it->second);
    return Num(fallback);
  }

  // e + d, e - |d| or e, with d rounded.
  ast::ExprPtr Plus(ast::ExprPtr e, double d) const;

  // o + (scope.sk - L) * c: where a child's frame origin `o` along axis k
  // of a parent scope of length L goes when the scope is resized, `c` being
  // its parent's map's share there (attach.h). Written as a person would:
  // `o` (it stays with the start), `scope.sx - d` (the end), `scope.sx / 2
  // + d` (the middle), `scope.sx * o / L` (a share of a scaled axis), else
  // `scope.sx * c + d`. At the parent's size each gives `o`.
  ast::ExprPtr Offset(int k, double o, double c, double L, bool linear) const;

  // A size `size` that grows by (scope.sk - L) * dc along axis k: `scope.sx`
  // for one that spans it, `scope.sx + d` for one that overhangs it,
  // `scope.sx * size / L` on a scaled axis, else `scope.sx * dc + d`;
  // nullptr where it keeps its size.
  ast::ExprPtr SizeAlong(int k, double size, double dc, double L, bool linear) const;

  // The share a rigid child [lo, hi] moves by: its middle's (where the map
  // is flat, its sides'), or on a crowded axis the side it is nearest (0, 1,
  // or 1/2 for one in the middle).
  static double RigidShare(const AxisMap& m, double lo, double hi, double L);
  // A share in [0, 1] as a number of up to four decimals.
  static ast::ExprPtr ShareNumber(double c);

  // A child's t() along every axis but those in `skip`, and its sizes along
  // its own axes where it stretches, from its parent's maps: `b` is its box
  // and `o` its frame's origin in the parent's frame, `size` its frame's size.
  void Follow(const std::array<AxisMap, 3>& maps, const Vec3& L, const Box6& b, const Vec3& o, double yaw,
              const Vec3& size, const Axes& stretch, const bool skip[3], std::vector<ast::ExprPtr>& t,
              std::array<ast::ExprPtr, 3>& sizes) const;

  // A yaw within a thousandth of a degree of a quarter turn is that quarter
  // turn (float noise of the frames: r(0, -89.99999, 0) is r(0, -90, 0)).
  static double SnapYaw(double yaw) {
    double q = 90.0 * std::round(yaw / 90.0);
    return std::fabs(yaw - q) <= 1e-3 ? (q == 0 ? 0.0 : q) : yaw;
  }

  // The child's own axis along parent axis k, for a child turned by a
  // multiple of a quarter turn, within `within` degrees (-1 for any other
  // turn: it keeps its sizes). A wall a tenth of a degree off the parent's
  // axis still stretches along it.
  static int OwnAxis(double yaw, int k, double within = 1e-3) {
    if (k == 1) return 1;
    const double q = 90.0 * std::round(yaw / 90.0);
    if (std::fabs(yaw - q) > within) return -1;
    return std::fmod(std::fabs(q), 180.0) == 0 ? k : 2 - k;
  }
  static constexpr double kStretchTurn = 1.0;  // degrees off a quarter turn a stretching child may be

  // The box of a single or of all of a pattern's members, in the parent's frame.
  static Box6 BoxOf(const Placement& p) {
    const Vec3 c = p.Centre();
    Box6 b;
    for (int k = 0; k < 3; ++k) {
      b[k] = c[k] - p.HalfExtent(k);
      b[3 + k] = c[k] + p.HalfExtent(k);
    }
    return b;
  }

  // The box all of a pattern's members fill.
  static Box6 BoxOf(const Pattern& p) {
    Box6 b = BoxOf(p.first);
    for (int i = 0; i < p.dims; ++i) b[3 + p.axis[i]] += (p.count[i] - 1) * p.step[i];
    return b;
  }

  // Is every member of `label` one size (the root has one member), so that
  // children may be written against the sides of its scope?
  bool OneSize(int label) const {
    if (label == d_.root_label) return true;
    const LabelRule& r = d_.rules[static_cast<size_t>(label)];
    for (const Node& n : d_.nodes) {
      if (n.label != label) continue;
      for (int k = 0; k < 3; ++k) {
        if (std::fabs(n.frame.size[k] - r.mean_size[k]) > Tiny()) return false;
      }
    }
    return true;
  }

  // The scope a label's rule places its children in: the root's box, else
  // the label's size.
  const Vec3& ScopeOf(const LabelRule& r) const { return r.label == d_.root_label ? d_.nodes[0].frame.size : r.mean_size; }

  // t(o) r(0, yaw, 0) s(size) Child: a child placed in its parent's (or tile's)
  // scope. Along an axis where this placement's size differs from its label's
  // mean, the size is written as the label's size attr plus the difference, so
  // the box is the instance's own and editing the attr still moves every one.
  void Place(std::vector<ast::Element>& out, int label, const Vec3& origin, double yaw, const Vec3& size,
             std::vector<ast::ExprPtr> t, std::array<ast::ExprPtr, 3> sizes = {}) {
    if (t.empty()) {
      for (int k = 0; k < 3; ++k) t.push_back(Num(origin[k]));
    }
    bool moved = false;
    for (const ast::ExprPtr& e : t) moved |= !(e->kind == ast::ExprKind::Number && e->number == 0);
    if (moved) out.push_back(Op("t", std::move(t)));
    yaw = SnapYaw(yaw);
    if (std::fabs(Round(yaw)) > 0) {
      std::vector<ast::ExprPtr> r;
      r.push_back(Num(0));
      r.push_back(Num(yaw));
      r.push_back(Num(0));
      out.push_back(Op("r", std::move(r)));
    }
    const LabelRule& rule = d_.rules[static_cast<size_t>(label)];
    std::vector<ast::ExprPtr> s;
    for (int k = 0; k < 3; ++k) {
      // A size that stretches with the parent (Follow).
      if (sizes[static_cast<size_t>(k)]) {
        s.push_back(std::move(sizes[static_cast<size_t>(k)]));
        continue;
      }
      double diff = Round(size[k] - rule.mean_size[k]);
      ast::ExprPtr mean = SizeExpr(label, k, rule.mean_size[k]);
      if (diff == 0 || mean->kind == ast::ExprKind::Number) {
        s.push_back(diff == 0 ? std::move(mean) : Num(size[k]));
      } else {
        s.push_back(Plus(std::move(mean), diff));
      }
    }
    out.push_back(Op("s", std::move(s)));
    out.push_back(Successor(rule.name));
  }

  // How a rule's children follow it (attach.h): its maps, and one child's
  // axes of stretch; nothing when `attach` is false (a parent of several
  // sizes places its children where the representative's are).
  struct Follower {
    bool attach = false;
    const std::array<AxisMap, 3>* maps = nullptr;
    Axes stretch{false, false, false};
  };

  // The body placing the first instance of a pattern in its innermost tile,
  // whose start (per axis) is `tile_start`. Along a tiled axis where the
  // instance sits in the middle of its tile, its offset is written as
  // `scope.sx / 2 - ...` so that stretched tiles keep it centred.
  // Along the other axes (not the pattern's), the instance follows the
  // parent's maps, when `attach` (Follow). `share_of_tile`: one of several
  // members of the tile, its middle at its share of the tile along tiled axes.
  std::vector<ast::Element> TileBody(const Pattern& p, const Vec3& tile_start, const bool tiled[3],
                                     const double step[3], const Vec3& L, const Follower& follow,
                                     bool share_of_tile = false);

  // split(k, noAdjust) { start : NIL | { ~step : inner }* | rest : NIL }, or
  // false when the tiles would not fit the parent's scope.
  bool TileSplit(int k, double length, double start, int count, double step, const std::string& step_attr,
                 std::vector<ast::Element> inner, ast::Element& out);

  // Does EmitPattern write `p` as tile splits (floating repeats) in a scope
  // of size L, and where do its tiles start along its axes?
  bool Tiles(const Pattern& p, const Vec3& L, Vec3& start) const;

  // Interleaved rows (emit_patterns.cpp): two 1-D patterns of one label along
  // one axis, with as many members at one step, the second half a step on
  // (beams turned alternately). Per pattern, its partner's index or -1, and
  // where the pair's tiles start along the axis; pairs whose tiles would not
  // fit the scope are none.
  std::vector<int> Partners(const LabelRule& r, const Vec3& L, std::vector<double>& start) const;
  // split(k, noAdjust) { start : NIL | { ~step : [ A ] [ B ] }* | rest : NIL }.
  bool EmitPair(const LabelRule& parent, const Pattern& a, const Pattern& b, double start, const Follower& fa,
                const Follower& fb, std::vector<ast::Element>& out);

  // [ t(start) repeat(k, count, step, turn) { step : body } ]: rows that turn,
  // or rows whose tiles would not fit the scope.
  ast::Element RepeatRow(const Pattern& p, const std::string& step_attr, const std::string& count_attr, const Vec3& L,
                         const Follower& follow);

  void EmitPattern(const LabelRule& parent, const Pattern& p, const Follower& follow, std::vector<ast::Element>& out);

  static std::vector<ast::Element> Vec(ast::Element e) {
    std::vector<ast::Element> v;
    v.push_back(std::move(e));
    return v;
  }

  // The maps of a rule's scope (attach.h) and what they were made from: its
  // children's boxes (singles first, then per pattern its tiled span, or
  // each member of a row of fixed count), which axes each can stretch on
  // (its own axis lies along it), the interleaved pairs.
  struct ChildMaps {
    std::vector<Box6> boxes;
    std::vector<Axes> stretch;
    std::array<AxisMap, 3> maps;
    std::vector<size_t> pattern_box;  // per pattern, the index of its (first) box
    std::vector<int> partner;         // per pattern, its interleaved partner or -1 (Partners)
    std::vector<double> pair_start;
  };
  ChildMaps MapsOf(const LabelRule& r) const {
    const Vec3& L = ScopeOf(r);
    ChildMaps cm;
    std::vector<Box6>& boxes = cm.boxes;
    std::vector<Axes> can, tiled;
    auto add = [&](const Box6& b, double yaw, const bool along[3]) {
      boxes.push_back(b);
      can.push_back({}), tiled.push_back({});
      for (int k = 0; k < 3; ++k) can.back()[static_cast<size_t>(k)] = !along[k] && OwnAxis(yaw, k, kStretchTurn) >= 0;
    };
    const bool none[3] = {false, false, false};
    std::vector<size_t>& pattern_box = cm.pattern_box;
    for (const Placement& s : r.singles) add(BoxOf(s), s.yaw, none);
    cm.partner = Partners(r, L, cm.pair_start);
    for (size_t pi = 0; pi < r.patterns.size(); ++pi) {
      const Pattern& p = r.patterns[pi];
      bool along[3] = {false, false, false};
      for (int i = 0; i < p.dims; ++i) along[p.axis[i]] = true;
      Vec3 start;
      const bool paired = cm.partner[pi] >= 0;
      if (paired) start[p.axis[0]] = cm.pair_start[pi];
      if (!paired && !Tiles(p, L, start)) {
        // A row of fixed count: each member is a rigid child of the map
        // (RepeatRow), the first standing for the pattern.
        pattern_box.push_back(boxes.size());
        for (int j = 0; j < (p.dims == 2 ? p.count[1] : 1); ++j) {
          for (int i = 0; i < p.count[0]; ++i) {
            Box6 b = BoxOf(p.first);
            b[p.axis[0]] += i * p.step[0], b[3 + p.axis[0]] += i * p.step[0];
            if (p.dims == 2) b[p.axis[1]] += j * p.step[1], b[3 + p.axis[1]] += j * p.step[1];
            add(b, p.first.yaw, along);
          }
        }
        continue;
      }
      pattern_box.push_back(boxes.size());
      add(BoxOf(p), p.first.yaw, along);
      for (int i = 0; i < p.dims; ++i) {
        const int a = p.axis[i];
        tiled.back()[static_cast<size_t>(a)] = true;
        boxes.back()[static_cast<size_t>(a)] = start[a];
        boxes.back()[static_cast<size_t>(3 + a)] = start[a] + p.count[i] * p.step[i];
      }
    }
    cm.maps = AxisMaps(boxes, can, tiled, L, Tiny(), 0.25, cm.stretch);
    return cm;
  }

  ast::Decl RuleDecl(const LabelRule& r) {
    ast::Decl d;
    d.kind = ast::DeclKind::Rule;
    d.name = r.name;
    std::vector<ast::Element> body;
    if (r.label == d_.root_label) {
      ast::Annotation start;
      start.name = "StartRule";
      d.annotations.push_back(std::move(start));
      ast::Annotation scope;
      scope.name = "StartScope";
      scope.has_parens = true;
      const Vec3& size = d_.nodes[0].frame.size;
      for (int k = 0; k < 3; ++k) scope.args.push_back({kAxisName[k], Num(size[k]), {}});
      d.annotations.push_back(std::move(scope));
      d.annotations.push_back(ExtractedAnnotation());
      // The start scope is a box at the origin; a z-up file is turned back.
      if (m_.up == UpAxis::Z) body.push_back(Op("r", Nums(90, 0, 0)));
      const Vec3& o = d_.nodes[0].frame.origin;
      if (geo::Length(o) > 0) body.push_back(Op("t", Nums(o.x, o.y, o.z)));
    } else {
      std::vector<ast::Element> own;
      own.push_back(Op("i", Strs(assets_[asset_of_.at(r.label)].path)));
      // Another label's asset, mirrored.
      if (int mirror = mirror_of_.at(r.label)) {
        std::vector<ast::ExprPtr> flags;
        for (int k = 0; k < 3; ++k) {
          auto flag = std::make_unique<ast::Expr>();
          flag->kind = ast::ExprKind::Bool;
          flag->boolean = (mirror & (1 << k)) != 0;
          flags.push_back(std::move(flag));
        }
        own.push_back(Op("mirror", std::move(flags)));
      }
      if (r.terminal()) {
        for (ast::Element& e : own) body.push_back(std::move(e));
      } else {
        own.push_back(Successor(r.name, true));
        body.push_back(Push(std::move(own)));
      }
    }
    const bool attach = OneSize(r.label);
    const Vec3& L = ScopeOf(r);
    const ChildMaps cm = MapsOf(r);
    const std::vector<size_t>& pattern_box = cm.pattern_box;
    const std::vector<int>& partner = cm.partner;
    const std::vector<double>& pair_start = cm.pair_start;
    const std::vector<Box6>& boxes = cm.boxes;
    const std::vector<Axes>& stretch = cm.stretch;
    const std::array<AxisMap, 3>& maps = cm.maps;
    auto follower = [&](size_t i) {
      Follower f;
      f.attach = attach;
      f.maps = &maps;
      if (attach) f.stretch = stretch[i];
      return f;
    };
    for (size_t pi = 0; pi < r.patterns.size(); ++pi) {
      const int j = partner[pi];
      if (j >= 0 && static_cast<size_t>(j) < pi) continue;  // written with its partner
      if (j >= 0 && EmitPair(r, r.patterns[pi], r.patterns[static_cast<size_t>(j)], pair_start[pi],
                             follower(pattern_box[pi]), follower(pattern_box[static_cast<size_t>(j)]), body)) {
        continue;
      }
      EmitPattern(r, r.patterns[pi], follower(pattern_box[pi]), body);
      if (j >= 0) EmitPattern(r, r.patterns[static_cast<size_t>(j)], follower(pattern_box[static_cast<size_t>(j)]), body);
    }
    for (size_t si = 0; si < r.singles.size(); ++si) {
      const Placement& s = r.singles[si];
      std::vector<ast::Element> push;
      std::vector<ast::ExprPtr> t;
      std::array<ast::ExprPtr, 3> sizes;
      if (attach) {
        Follow(maps, L, boxes[si], s.origin, s.yaw, s.size, stretch[si], nullptr, t, sizes);
      }
      Place(push, d_.nodes[static_cast<size_t>(s.node)].label, s.origin, s.yaw, s.size, std::move(t), std::move(sizes));
      body.push_back(Push(std::move(push)));
    }
    if (body.empty()) body.push_back(Nil());
    d.body = Seq(std::move(body));
    return d;
  }

  std::vector<ast::ExprPtr> Nums(double a, double b, double c) const {
    std::vector<ast::ExprPtr> v;
    v.push_back(Num(a));
    v.push_back(Num(b));
    v.push_back(Num(c));
    return v;
  }
  static std::vector<ast::ExprPtr> Strs(const std::string& s) {
    std::vector<ast::ExprPtr> v;
    v.push_back(Str(s));
    return v;
  }

  // The representative's triangles in its own frame, each corner divided by
  // the frame's size: what i() fits to a scope.
  std::vector<std::array<Vec3, 3>> Normalized(const Node& n, const Component& c) const {
    std::vector<std::array<Vec3, 3>> out;
    out.reserve(c.triangles.size());
    for (uint32_t t : c.triangles) {
      std::array<Vec3, 3> tri;
      for (int k = 0; k < 3; ++k) {
        Vec3 p = n.frame.ToLocal(m_.positions[m_.triangles[t][k]]);
        for (int j = 0; j < 3; ++j) tri[static_cast<size_t>(k)][j] = n.frame.size[j] > Tiny() ? p[j] / n.frame.size[j] : 0.0;
      }
      out.push_back(tri);
    }
    return out;
  }

  // The area of a normalized triangle set, and its area-weighted normal.
  static double Area(const std::vector<std::array<Vec3, 3>>& s, Vec3* normal = nullptr) {
    double area = 0;
    for (const auto& t : s) {
      Vec3 n = geo::Cross(t[1] - t[0], t[2] - t[0]) * 0.5;
      area += geo::Length(n);
      if (normal) *normal += n;
    }
    return area;
  }

  // `s` mirrored across the middle of the unit box along each axis in
  // `mask` (bit k: axis k), corners reordered when the flips are odd, as
  // mirror() does.
  static std::vector<std::array<Vec3, 3>> Mirrored(std::vector<std::array<Vec3, 3>> s, int mask) {
    for (auto& t : s) {
      for (Vec3& p : t) {
        for (int k = 0; k < 3; ++k) {
          if (mask & (1 << k)) p[k] = 1 - p[k];
        }
      }
      if (__builtin_popcount(static_cast<unsigned>(mask)) % 2 == 1) std::swap(t[1], t[2]);
    }
    return s;
  }

  // Are two normalized triangle sets the same surface within `tol`, however
  // each is triangulated? Same triangle count, area and area-weighted normal
  // (so a face does not turn its back), and every corner, edge midpoint and
  // centroid of each set on the other's surface.
  static bool SameSurface(const std::vector<std::array<Vec3, 3>>& a, const std::vector<std::array<Vec3, 3>>& b,
                          double tol) {
    if (a.size() != b.size() || a.empty()) return false;
    Vec3 na, nb;
    double aa = Area(a, &na), ab = Area(b, &nb);
    if (std::fabs(aa - ab) > 1e-3 * std::max(aa, ab) + tol * tol) return false;
    if (geo::Length(na - nb) > 1e-3 * std::max(aa, ab) + tol * tol) return false;
    return OnSurface(b, a, tol) && OnSurface(a, b, tol);
  }

  // Is every corner, edge midpoint and centroid of `from` within `tol` of a
  // triangle of `to` (both normalized, inside the unit box)?
  static bool OnSurface(const std::vector<std::array<Vec3, 3>>& from, const std::vector<std::array<Vec3, 3>>& to,
                        double tol) {
    constexpr int kCells = 32;
    auto cell = [](double v) { return std::clamp(static_cast<int>(std::floor(v * kCells)), 0, kCells - 1); };
    std::unordered_map<int, std::vector<uint32_t>> grid;
    for (uint32_t i = 0; i < to.size(); ++i) {
      int lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        double mn = std::min({to[i][0][k], to[i][1][k], to[i][2][k]}), mx = std::max({to[i][0][k], to[i][1][k], to[i][2][k]});
        lo[k] = cell(mn - tol);
        hi[k] = cell(mx + tol);
      }
      for (int x = lo[0]; x <= hi[0]; ++x) {
        for (int y = lo[1]; y <= hi[1]; ++y) {
          for (int z = lo[2]; z <= hi[2]; ++z) grid[(x * kCells + y) * kCells + z].push_back(i);
        }
      }
    }
    for (const auto& t : from) {
      const Vec3 probes[7] = {t[0], t[1], t[2], (t[0] + t[1]) * 0.5, (t[1] + t[2]) * 0.5, (t[2] + t[0]) * 0.5,
                              (t[0] + t[1] + t[2]) * (1.0 / 3)};
      for (const Vec3& p : probes) {
        auto it = grid.find((cell(p.x) * kCells + cell(p.y)) * kCells + cell(p.z));
        bool near = false;
        if (it != grid.end()) {
          for (uint32_t i : it->second) {
            if (geo::Length(p - geo::ClosestOnTriangle(p, to[i][0], to[i][1], to[i][2])) <= tol) {
              near = true;
              break;
            }
          }
        }
        if (!near) return false;
      }
    }
    return true;
  }

  // The asset of a label: its representative's triangles in its own frame
  // (a binary glTF), or the asset of an earlier label whose representative is
  // the same surface scaled (as i() fits it), however triangulated, or its
  // mirror image (`mirror` gets the axes to flip, as bits): a window type
  // whose copies have different sashes (so their labels split), railings of
  // several lengths, boxes, left and right hands of one piece of furniture
  // keep one copy of their geometry. Surfaces must agree within 1e-4 of the
  // size along each axis. An index into assets_, whose path is set once every
  // label has its asset.
  size_t AssetIndex(const LabelRule& r, int& mirror) {
    const Node& n = d_.nodes[static_cast<size_t>(r.representative)];
    const Component& c = seg_.components[static_cast<size_t>(n.component)];
    std::vector<std::array<Vec3, 3>> shape = Normalized(n, c);
    const double area = Area(shape);
    mirror = 0;
    // Candidates by triangle count and area (neither changes in a mirror), so
    // that many labels cost about one full comparison each.
    // Labels of one shape and different looks (colours, texture places) get
    // assets of their own.
    std::vector<std::string> look = Look(c);
    std::vector<size_t> candidates;
    for (size_t i = 0; i < shapes_.size(); ++i) {
      if (shapes_[i].size() == shape.size() && std::fabs(shape_area_[i] - area) <= 1e-3 * std::max(area, shape_area_[i]) &&
          looks_[i] == look) {
        candidates.push_back(i);
      }
    }
    for (int mask = 0; mask < 8; ++mask) {
      for (size_t i : candidates) {
        if (SameSurface(mask == 0 ? shapes_[i] : Mirrored(shapes_[i], mask), shape, 1e-4)) {
          mirror = mask;
          return i;
        }
      }
    }
    AssetOut a;
    a.mesh = AssetMesh(r.name, n.frame, c);
    assets_.push_back(std::move(a));
    looks_.push_back(std::move(look));
    shapes_.push_back(std::move(shape));
    shape_area_.push_back(area);
    return assets_.size() - 1;
  }

  // What a component looks like, independent of its triangles' order: the
  // sorted materials of its triangles, with their texture coordinates
  // (rounded to 1e-4) where they are textured.
  std::vector<std::string> Look(const Component& c) const {
    std::vector<std::string> look;
    for (uint32_t t : c.triangles) {
      uint32_t k = t < m_.triangle_material.size() ? m_.triangle_material[t] : UINT32_MAX;
      std::string key = std::to_string(k);
      if (k < m_.materials.size() && m_.materials[k].textured() && t < m_.triangle_uv.size()) {
        std::array<long, 6> q;
        for (int j = 0; j < 6; ++j) q[j] = std::lround(m_.triangle_uv[t][j] * 1e4);
        // The three corners in a fixed order (the triangle's rotation is free).
        std::array<std::array<long, 2>, 3> corners{{{q[0], q[1]}, {q[2], q[3]}, {q[4], q[5]}}};
        std::sort(corners.begin(), corners.end());
        for (const auto& uv : corners) key += fmt::format(" {},{}", uv[0], uv[1]);
      }
      look.push_back(std::move(key));
    }
    std::sort(look.begin(), look.end());
    return look;
  }

  // The asset of a component in its frame: a group per material (the
  // model's materials it uses, with their textures), shared vertices where
  // untextured (a binary glTF keeps the asset small), texture coordinates
  // where textured, and normals averaged around each vertex for viewers; i()
  // reads positions, materials and texture coordinates.
  Mesh AssetMesh(const std::string& name, const Frame& frame, const Component& c) const {
    Mesh mesh;
    mesh.symbols.push_back(MeshSymbol{name, name, "", 0});
    mesh.symbol_instances.push_back(1);
    std::map<uint32_t, uint32_t> material_of;  // model material -> asset material
    auto group_of = [&](uint32_t t) {
      uint32_t k = t < m_.triangle_material.size() ? m_.triangle_material[t] : UINT32_MAX;
      auto [it, fresh] = material_of.emplace(k, static_cast<uint32_t>(mesh.materials.size()));
      if (fresh) {
        MeshMaterial mat = k < m_.materials.size() ? m_.materials[k] : MeshMaterial{};
        if (mat.name.empty()) mat.name = it->second == 0 ? Snake(name) : fmt::format("{}_{}", Snake(name), it->second);
        mesh.materials.push_back(std::move(mat));
        mesh.groups.push_back(MeshGroup{0, it->second});
      }
      return it->second;
    };
    const bool any_uv = !m_.triangle_uv.empty();
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> index;  // (model vertex, material) -> asset vertex
    std::vector<Vec3> normal_sum;
    for (uint32_t t : c.triangles) {
      const uint32_t g = group_of(t);
      const bool textured = any_uv && mesh.materials[g].textured() && t < m_.triangle_uv.size();
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) p[k] = frame.ToLocal(m_.positions[m_.triangles[t][k]]);
      Vec3 nrm = geo::Cross(p[1] - p[0], p[2] - p[0]);
      for (int k = 0; k < 3; ++k) {
        uint32_t v = static_cast<uint32_t>(normal_sum.size());
        bool fresh = true;
        if (!textured) {
          auto [it, added] = index.emplace(std::pair{m_.triangles[t][k], g}, v);
          v = it->second;
          fresh = added;
        }
        if (fresh) {
          for (int j = 0; j < 3; ++j) mesh.positions.push_back(static_cast<float>(p[k][j]));
          if (any_uv) {
            mesh.uvs.push_back(textured ? m_.triangle_uv[t][2 * k] : 0.0f);
            mesh.uvs.push_back(textured ? m_.triangle_uv[t][2 * k + 1] : 0.0f);
          }
          normal_sum.push_back({});
        }
        normal_sum[v] += nrm;
        mesh.indices.push_back(v);
      }
      mesh.triangle_group.push_back(g);
    }
    for (const Vec3& ns : normal_sum) {
      Vec3 u = geo::Normalized(ns);
      if (geo::Length(u) == 0) u = {0, 1, 0};
      for (int j = 0; j < 3; ++j) mesh.normals.push_back(static_cast<float>(u[j]));
    }
    bool textured = false;
    for (const MeshMaterial& mm : mesh.materials) textured = textured || mm.textured();
    if (!textured) mesh.uvs.clear();
    return mesh;
  }

  const Model& m_;
  const Segmentation& seg_;
  const Discovery& d_;
  const Params& params_;
  std::string stem_;
  int decimals_ = 6;
  std::vector<ast::Decl> attrs_;
  std::vector<ast::Decl> rules_;
  std::set<std::string> attr_names_;
  std::map<std::pair<std::string, double>, std::string> attr_by_value_;
  std::map<std::pair<int, int>, std::string> size_attr_;
  std::vector<AssetOut> assets_;
  std::vector<std::vector<std::array<Vec3, 3>>> shapes_;  // Normalized(), by asset
  std::vector<double> shape_area_;                       // Area() of each
  std::vector<std::vector<std::string>> looks_;          // Look() of each
  std::map<int, size_t> asset_of_;                       // label -> asset
  std::map<int, int> mirror_of_;                         // label -> axes its asset is mirrored along (bits)
};

}  // namespace sg::extract::detail
