// The checker, rule bodies: elements, rule calls and leaves, operations and
// their arguments and keywords, split and comp parts, selectors, and the
// static check that split sizes fit.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "compiler/base/project.h"
#include "compiler/check/cga_names.h"
#include "compiler/check/checker.h"
#include "compiler/ir/eval.h"
#include "compiler/stdlib/stdlib.h"

namespace sg::check {

void Checker::LowerRules() {
  edges_.resize(p_->rules.size());
  for (size_t i = 0; i < rule_decls_.size(); ++i) {
    RuleCtx rc;
    rc.mod = &modules_[rule_decls_[i].second];
    rc.decl = rule_decls_[i].first;
    rc.rule = static_cast<int>(i);
    KnownSize known;
    if (options_.start_scope && rule_decls_[i].second == 0 && IsStartCandidate(*rc.decl)) {
      for (int k = 0; k < 3; ++k) known[k] = (*options_.start_scope)[k];
    }
    p_->rules[i].locals = LowerLocals(*rc.decl, *rc.mod);
    p_->rules[i].body = LowerBody(*rc.decl->body, rc, known);
  }
}

bool Checker::IsStartCandidate(const ast::Decl& d) const {
  if (!options_.start_rule.empty()) {
    return d.name == options_.start_rule;
  }
  return std::any_of(d.annotations.begin(), d.annotations.end(), [](auto& a) { return a.name == "StartRule"; });
}

Checker::ExprCtx Checker::ExprContextOf(const RuleCtx& rc) {
  ExprCtx ctx;
  ctx.mod = rc.mod;
  ctx.params = FrameNames(*rc.decl);
  return ctx;
}

ir::BodyPtr Checker::LowerBody(const ast::Body& b, RuleCtx& rc, KnownSize known) {
  auto body = std::make_unique<ir::Body>();
  switch (b.kind) {
    case ast::Body::Kind::Sequence:
      body->kind = ir::Body::Kind::Sequence;
      for (const ast::Element& el : b.elements) {
        LowerElement(el, *body, rc, known);
      }
      break;
    case ast::Body::Kind::Case:
      body->kind = ir::Body::Kind::Case;
      for (const ast::Branch& br : b.branches) {
        ExprCtx ctx = ExprContextOf(rc);
        ir::ExprPtr guard = LowerExpr(*br.guard, ctx);
        if (guard->type == Type::String || ir::IsArray(guard->type)) {
          diags_.Emit(DiagKind::ConditionNotBool, br.guard->span, ir::TypeName(guard->type));
        }
        body->branches.push_back({std::move(guard), LowerBody(*br.body, rc, known)});
      }
      break;
    case ast::Body::Kind::Stochastic: {
      body->kind = ir::Body::Kind::Stochastic;
      double sum = 0;
      bool all_const = true;
      for (const ast::Branch& br : b.branches) {
        ExprCtx ctx = ExprContextOf(rc);
        ir::ExprPtr guard = LowerExpr(*br.guard, ctx);
        if (!IsPoison(*guard) && !NumericType(guard->type)) {
          diags_.Emit(DiagKind::WrongArgType, br.guard->span, 1, "%", "a number", ir::TypeName(guard->type));
        }
        if (IsConst(*guard)) {
          if (guard->constant.num < 0) {
            diags_.Emit(DiagKind::ProbabilityNegative, br.guard->span, guard->constant.ToString());
          }
          sum += guard->constant.num;
        } else {
          all_const = false;
        }
        body->branches.push_back({std::move(guard), LowerBody(*br.body, rc, known)});
      }
      if (all_const && sum > 100.0 + 1e-9) {
        diags_.Emit(DiagKind::ProbabilityOver100, b.span, ir::Value::Float(sum).ToString());
      }
      break;
    }
  }
  if (b.otherwise) {
    body->otherwise = LowerBody(*b.otherwise, rc, known);
  }
  return body;
}

void Checker::LowerElement(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
  ir::Instr in;
  in.span = el.span;
  switch (el.kind) {
    case ast::ElementKind::Nil:
      in.kind = ir::InstrKind::Nil;
      body.has_successors = true;
      body.instrs.push_back(std::move(in));
      return;
    case ast::ElementKind::Push: {
      in.kind = ir::InstrKind::Push;
      body.instrs.push_back(std::move(in));
      KnownSize inner = known;
      for (const ast::Element& c : el.children) {
        LowerElement(c, body, rc, inner);
      }
      ir::Instr pop;
      pop.kind = ir::InstrKind::Pop;
      pop.span = el.span;
      body.instrs.push_back(std::move(pop));
      return;
    }
    case ast::ElementKind::Call:
      break;
  }
  bool qualified = el.name.find('.') != std::string::npos;
  if (!el.leaf && !qualified) {
    if (auto op = ir::FindOperation(el.name)) {
      if (!el.has_parens && ir::InfoOf(*op).min_args > 0) {
        // `comp` or `split` written without arguments is still an operation;
        // one that takes none may be written bare (`alignScopeToAxes`).
        diags_.Emit(DiagKind::WrongArity, el.span, el.name,
                    ArityText(ir::InfoOf(*op).min_args, ir::InfoOf(*op).max_args), 0);
        return;
      }
      LowerOperation(*op, el, body, rc, known);
      return;
    }
  }
  if (el.leaf) {
    if (!el.args.empty()) {
      diags_.Emit(DiagKind::LeafWithArgs, el.span, el.name);
    }
    AddLeaf(el, body, rc);
    return;
  }
  int rule = LookupArity(rule_names_, el.name, el.args.size(), *rc.mod, true);
  if (rule >= 0) {
    LowerRuleCall(el, rule, body, rc);
    return;
  }
  if (!qualified && LowerCgaOperation(el, body, rc, known)) return;
  LowerUnknownName(el, body, rc);
}

// The CityEngine operations splitgram does not derive as written
// (cga_names.h): those without geometry, the ones approximated by their
// block, the ones ignored. False when the name is none of them.
bool Checker::LowerCgaOperation(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
  ir::Instr in;
  in.span = el.span;
  if (NonGeometricCgaOperations().count(el.name)) {
    // Their arguments are not evaluated (a report may call what splitgram lacks).
    in.kind = ir::InstrKind::Ignored;
    body.instrs.push_back(std::move(in));
    return true;
  }
  if (ApproximatedCgaOperations().count(el.name)) {
    if (!el.has_block) {
      diags_.Emit(DiagKind::MissingBlock, el.name_span, el.name);
      return true;
    }
    if (LowerApproximatedBlock(el, body, rc, known)) return true;
  }
  if (IgnoredCgaOperations().count(el.name) || ApproximatedCgaOperations().count(el.name)) {
    diags_.Emit(DiagKind::UnsupportedOperation, el.name_span, el.name);
    // The block's rules are still checked (and count as used), though
    // nothing derives them.
    std::vector<ir::BodyPtr> unused;
    for (const ast::Part& p : el.parts) LowerPartBodies(p, rc, unused);
    in.kind = ir::InstrKind::Ignored;
    body.instrs.push_back(std::move(in));
    return true;
  }
  return false;
}

// A successor that names no operation, rule or CGA operation: a name from an
// import (reported there when the import failed), else an undefined rule or
// an implicit leaf, with the names it may have meant.
void Checker::LowerUnknownName(const ast::Element& el, ir::Body& body, RuleCtx& rc) {
  bool qualified = el.name.find('.') != std::string::npos;
  if (qualified) {
    std::string alias = el.name.substr(0, el.name.rfind('.') + 1);
    auto known = [&](const std::set<std::string>& set) {
      return set.count(rc.mod->prefix + alias) > 0 || set.count(alias) > 0;
    };
    if (known(failed_imports_)) {
      // Already reported at the import.
      AddLeaf(el, body, rc);
      return;
    }
    if (!known(import_aliases_)) {
      diags_.Emit(DiagKind::UndefinedImport, el.name_span, alias.substr(0, alias.size() - 1));
      AddLeaf(el, body, rc);
      return;
    }
  }
  if (MayComeFromFailedImport(el.name, *rc.mod)) {
    AddLeaf(el, body, rc);
    return;
  }
  std::vector<std::string> candidates = NamesOf(rule_names_);
  if (el.has_parens && !qualified) {
    // CGA makes a shape no rule matches a leaf, whatever its arguments
    // (CityEngine warns that the rule is not defined and generates).
    const size_t n = el.args.size();
    diags_.Emit(DiagKind::ImplicitLeafCall, el.name_span, el.name,
                n == 0 ? std::string("no arguments") : fmt::format("{} argument{}", n, n == 1 ? "" : "s"),
                DidYouMean(el.name, candidates));
    AddLeaf(el, body, rc);
    return;
  }
  if (qualified) {
    Diagnostic& d = diags_.Emit(DiagKind::UndefinedRule, el.name_span, el.name);
    d.hint = DidYouMean(el.name, candidates).empty() ? std::string() : DidYouMean(el.name, candidates).substr(2);
    AddLeaf(el, body, rc);
    return;
  }
  diags_.Emit(DiagKind::ImplicitLeaf, el.name_span, el.name, el.name, DidYouMean(el.name, candidates));
  AddLeaf(el, body, rc);
}

// True when a name is an attr, const or parameter visible in the rule.
bool Checker::IsValueName(const std::string& name, const RuleCtx& rc) const {
  if (Lookup(attr_names_, name, *rc.mod) >= 0) return true;
  const std::vector<ast::Param>* params = rc.decl ? &rc.decl->params : nullptr;
  return params && std::any_of(params->begin(), params->end(), [&](const ast::Param& p) { return p.name == name; });
}

void Checker::LowerPartBodies(const ast::Part& p, RuleCtx& rc, std::vector<ir::BodyPtr>& out) {
  for (const ast::Part& q : p.group) LowerPartBodies(q, rc, out);
  if (p.body) {
    KnownSize none{};
    out.push_back(LowerBody(*p.body, rc, none));
  }
}

// CGA block operations splitgram approximates, with a warning: splitArea
// splits by length (the same on a rectangle), and the others (innerRectangle,
// shapeL/U/O, setbackPerEdge, setbackToArea, splitAndSetbackPerimeter,
// inline) give the whole shape to their first part. False for the rest.
bool Checker::LowerApproximatedBlock(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
  if (el.name == "splitArea") {
    diags_.Emit(DiagKind::Approximated, el.name_span, el.name, "a split by length",
                "the same as by area on a rectangle");
    LowerOperation(ir::OpKind::Split, el, body, rc, known);
    return true;
  }
  if (el.parts.empty()) return false;
  const ast::Part* first = &el.parts[0];
  while (first->kind == ast::Part::Kind::Group && !first->group.empty()) first = &first->group[0];
  if (!first->body) return false;
  diags_.Emit(DiagKind::Approximated, el.name_span, el.name, "the whole shape to its first part",
              "splitgram does not compute this operation");
  ExprCtx ctx = ExprContextOf(rc);
  for (const ast::Arg& a : el.args) {
    if (a.value->kind != ast::ExprKind::Name || Lookup(attr_names_, a.value->text, *rc.mod) >= 0) {
      LowerExpr(*a.value, ctx);  // checked, for names and types
    }
  }
  // comp(f) { all = First }: the shape, unchanged, as one successor.
  ir::Instr in;
  in.kind = ir::InstrKind::Operation;
  in.op = ir::OpKind::Comp;
  in.span = el.span;
  ir::Arg f;
  f.keyword = 0;
  in.args.push_back(std::move(f));
  ir::SelectorCase all;
  all.selector = ir::Selector::All;
  all.merged = true;
  all.name = "all";
  all.span = first->span;
  bool saved = rc.reducing;
  rc.reducing = true;
  KnownSize none{};
  all.body = LowerBody(*first->body, rc, none);
  std::vector<ir::BodyPtr> unused;
  for (size_t i = 1; i < el.parts.size(); ++i) LowerPartBodies(el.parts[i], rc, unused);
  rc.reducing = saved;
  in.cases.push_back(std::move(all));
  body.has_successors = true;
  known = {};
  body.instrs.push_back(std::move(in));
  return true;
}

void Checker::AddLeaf(const ast::Element& el, ir::Body& body, RuleCtx& rc) {
  ir::Instr in;
  in.kind = ir::InstrKind::Leaf;
  in.span = el.span;
  in.target = AddSymbol(el.name, p_->rules[rc.rule].name, el.name_span);
  body.has_successors = true;
  body.instrs.push_back(std::move(in));
}

void Checker::LowerRuleCall(const ast::Element& el, int rule, ir::Body& body, RuleCtx& rc) {
  ir::Instr in;
  in.kind = ir::InstrKind::Call;
  in.span = el.span;
  in.target = static_cast<uint32_t>(rule);
  const ir::Rule& target = p_->rules[rule];
  ExprCtx ctx = ExprContextOf(rc);
  for (const ast::Arg& a : el.args) {
    if (a.relative) {
      diags_.Emit(DiagKind::RelativeNotAllowed, a.span);
    }
    in.call_args.push_back(LowerExpr(*a.value, ctx));
  }
  if (in.call_args.size() != target.params.size()) {
    int n = static_cast<int>(target.params.size());
    Diagnostic& d =
        diags_.Emit(DiagKind::WrongArity, el.span, el.name, ArityText(n, n), static_cast<int>(in.call_args.size()));
    d.labels.push_back({target.span, fmt::format("`{}` is defined here", target.name)});
    in.call_args.resize(target.params.size());
    for (auto& a : in.call_args) {
      if (!a) a = Const(ir::Value::Float(0), el.span);
    }
  }
  edges_[rc.rule].push_back({rule, rc.reducing, el.span});
  body.has_successors = true;
  body.instrs.push_back(std::move(in));
}

std::vector<Checker::KeywordPlace> Checker::KeywordPlacesOf(ir::OpKind op) {
  switch (op) {
    case ir::OpKind::TranslateCga:
    case ir::OpKind::RotateCga:
      return {{0, 0, 1, "`rel` or `abs`"}, {1, 2, 5, "`scope`, `world`, `object` or `pivot`"}};
    case ir::OpKind::Scatter:
      return {{0, 0, 2, "`surface`, `volume` or `scope`"},
              {2, 3, 4, "`uniform` or `gaussian`"},
              {3, 5, 11, "`center`, `front`, `back`, `left`, `right`, `top` or `bottom`"}};
    case ir::OpKind::NormalizeUV:
      return {{1, 0, 3, "`uv`, `uvUniform`, `u` or `v`"}, {2, 4, 5, "`separatePerFace` or `collectiveAllFaces`"}};
    case ir::OpKind::Insert:
      return {{1, 0, 1, "`yUp` or `zUp`"},
              {2, 2, 4, "`alignSizeAndPosition`, `keepSizeAndPosition` or `keepSizeAlignPosition`"},
              {3, 5, 6, "`numericalCleanup` or `noCleanup`"}};
    default:
      return {};
  }
}

// The texturing operations model uv set 0 (the colour map) only: a
// constant other set, and setupProjection's uwFactor, are reported (W0311).
void Checker::WarnUvSet(ir::OpKind op, const ast::Element& el, const ir::Instr& in) {
  if (!ir::TakesUvSet(op)) return;
  const ir::Expr* set = in.args.empty() ? nullptr : in.args[0].value.get();
  if (set != nullptr && IsConst(*set) && set->constant.type == Type::Float && set->constant.num != 0) {
    diags_.Emit(DiagKind::Approximated, el.args[0].span, ir::InfoOf(op).name, "nothing for this uv set",
                "only uv set 0, the colour map, is modelled");
  }
  if (op == ir::OpKind::SetupProjection && el.args.size() > 6) {
    diags_.Emit(DiagKind::Approximated, el.args[6].span, "setupProjection", "a projection without uwFactor",
                "the w axis does not shift u");
  }
}

// Reports every keyword argument out of its place (E0303); true when none is.
bool Checker::CheckKeywordPlaces(ir::OpKind op, const ast::Element& el, const ir::Instr& in) {
  bool ok = true;
  for (const KeywordPlace& place : KeywordPlacesOf(op)) {
    if (place.arg >= in.args.size()) continue;
    int k = in.args[place.arg].keyword;
    if (k < place.lo || k > place.hi) {
      diags_.Emit(DiagKind::BadAxis, el.args[place.arg].span, KeywordsOf(op)[k], ir::InfoOf(op).name, place.want);
      ok = false;
    }
  }
  return ok;
}

std::vector<std::string> Checker::KeywordsOf(ir::OpKind op) const {
  switch (op) {
    case ir::OpKind::Comp:
      return {"f", "e", "v"};
    case ir::OpKind::Split:
      // unitSpace and uvSpace come with split(u|v, ...), taken as x and y.
      return {"adjust", "noAdjust", "unitSpace", "uvSpace"};
    case ir::OpKind::Center:
      return {"x", "y", "z", "xy", "xz", "yz", "xyz"};
    case ir::OpKind::Offset:
      return {"all", "inside", "border"};
    case ir::OpKind::AlignScopeToAxes:
      return {"x", "y", "z"};
    case ir::OpKind::Rotate:
      return {"scopeOrigin", "scopeCenter"};
    case ir::OpKind::TranslateCga:
    case ir::OpKind::RotateCga:
      // The runtime reads the indices: 0 rel, 1 abs, 2.. the coordinate systems (3 world).
      return {"rel", "abs", "scope", "world", "object", "pivot"};
    case ir::OpKind::AlignScopeToGeometry:
      return {"yUp", "zUp"};
    case ir::OpKind::SetupProjection:
      // The runtime reads the indices: 0-5 scope axes, 6-11 world axes, in this order.
      return {"scope.xy", "scope.xz", "scope.yx", "scope.yz", "scope.zx", "scope.zy",
              "world.xy", "world.xz", "world.yx", "world.yz", "world.zx", "world.zy"};
    case ir::OpKind::Scatter:
      // The runtime reads the indices: 0-2 domains, 3-4 distributions, 5.. the gaussian's centre.
      return {"surface", "volume", "scope", "uniform", "gaussian", "center",
              "front",   "back",   "left",  "right",   "top",      "bottom"};
    case ir::OpKind::Insert:
      // The runtime reads the indices: 0 yUp, 1 zUp, 2.. the insert modes, 5.. the clean-up modes.
      return {
          "yUp",      "zUp", "alignSizeAndPosition", "keepSizeAndPosition", "keepSizeAlignPosition", "numericalCleanup",
          "noCleanup"};
    case ir::OpKind::NormalizeUV:
      // The runtime reads the indices: 0-3 the modes, 4 per face, 5 all faces.
      return {"uv", "uvUniform", "u", "v", "separatePerFace", "collectiveAllFaces"};
    case ir::OpKind::Extrude:
      // Index order matters to the runtime: even = along the face, odd = world up; >= 4 flat top.
      return {"face.normal",         "world.y",         "vertex.normal",         "world.up",
              "face.normal.flatTop", "world.y.flatTop", "vertex.normal.flatTop", "world.up.flatTop"};
    default:
      return {};
  }
}

void Checker::LowerOperation(ir::OpKind op, const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
  const ir::OpInfo& info = ir::InfoOf(op);
  ir::Instr in;
  in.kind = ir::InstrKind::Operation;
  in.op = op;
  in.span = el.span;
  int argc = static_cast<int>(el.args.size());
  if (argc < info.min_args || argc > info.max_args) {
    diags_.Emit(DiagKind::WrongArity, el.span, info.name, ArityText(info.min_args, info.max_args), argc);
    return;
  }
  ExprCtx ctx = ExprContextOf(rc);
  if (op == ir::OpKind::Set) {
    LowerSet(el, in, body, rc, known, ctx);
    return;
  }
  std::deque<ast::Arg> replaced;
  const std::vector<const ast::Arg*> args = ArgsWithKeywordsReplaced(op, el, replaced);
  if (!LowerOperationArgs(op, el, args, in, ctx) || !LowerBlock(op, el, in, body, rc, known)) return;
  UpdateKnownSize(in, known);
  body.instrs.push_back(std::move(in));
}

// The operation's arguments, keywords CGA writes where splitgram takes a
// number or an axis replaced (in `replaced`, which must outlive the result).
std::vector<const ast::Arg*> Checker::ArgsWithKeywordsReplaced(ir::OpKind op, const ast::Element& el,
                                                               std::deque<ast::Arg>& replaced) {
  // alignScopeToGeometry(up, largest|any|index, longest|any|index): the
  // keywords become -1 (largest, longest) or 0 (any).
  std::vector<const ast::Arg*> args_of;
  for (size_t i = 0; i < el.args.size(); ++i) {
    const ast::Expr& v = *el.args[i].value;
    bool word = op == ir::OpKind::AlignScopeToGeometry && i > 0 && v.kind == ast::ExprKind::Name &&
                (v.text == "largest" || v.text == "longest" || v.text == "any" || v.text == "auto" ||
                 v.text.rfind("world.", 0) == 0);
    // split(u|v, unitSpace|uvSpace, uvSet): splitgram has no texture
    // coordinates; u splits along the scope's x, v along its y.
    bool uv = op == ir::OpKind::Split && i == 0 && v.kind == ast::ExprKind::Name && (v.text == "u" || v.text == "v");
    if (!word && !uv) {
      args_of.push_back(&el.args[i]);
      continue;
    }
    if (v.text.rfind("world.", 0) == 0 || v.text == "auto") {
      diags_.Emit(DiagKind::Approximated, v.span, v.text, "the largest face or the longest edge",
                  "world-relative and automatic choices are not computed");
    }
    if (uv) {
      diags_.Emit(DiagKind::Approximated, v.span, fmt::format("split({})", v.text),
                  v.text == "u" ? "a split along the scope's x" : "a split along the scope's y",
                  "splitgram shapes have no texture coordinates");
    }
    ast::Arg& a = replaced.emplace_back();
    a.span = el.args[i].span;
    a.value = std::make_unique<ast::Expr>();
    a.value->span = v.span;
    if (uv) {
      a.value->kind = ast::ExprKind::Name;
      a.value->text = v.text == "u" ? "x" : "y";
    } else {
      a.value->kind = ast::ExprKind::Number;
      a.value->number = v.text == "any" ? 0 : -1;
    }
    args_of.push_back(&a);
  }
  return args_of;
}

// Lowers each argument by its kind and checks what the operation's
// arguments say together; false when one was wrong (reported).
bool Checker::LowerOperationArgs(ir::OpKind op, const ast::Element& el, const std::vector<const ast::Arg*>& args_of,
                                 ir::Instr& in, ExprCtx& ctx) {
  const ir::OpInfo& info = ir::InfoOf(op);
  const int argc = static_cast<int>(el.args.size());
  bool ok = true;
  // CGA's r(scopeCenter, x, y, z): a leading pivot keyword.
  // CGA's extrude(world.y, h): a leading direction keyword.
  const char* kinds = op == ir::OpKind::Rotate && argc == 4    ? "knnn"
                      : op == ir::OpKind::Extrude && argc == 2 ? "kn"
                                                               : info.arg_kinds;
  for (int i = 0; i < argc; ++i) {
    char kind = ir::ArgKindAt(kinds, static_cast<size_t>(i));
    ok &= LowerArg(op, kind, i, *args_of[static_cast<size_t>(i)], in, ctx);
  }
  if (ok && (op == ir::OpKind::RoofGable || op == ir::OpKind::RoofHip) && RoofExtrasSet(op, in)) {
    diags_.Emit(DiagKind::Approximated, el.name_span, info.name, "a roof whose ridges follow the skeleton",
                "`even` is not applied");
  }
  if (ok) WarnUvSet(op, el, in);
  if (ok) ok = CheckKeywordPlaces(op, el, in);
  return ok;
}

// Lowers the operation's block (split parts, comp or setback cases, a
// repeat's or scatter's body); false when it is missing, unexpected or wrong
// (reported).
bool Checker::LowerBlock(ir::OpKind op, const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc,
                         KnownSize& known) {
  const ir::OpInfo& info = ir::InfoOf(op);
  bool wants_block = info.block != ir::BlockKind::None;
  if (wants_block && !el.has_block) {
    diags_.Emit(DiagKind::MissingBlock, el.name_span, info.name);
    return false;
  }
  if (!wants_block && el.has_block) {
    diags_.Emit(DiagKind::UnexpectedBlock, el.name_span, info.name);
    return false;
  }
  switch (info.block) {
    case ir::BlockKind::Split:
      in.axis = static_cast<ir::Axis>(in.args[0].keyword);
      in.repeat_all = el.repeat;
      in.parts = LowerSplitParts(el.parts, in.axis, rc, known, el.repeat);
      CheckSplitFit(in, known, el);
      body.has_successors = true;
      break;
    case ir::BlockKind::Repeat:
      in.axis = static_cast<ir::Axis>(in.args[0].keyword);
      if (el.parts.size() != 1 || el.parts[0].kind != ast::Part::Kind::Sized ||
          el.parts[0].size_kind == ast::SizeKind::Floating) {
        diags_.Emit(DiagKind::SyntaxError, el.span,
                    "`repeat` takes one part: `{ size : body }` (an absolute or ' relative size)");
        return false;
      }
      in.parts = LowerSplitParts(el.parts, in.axis, rc, known, false);
      body.has_successors = true;
      break;
    case ir::BlockKind::Comp:
    case ir::BlockKind::Setback:
      in.cases = LowerSelectorCases(op, el.parts, rc, known, op == ir::OpKind::Comp && in.args[0].keyword == 1);
      if (op == ir::OpKind::Comp && in.args[0].keyword != 0) {
        // Edges and vertices have no faces to merge into one shape.
        for (const ir::SelectorCase& c : in.cases) {
          if (c.merged) {
            diags_.Emit(
                DiagKind::SyntaxError, c.span,
                fmt::format("`selector = body` merges faces; comp({}) makes one shape per {}; write `selector : body`",
                            in.args[0].keyword == 1 ? "e" : "v", in.args[0].keyword == 1 ? "edge" : "vertex"));
          }
        }
      }
      body.has_successors = true;
      break;
    case ir::BlockKind::Bare: {
      if (el.parts.size() != 1 || el.parts[0].key || el.parts[0].kind != ast::Part::Kind::Sized) {
        diags_.Emit(DiagKind::SyntaxError, el.span, fmt::format("`{}` takes one body: `{{ Tree }}`", info.name));
        return false;
      }
      ir::SelectorCase only;
      only.span = el.parts[0].span;
      KnownSize child{};
      bool saved = rc.reducing;
      rc.reducing = true;
      only.body = LowerBody(*el.parts[0].body, rc, child);
      rc.reducing = saved;
      in.cases.push_back(std::move(only));
      body.has_successors = true;
      break;
    }
    case ir::BlockKind::None:
      break;
  }
  return true;
}

// set(material.color, c) (or material.color.rgb), set(material.name, s) and
// set(material.colormap, s) are color(c), material(s) and texture(s);
// set(material.color.r, v) is color(v, material.color.g, material.color.b)
// (likewise g and b); set(scope.sy, h) is s('1, h, '1). False for any other
// name.
bool Checker::LowerSetShapeAttr(const std::string& name, const ast::Element& el, ir::Instr& in, ir::Body& body,
                                KnownSize& known, ExprCtx& ctx) {
  const bool colour = name == "material.color" || name == "material.color.rgb";
  if (colour || name == "material.name" || name == "material.colormap") {
    const ir::OpKind as = colour                    ? ir::OpKind::Color
                          : name == "material.name" ? ir::OpKind::Material
                                                    : ir::OpKind::Texture;
    if (LowerArg(as, colour ? 'c' : 's', 0, el.args[1], in, ctx)) {
      in.op = as;
      UpdateKnownSize(in, known);
      body.instrs.push_back(std::move(in));
    }
    return true;
  }
  if (name == "material.color.r" || name == "material.color.g" || name == "material.color.b") {
    const int channel = name.back() == 'r' ? 0 : name.back() == 'g' ? 1 : 2;
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      if (k == channel) {
        ok = LowerArg(ir::OpKind::Color, 'n', 1, el.args[1], in, ctx);
      } else {
        ir::Arg keep;
        keep.value = ShapeAttr(static_cast<ir::ShapeAttrKind>(static_cast<int>(ir::ShapeAttrKind::MaterialColorR) + k),
                               el.args[1].span);
        in.args.push_back(std::move(keep));
      }
    }
    if (ok) {
      in.op = ir::OpKind::Color;
      body.instrs.push_back(std::move(in));
    }
    return true;
  }
  if (name != "scope.sx" && name != "scope.sy" && name != "scope.sz") return false;
  in.op = ir::OpKind::Scale;
  for (int k = 0; k < 3; ++k) {
    ir::Arg arg;
    if (k == name.back() - 'x') {
      arg.value = LowerExpr(*el.args[1].value, ctx);
      arg.relative = el.args[1].relative;
    } else {
      arg.value = Const(ir::Value::Float(1), el.span);
      arg.relative = true;
    }
    in.args.push_back(std::move(arg));
  }
  UpdateKnownSize(in, known);
  body.instrs.push_back(std::move(in));
  return true;
}

// set() of a name no attr has: the other CGA shape attributes are ignored
// with a warning, anything else is undefined.
void Checker::LowerSetUnknown(const std::string& name, const ast::Element& el, ir::Instr& in, ir::Body& body,
                              RuleCtx& rc) {
  static const char* const kShapeAttrPrefixes[] = {"material.",     "trim.",  "comp.", "seedian",
                                                   "initialShape.", "scope.", "pivot."};
  for (const char* prefix : kShapeAttrPrefixes) {
    if (name.rfind(prefix, 0) == 0) {
      diags_.Emit(DiagKind::UnsupportedOperation, el.name_span, fmt::format("set({})", name));
      in.kind = ir::InstrKind::Ignored;
      body.instrs.push_back(std::move(in));
      return;
    }
  }
  if (!MayComeFromFailedImport(name, *rc.mod)) {
    diags_.Emit(DiagKind::UndefinedName, el.args[0].value->span, name, DidYouMean(name, NamesOf(attr_names_)));
  }
}

// set(attr, value), or of a CGA shape attribute (LowerSetShapeAttr).
void Checker::LowerSet(const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc, KnownSize& known,
                       ExprCtx& ctx) {
  const ast::Expr& target = *el.args[0].value;
  if (target.kind != ast::ExprKind::Name) {
    diags_.Emit(DiagKind::BadSetTarget, el.args[0].span, "the first argument of `set` must name an attr");
    return;
  }
  const std::string& name = target.text;
  if (LowerSetShapeAttr(name, el, in, body, known, ctx)) return;
  int a = Lookup(attr_names_, name, *rc.mod);
  if (a < 0) {
    LowerSetUnknown(name, el, in, body, rc);
    return;
  }
  const ir::Attr& attr = p_->attrs[a];
  if (attr.is_const) {
    diags_.Emit(DiagKind::BadSetTarget, target.span, fmt::format("`{}` is a const; only attrs can be set", name));
    return;
  }
  used_attrs_.insert(a);
  ir::Arg key;
  key.keyword = a;
  in.args.push_back(std::move(key));
  if (el.args[1].relative) {
    diags_.Emit(DiagKind::RelativeNotAllowed, el.args[1].span);
    return;
  }
  ir::Arg value;
  value.value = LowerExpr(*el.args[1].value, ctx);
  if (IsPoison(*value.value)) return;
  Type want = attr_types_.count(a) ? attr_types_[a] : Type::Any;
  Type got = value.value->type;
  bool numeric = NumericType(want) && NumericType(got) && want != Type::Bool && got != Type::Bool;
  if (want != Type::Any && got != Type::Any && want != got && !numeric) {
    diags_.Emit(DiagKind::WrongArgType, el.args[1].span, 2, "set",
                fmt::format("a {} like `{}`", ir::TypeName(want), name), ir::TypeName(got));
    return;
  }
  in.args.push_back(std::move(value));
  body.instrs.push_back(std::move(in));
}

bool Checker::LowerArg(ir::OpKind op, char kind, int i, const ast::Arg& a, ir::Instr& in, ExprCtx& ctx) {
  const ir::OpInfo& info = ir::InfoOf(op);
  ir::Arg arg;
  arg.relative = a.relative;
  arg.floating = a.floating && kind == 'r';
  if (a.relative && kind != 'r') {
    diags_.Emit(DiagKind::RelativeNotAllowed, a.span);
    return false;
  }
  if (kind == 'a' || kind == 'k') {
    std::vector<std::string> words = kind == 'a' ? std::vector<std::string>{"x", "y", "z"} : KeywordsOf(op);
    std::string word = a.value->kind == ast::ExprKind::Name ? a.value->text : std::string();
    auto it = std::find(words.begin(), words.end(), word);
    if (it == words.end()) {
      diags_.Emit(DiagKind::BadAxis, a.span, word.empty() ? "this" : word, info.name,
                  fmt::format("one of `{}`", fmt::join(words, "`, `")));
      return false;
    }
    arg.keyword = static_cast<int>(it - words.begin());
    in.args.push_back(std::move(arg));
    return true;
  }
  arg.value = LowerExpr(*a.value, ctx);
  if (IsPoison(*arg.value)) {
    return false;
  }
  Type t = arg.value->type;
  if (kind == 'c' && i == 0 && t == Type::String) {
    float rgb[3];
    if (IsConst(*arg.value) && !ir::ParseColor(arg.value->constant.text(), rgb)) {
      diags_.Emit(DiagKind::BadColor, a.span, arg.value->constant.text());
      return false;
    }
  } else if (kind == 'v') {
    // Any value (print).
  } else if (kind == 'b') {
    if (t != Type::Bool && t != Type::Any) {
      diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a bool", ir::TypeName(t));
      return false;
    }
  } else if (kind == 's') {
    if (t != Type::String && t != Type::Any) {
      diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a string", ir::TypeName(t));
      return false;
    }
  } else if (!NumericType(t) && !(op == ir::OpKind::Setback && t == Type::FloatArray)) {
    // setback also takes one distance per edge (`setback(comp(fe) { ... })`).
    diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a number", ir::TypeName(t));
    return false;
  }
  in.args.push_back(std::move(arg));
  return true;
}

std::vector<ir::SplitPart> Checker::LowerSplitParts(const std::vector<ast::Part>& parts, ir::Axis axis, RuleCtx& rc,
                                                    const KnownSize& known, bool in_repeat) {
  std::vector<ir::SplitPart> out;
  bool saved = rc.reducing;
  rc.reducing = true;
  for (const ast::Part& p : parts) {
    ir::SplitPart sp;
    sp.span = p.span;
    if (p.kind == ast::Part::Kind::Group) {
      sp.group = true;
      sp.parts = LowerSplitParts(p.group, axis, rc, known, true);
      out.push_back(std::move(sp));
      continue;
    }
    sp.kind = static_cast<ir::SizeKind>(p.size_kind);
    if (!p.key) {
      diags_.Emit(DiagKind::SyntaxError, p.span, "a split part needs a size: `size : body`");
      continue;
    }
    if (p.merged) {
      diags_.Emit(DiagKind::SyntaxError, p.span, "`size = body` is for comp selectors; a split part is `size : body`");
    }
    ExprCtx ctx = ExprContextOf(rc);
    sp.size = LowerExpr(*p.key, ctx);
    if (!IsPoison(*sp.size) && !NumericType(sp.size->type)) {
      diags_.Emit(DiagKind::WrongArgType, p.key->span, 1, "split size", "a number", ir::TypeName(sp.size->type));
      sp.size = Poison(p.key->span);
    }
    KnownSize child = known;
    int k = static_cast<int>(axis);
    child[k].reset();
    if (IsConst(*sp.size)) {
      if (sp.kind == ir::SizeKind::Absolute && !in_repeat) {
        child[k] = sp.size->constant.num;
      } else if (sp.kind == ir::SizeKind::Relative && known[k]) {
        child[k] = sp.size->constant.num * *known[k];
      }
    }
    sp.body = LowerBody(*p.body, rc, child);
    out.push_back(std::move(sp));
  }
  rc.reducing = saved;
  return out;
}

void Checker::CheckSplitFit(const ir::Instr& in, const KnownSize& known, const ast::Element& el) {
  int k = static_cast<int>(in.axis);
  if (!known[k] || in.repeat_all) {
    return;
  }
  double sum = 0;
  for (const ir::SplitPart& p : in.parts) {
    if (p.group || p.kind == ir::SizeKind::Floating || !IsConst(*p.size)) {
      return;
    }
    sum += p.kind == ir::SizeKind::Relative ? p.size->constant.num * *known[k] : p.size->constant.num;
  }
  if (sum > *known[k] * (1 + 1e-9) + 1e-9) {
    static const char* kAxes[] = {"x", "y", "z"};
    diags_.Emit(DiagKind::SplitDoesNotFit, el.span, ir::Value::Float(sum).ToString(),
                ir::Value::Float(*known[k]).ToString(), kAxes[k]);
  }
}

void Checker::UpdateKnownSize(const ir::Instr& in, KnownSize& known) {
  if (in.op == ir::OpKind::Scale) {
    for (int k = 0; k < 3; ++k) {
      const ir::Arg& a = in.args[k];
      if (!IsConst(*a.value)) {
        known[k].reset();
      } else if (a.relative) {
        known[k] = known[k] ? std::optional<double>(*known[k] * a.value->constant.num) : std::nullopt;
      } else {
        known[k] = a.value->constant.num;
      }
    }
  } else if (in.op != ir::OpKind::Translate && in.op != ir::OpKind::Color && in.op != ir::OpKind::Material &&
             in.op != ir::OpKind::Print && in.op != ir::OpKind::Center && in.op != ir::OpKind::Insert &&
             !((in.op == ir::OpKind::PrimitiveCube || in.op == ir::OpKind::PrimitiveQuad) && in.args.empty()) &&
             in.op != ir::OpKind::Split && in.op != ir::OpKind::Comp && in.op != ir::OpKind::Setback &&
             in.op != ir::OpKind::Repeat) {
    known = {};
  }
}

// The selector a word names for comp or setback (`front`, `world.up`,
// `street.side`); false when it names none.
bool Checker::SelectorOfWord(const std::string& written, ir::OpKind op, bool edges, ir::SelectorCase& sc) {
  using S = ir::Selector;
  static const std::vector<std::pair<std::string, S>> kComp = {
      {"front", S::Front},   {"back", S::Back},         {"left", S::Left},
      {"right", S::Right},   {"top", S::Top},           {"bottom", S::Bottom},
      {"side", S::Side},     {"vertical", S::Vertical}, {"horizontal", S::Horizontal},
      {"inside", S::Inside}, {"border", S::Border},     {"all", S::All},
      {"aslant", S::Aslant}, {"nutant", S::Nutant},     {"eave", S::Eave},
      {"ridge", S::Ridge},   {"hip", S::Hip},           {"valley", S::Valley}};
  // CGA's world directions (x east, y up, z south).
  static const std::vector<std::pair<std::string, S>> kWorld = {{"up", S::Top},     {"down", S::Bottom},
                                                                {"north", S::Back}, {"south", S::Front},
                                                                {"east", S::Right}, {"west", S::Left}};
  static const std::vector<std::pair<std::string, S>> kSetback = {
      {"front", S::Front}, {"back", S::Back}, {"left", S::Left},          {"right", S::Right},
      {"side", S::Side},   {"all", S::All},   {"remainder", S::Remainder}};
  const auto& table = op == ir::OpKind::Comp ? kComp : kSetback;
  std::string word = written;
  if (word.rfind("world.", 0) == 0) {
    sc.world = true;
    word = word.substr(6);
    auto w = std::find_if(kWorld.begin(), kWorld.end(), [&](auto& e) { return e.first == word; });
    if (w != kWorld.end()) word = NameOf(w->second);
  } else if (word.rfind("object.", 0) == 0 || word.rfind("street.", 0) == 0) {
    // Relative to the initial shape (object) or its street edge: taken
    // relative to the current scope (docs/cga-coverage.md).
    word = word.substr(7);
  }
  auto it = std::find_if(table.begin(), table.end(), [&](auto& e) { return e.first == word; });
  if (it == table.end()) return false;
  if (sc.world && (it->second == S::Inside || it->second == S::Border || it->second == S::All)) return false;
  bool edge_only = it->second == S::Eave || it->second == S::Ridge || it->second == S::Hip || it->second == S::Valley;
  if (edge_only && !edges) return false;
  sc.selector = it->second;
  return true;
}

void Checker::ReportBadSelector(ir::OpKind op, const ast::Expr* key, Span span) {
  static const char* const kComp =
      "`front`, `back`, `left`, `right`, `top`, `bottom`, `side`, `vertical`, "
      "`horizontal`, `inside`, `border`, `all`, `aslant`, `nutant`, `eave`, `ridge`, "
      "`hip`, `valley` (eave, ridge, hip and valley in comp(e) only), a face index, or "
      "`world.`, `object.` or `street.` before a direction";
  static const char* const kSetback =
      "`front`, `back`, `left`, `right`, `side`, `all`, `remainder`, or "
      "`world.`, `object.` or `street.` before a direction";
  diags_.Emit(DiagKind::BadSelector, key ? key->span : span,
              key && key->kind == ast::ExprKind::Name ? key->text : "this", ir::InfoOf(op).name,
              fmt::format("one of {}", op == ir::OpKind::Comp ? kComp : kSetback));
}

std::vector<ir::SelectorCase> Checker::LowerSelectorCases(ir::OpKind op, const std::vector<ast::Part>& parts,
                                                          RuleCtx& rc, const KnownSize& known, bool edges) {
  using S = ir::Selector;
  std::vector<ir::SelectorCase> out;
  bool saved = rc.reducing;
  rc.reducing = true;
  for (const ast::Part& p : parts) {
    ir::SelectorCase sc;
    sc.span = p.span;
    sc.merged = p.merged;
    bool ok = p.kind == ast::Part::Kind::Sized && p.size_kind == ast::SizeKind::Absolute && p.key;
    bool named = ok && p.key->kind == ast::ExprKind::Name;
    if (named && SelectorOfWord(p.key->text, op, edges, sc)) {
      sc.name = p.key->text;
    } else if (ok && op == ir::OpKind::Comp && p.key->kind == ast::ExprKind::Number) {
      sc.selector = S::Index;
      sc.index = static_cast<int>(p.key->number);
      sc.name = fmt::format("{}", sc.index);
    } else if (ok && op == ir::OpKind::Comp && (!named || IsValueName(p.key->text, rc))) {
      // A face index computed per shape (`inxe1 + 1 = Glass`, a const).
      ExprCtx ctx = ExprContextOf(rc);
      sc.index_expr = LowerExpr(*p.key, ctx);
      sc.selector = S::Index;
      sc.name = "index";
      if (!IsPoison(*sc.index_expr) && !NumericType(sc.index_expr->type)) {
        diags_.Emit(DiagKind::WrongArgType, p.key->span, 1, "face index", "a number",
                    ir::TypeName(sc.index_expr->type));
      }
    } else {
      ok = false;
    }
    if (!ok) {
      ReportBadSelector(op, p.key.get(), p.span);
      continue;
    }
    KnownSize child{};
    (void)known;
    sc.body = p.body ? LowerBody(*p.body, rc, child) : std::make_unique<ir::Body>();
    out.push_back(std::move(sc));
  }
  rc.reducing = saved;
  return out;
}

}  // namespace sg::check
