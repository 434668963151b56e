// The checker, expressions: names, calls of built-ins and functions, the
// comp() function, chance, arrays and indexing, operators with their types;
// constants are folded as they are lowered.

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

ir::ExprPtr Checker::Poison(Span span) {
  auto e = std::make_unique<ir::Expr>();
  e->op = ir::ExprOp::Const;
  e->type = Type::Error;
  e->span = span;
  return e;
}

ir::ExprPtr Checker::Const(ir::Value v, Span span) {
  auto e = std::make_unique<ir::Expr>();
  e->op = ir::ExprOp::Const;
  e->type = v.type;
  e->constant = std::move(v);
  e->span = span;
  return e;
}

ir::ExprPtr Checker::LowerExpr(const ast::Expr& e, ExprCtx& ctx) {
  switch (e.kind) {
    case ast::ExprKind::Error:
      return Poison(e.span);
    case ast::ExprKind::Number:
      return Const(ir::Value::Float(e.number), e.span);
    case ast::ExprKind::String:
      return Const(ir::Value::String(e.text), e.span);
    case ast::ExprKind::Bool:
      return Const(ir::Value::Bool(e.boolean), e.span);
    case ast::ExprKind::Name:
      return LowerName(e, ctx);
    case ast::ExprKind::Call:
      return LowerCall(e, ctx);
    case ast::ExprKind::Unary:
    case ast::ExprKind::Binary:
    case ast::ExprKind::Ternary:
      return LowerOperator(e, ctx);
    case ast::ExprKind::Array:
      return LowerArray(e, ctx);
    case ast::ExprKind::Index:
      return LowerIndex(e, ctx);
    case ast::ExprKind::Chance:
      return LowerChance(e, ctx);
    case ast::ExprKind::CompFunction:
      return LowerCompFunction(e, ctx);
  }
  return Poison(e.span);
}

// CGA's comp function `comp(fe) { street.front : 5 | all : 2 }`: a float
// array, one value per face (f) or per edge of the first face (fe), each
// from the first selector that takes it (0 when none does).
ir::ExprPtr Checker::LowerCompFunction(const ast::Expr& e, ExprCtx& ctx) {
  if (e.text != "comp") {
    diags_.Emit(
        DiagKind::SyntaxError, e.name_span,
        fmt::format("`{}(...) {{ ... }}` is not a function; only `comp(f|fe) {{ selector : value }}` is", e.text));
    return Poison(e.span);
  }
  const ast::Expr& what = *e.args[0];
  std::string word = what.kind == ast::ExprKind::Name ? what.text : std::string();
  if (word != "f" && word != "fe") {
    diags_.Emit(DiagKind::BadAxis, what.span, word.empty() ? "this" : word, "comp", "`f` or `fe`");
    return Poison(e.span);
  }
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::CompValues;
  x->type = Type::FloatArray;
  x->index = word == "fe" ? 1 : 0;
  x->span = e.span;
  bool ok = true;
  for (size_t i = 1; i + 1 < e.args.size(); i += 2) {
    const ast::Expr& key = *e.args[i];
    ir::SelectorCase sc;
    bool named = key.kind == ast::ExprKind::Name;
    ir::OpKind as = word == "fe" ? ir::OpKind::Setback : ir::OpKind::Comp;
    if (!named || !SelectorOfWord(key.text, as, false, sc) || sc.selector == ir::Selector::Remainder) {
      ReportBadSelector(as, &key, key.span);
      ok = false;
      continue;
    }
    double code = static_cast<double>(static_cast<int>(sc.selector) * 2 + (sc.world ? 1 : 0));
    x->args.push_back(Const(ir::Value::Float(code), key.span));
    ir::ExprPtr v = LowerExpr(*e.args[i + 1], ctx);
    if (!IsPoison(*v) && !NumericType(v->type)) {
      diags_.Emit(DiagKind::WrongArgType, v->span, (i + 1) / 2, "comp", "a number", ir::TypeName(v->type));
      ok = false;
    }
    x->args.push_back(std::move(v));
  }
  return ok ? std::move(x) : Poison(e.span);
}

// `30% : a 20% : b else : c`: percentages are numbers that sum to at most 100;
// the value draws from the shape's random stream (an attr's or const's from
// the start shape's, once: CGA evaluates both before any rule).
ir::ExprPtr Checker::LowerChance(const ast::Expr& e, ExprCtx& ctx) {
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::Chance;
  x->span = e.span;
  double sum = 0;
  bool all_const = true;
  Type type = Type::Error;
  for (size_t i = 0; i < e.args.size(); ++i) {
    x->args.push_back(LowerExpr(*e.args[i], ctx));
    const ir::Expr& a = *x->args.back();
    if (IsPoison(a)) return Poison(e.span);
    bool odds = i + 1 < e.args.size() && i % 2 == 0;
    if (odds) {
      if (!NumericType(a.type)) {
        diags_.Emit(DiagKind::TypeMismatch, a.span,
                    fmt::format("a percentage must be a number, not {}", ir::TypeName(a.type)));
        return Poison(e.span);
      }
      if (IsConst(a)) {
        if (a.constant.num < 0) {
          diags_.Emit(DiagKind::ProbabilityNegative, a.span, a.constant.ToString());
          return Poison(e.span);
        }
        sum += a.constant.num;
      } else {
        all_const = false;
      }
    } else {
      type = type == Type::Error ? a.type : type == a.type ? type : Type::Any;
    }
  }
  if (all_const && sum > 100 + 1e-9) {
    diags_.Emit(DiagKind::ProbabilityOver100, e.span, ir::Value::Float(sum).ToString());
    return Poison(e.span);
  }
  x->type = type == Type::Error ? Type::Any : type;
  return x;
}

// Folds an array literal or index whose operands are constant; reports why
// it cannot be formed (mixed item types, an index outside the array).
ir::ExprPtr Checker::FoldArrayOp(ir::ExprPtr x) {
  if (!std::all_of(x->args.begin(), x->args.end(), [](auto& a) { return IsConst(*a); })) {
    return x;
  }
  std::vector<ir::Value> vals;
  for (auto& a : x->args) vals.push_back(a->constant);
  ir::EvalResult r = x->op == ir::ExprOp::MakeArray ? ir::MakeArrayValue(vals.data(), vals.size(), x->index)
                                                    : ir::IndexValue(vals[0], vals.data() + 1, vals.size() - 1);
  if (!r.ok()) {
    diags_.Emit(DiagKind::BadArrayValue, x->span, r.error);
    return Poison(x->span);
  }
  return Const(r.value, x->span);
}

ir::ExprPtr Checker::LowerArray(const ast::Expr& e, ExprCtx& ctx) {
  for (size_t r = 1; r < e.row_sizes.size(); ++r) {
    if (e.row_sizes[r] != e.row_sizes[0]) {
      diags_.Emit(DiagKind::RaggedArray, e.span, r + 1, e.row_sizes[r], e.row_sizes[0]);
      return Poison(e.span);
    }
  }
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::MakeArray;
  x->index = static_cast<uint32_t>(std::max<size_t>(e.row_sizes.size(), 1));
  x->span = e.span;
  Type element = Type::Any;
  for (const auto& a : e.args) {
    x->args.push_back(LowerExpr(*a, ctx));
    const ir::Expr& item = *x->args.back();
    if (IsPoison(item)) return Poison(e.span);
    Type t = ir::IsArray(item.type) ? ir::ElementOf(item.type) : item.type;
    if (t == Type::Any) continue;
    if (element == Type::Any) element = t;
    if (t != element) {
      diags_.Emit(DiagKind::TypeMismatch, item.span,
                  fmt::format("array items must all have one type: this one is {}, the items before it {}",
                              ir::TypeName(t), ir::TypeName(element)));
      return Poison(e.span);
    }
  }
  // `[]` is an empty float array; items of unknown type leave the type open.
  x->type = element != Type::Any ? ir::ArrayOf(element) : e.args.empty() ? Type::FloatArray : Type::Any;
  return FoldArrayOp(std::move(x));
}

ir::ExprPtr Checker::LowerIndex(const ast::Expr& e, ExprCtx& ctx) {
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::Index;
  x->span = e.span;
  for (const auto& a : e.args) {
    x->args.push_back(LowerExpr(*a, ctx));
    if (IsPoison(*x->args.back())) return Poison(e.span);
  }
  Type base = x->args[0]->type;
  if (!ir::IsArray(base) && base != Type::Any) {
    diags_.Emit(DiagKind::TypeMismatch, x->args[0]->span,
                fmt::format("only arrays can be indexed, not {}", ir::TypeName(base)));
    return Poison(e.span);
  }
  Type index = x->args[1]->type;
  bool picks = index == Type::FloatArray || index == Type::BoolArray;
  for (size_t i = 1; i < x->args.size(); ++i) {
    Type t = x->args[i]->type;
    bool ok = NumericType(t) || (x->args.size() == 2 && picks);
    if (!ok) {
      diags_.Emit(DiagKind::TypeMismatch, x->args[i]->span,
                  fmt::format("an array index must be a number{}, not {}",
                              x->args.size() == 2 ? ", an index array or a bool mask" : "", ir::TypeName(t)));
      return Poison(e.span);
    }
  }
  x->type = picks ? base : ir::ElementOf(base);
  return FoldArrayOp(std::move(x));
}

ir::ExprPtr Checker::LowerName(const ast::Expr& e, ExprCtx& ctx) {
  if (ctx.params != nullptr) {
    for (size_t i = 0; i < ctx.params->size(); ++i) {
      if ((*ctx.params)[i].name == e.text) {
        auto x = std::make_unique<ir::Expr>();
        x->op = ir::ExprOp::Param;
        x->type = Type::Any;
        x->index = static_cast<uint32_t>(i);
        x->span = e.span;
        return x;
      }
    }
  }
  int a = Lookup(attr_names_, e.text, *ctx.mod);
  if (a >= 0) {
    used_attrs_.insert(a);
    if (ctx.attr >= 0) {
      attr_deps_[ctx.attr].push_back(a);
    }
    const ir::Attr& attr = p_->attrs[a];
    if (attr.is_const && attr.init && IsConst(*attr.init)) {
      return Const(attr.init->constant, e.span);
    }
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::Attr;
    x->type = attr_types_.count(a) ? attr_types_[a] : Type::Any;
    x->index = static_cast<uint32_t>(a);
    x->span = e.span;
    return x;
  }
  if (auto sa = ir::FindShapeAttr(e.text)) {
    return ShapeAttr(*sa, e.span);
  }
  if (e.text.find('.') != std::string::npos &&
      (e.text.rfind("scope.", 0) == 0 || e.text.rfind("split.", 0) == 0 || e.text.rfind("comp.", 0) == 0)) {
    diags_.Emit(DiagKind::UnknownShapeAttr, e.span, e.text);
    return Poison(e.span);
  }
  // CGA calls a function without parameters by its bare name
  // (`texture(getRandomMap)`, `~rand`).
  auto builtin = ir::FindBuiltin(e.text);
  int f = LookupArity(function_names_, e.text, 0, *ctx.mod, false);
  if ((f >= 0 && p_->functions[f].params.empty()) || (builtin && ir::InfoOf(*builtin).min_args == 0)) {
    ast::Expr call;
    call.kind = ast::ExprKind::Call;
    call.span = e.span;
    call.name_span = e.span;
    call.text = e.text;
    return LowerCall(call, ctx);
  }
  if (MayComeFromFailedImport(e.text, *ctx.mod)) return Poison(e.span);
  std::vector<std::string> candidates = NamesOf(attr_names_);
  if (ctx.params != nullptr) {
    for (const ast::Param& p : *ctx.params) candidates.push_back(p.name);
  }
  diags_.Emit(DiagKind::UndefinedName, e.span, e.text, DidYouMean(e.text, candidates));
  return Poison(e.span);
}

// In an attr or const, a shape attribute reads the start shape (CGA
// evaluates both once, before any rule is applied).
ir::ExprPtr Checker::ShapeAttr(ir::ShapeAttrKind kind, Span span) {
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::ShapeAttr;
  bool text = kind == ir::ShapeAttrKind::CompSel || kind == ir::ShapeAttrKind::InitialStartRule ||
              kind == ir::ShapeAttrKind::InitialName || kind == ir::ShapeAttrKind::MaterialName ||
              kind == ir::ShapeAttrKind::MaterialColorRgb;
  x->type = text ? Type::String : Type::Float;
  x->index = static_cast<uint32_t>(kind);
  x->span = span;
  return x;
}

// A call of a built-in: its arity and argument types, the approximations it
// stands for, folded when pure and constant.
ir::ExprPtr Checker::LowerBuiltinCall(const ast::Expr& e, ir::BuiltinKind b, std::vector<ir::ExprPtr> args,
                                      bool poisoned) {
  int argc = static_cast<int>(args.size());
  const ir::BuiltinInfo& info = ir::InfoOf(b);
  if (argc < info.min_args || argc > info.max_args) {
    diags_.Emit(DiagKind::WrongArity, e.span, e.text, ArityText(info.min_args, info.max_args), argc);
    return Poison(e.span);
  }
  if (poisoned) {
    return Poison(e.span);
  }
  if (b == ir::BuiltinKind::GeometryDu || b == ir::BuiltinKind::GeometryDv) {
    diags_.Emit(DiagKind::Approximated, e.span, e.text, "the scope's extent in unitSpace and 1 in uvSpace",
                "splitgram shapes have no texture coordinates");
  }
  if (b >= ir::BuiltinKind::GeometryUMin && b <= ir::BuiltinKind::GeometryVMax) {
    bool low = b == ir::BuiltinKind::GeometryUMin || b == ir::BuiltinKind::GeometryVMin;
    diags_.Emit(DiagKind::Approximated, e.span, e.text, low ? "0" : "1",
                "splitgram shapes have no texture coordinates");
  }
  if (b >= ir::BuiltinKind::Inside && b <= ir::BuiltinKind::MinimumDistance) {
    diags_.Emit(DiagKind::Approximated, e.span, e.text, b == ir::BuiltinKind::MinimumDistance ? "1e9" : "false",
                "splitgram has no occlusion queries: no other shape is ever near");
  }
  for (int i = 0; i < argc; ++i) {
    char k = ir::ArgKindAt(info.args, static_cast<size_t>(i));
    Type t = args[i]->type;
    bool single = b == ir::BuiltinKind::ToFloat || b == ir::BuiltinKind::ToBool || b == ir::BuiltinKind::Len;
    const char* want = k == 'n' ? "a number" : k == 'a' ? "an array" : single ? "a single value" : nullptr;
    bool ok = k == 'n' ? NumericType(t) : k == 'a' ? (ir::IsArray(t) || t == Type::Any) : !(single && ir::IsArray(t));
    if (!ok) {
      diags_.Emit(DiagKind::WrongArgType, args[i]->span, i + 1, e.text, want, ir::TypeName(t));
      return Poison(e.span);
    }
  }
  bool all_const = ir::IsPure(b) && std::all_of(args.begin(), args.end(), [](auto& a) { return IsConst(*a); });
  if (all_const) {
    std::vector<ir::Value> vals;
    for (auto& a : args) vals.push_back(a->constant);
    ir::EvalResult r = ir::ApplyBuiltin(b, vals.data(), vals.size());
    if (r.ok()) {
      return Const(r.value, e.span);
    }
  }
  auto x = std::make_unique<ir::Expr>();
  x->op = ir::ExprOp::Builtin;
  // transpose keeps its argument's type.
  x->type = info.result == Type::Any && argc > 0 ? args[0]->type : info.result;
  x->index = static_cast<uint32_t>(b);
  x->args = std::move(args);
  x->span = e.span;
  return x;
}

ir::ExprPtr Checker::LowerCall(const ast::Expr& e, ExprCtx& ctx) {
  std::vector<ir::ExprPtr> args;
  bool poisoned = false;
  int f = LookupArity(function_names_, e.text, e.args.size(), *ctx.mod, false);
  // A built-in's keyword argument (`assetInfo(a, sx)`, `inside(inter)`) is
  // its name as a string, unless a user function shadows the built-in.
  auto keyword_builtin = f < 0 ? ir::FindBuiltin(e.text) : std::nullopt;
  for (size_t i = 0; i < e.args.size(); ++i) {
    const ast::Expr& a = *e.args[i];
    bool keyword =
        keyword_builtin && ir::ArgKindAt(ir::InfoOf(*keyword_builtin).args, i) == 'k' && a.kind == ast::ExprKind::Name;
    args.push_back(keyword ? Const(ir::Value::String(a.text), a.span) : LowerExpr(a, ctx));
    poisoned |= IsPoison(*args.back());
  }
  int argc = static_cast<int>(args.size());
  if (f >= 0) {
    used_functions_.insert(f);
    const ir::Function& fn = p_->functions[f];
    if (argc != static_cast<int>(fn.params.size())) {
      diags_.Emit(DiagKind::WrongArity, e.span, e.text,
                  ArityText(static_cast<int>(fn.params.size()), static_cast<int>(fn.params.size())), argc);
      return Poison(e.span);
    }
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::Function;
    x->type = Type::Any;
    x->index = static_cast<uint32_t>(f);
    x->args = std::move(args);
    x->span = e.span;
    return x;
  }
  if (auto b = ir::FindBuiltin(e.text)) return LowerBuiltinCall(e, *b, std::move(args), poisoned);
  if (auto sa = ir::FindShapeAttr(e.text); sa && argc == 0) {
    return ShapeAttr(*sa, e.span);
  }
  if (MayComeFromFailedImport(e.text, *ctx.mod)) return Poison(e.span);
  std::vector<std::string> candidates = NamesOf(function_names_);
  for (int i = 0; i < ir::kBuiltinCount; ++i) {
    candidates.push_back(ir::InfoOf(static_cast<ir::BuiltinKind>(i)).name);
  }
  diags_.Emit(DiagKind::UndefinedFunction, e.name_span, e.text, DidYouMean(e.text, candidates));
  return Poison(e.span);
}

ir::ExprOp Checker::IrOp(ast::Op op) {
  switch (op) {
    case ast::Op::Neg:
      return ir::ExprOp::Neg;
    case ast::Op::Not:
      return ir::ExprOp::Not;
    case ast::Op::Add:
      return ir::ExprOp::Add;
    case ast::Op::Sub:
      return ir::ExprOp::Sub;
    case ast::Op::Mul:
      return ir::ExprOp::Mul;
    case ast::Op::Div:
      return ir::ExprOp::Div;
    case ast::Op::Mod:
      return ir::ExprOp::Mod;
    case ast::Op::Lt:
      return ir::ExprOp::Lt;
    case ast::Op::Le:
      return ir::ExprOp::Le;
    case ast::Op::Gt:
      return ir::ExprOp::Gt;
    case ast::Op::Ge:
      return ir::ExprOp::Ge;
    case ast::Op::Eq:
      return ir::ExprOp::Eq;
    case ast::Op::Ne:
      return ir::ExprOp::Ne;
    case ast::Op::And:
      return ir::ExprOp::And;
    case ast::Op::Or:
      return ir::ExprOp::Or;
    default:
      return ir::ExprOp::Add;
  }
}

// The type of an operator with an array operand: `==` and `!=` compare whole
// arrays, `&&` and `||` take none, the others apply item by item.
Type Checker::ArrayOperatorType(const ast::Expr& e, ir::ExprOp op, const std::vector<ir::ExprPtr>& args) {
  auto item = [](Type t) { return ir::IsArray(t) ? ir::ElementOf(t) : t; };
  Type l = item(args[0]->type), r = args.size() > 1 ? item(args[1]->type) : Type::Float;
  auto fail = [&](const std::string& what) {
    diags_.Emit(DiagKind::TypeMismatch, e.span, what);
    return Type::Error;
  };
  if (op == ir::ExprOp::Eq || op == ir::ExprOp::Ne) return Type::Bool;
  if (op == ir::ExprOp::And || op == ir::ExprOp::Or) {
    return fail(fmt::format("operator `{}` needs bools, not arrays", ast::OpSpelling(e.op)));
  }
  Type result = ir::ItemType(op, l, r);
  if (result != Type::String && op != ir::ExprOp::Not && (!NumericType(l) || !NumericType(r))) {
    return fail(fmt::format("operator `{}` needs numbers, not {} items", ast::OpSpelling(e.op),
                            ir::TypeName(NumericType(l) ? r : l)));
  }
  return ir::ArrayOf(result);
}

// The type of an operator on scalars, or Error after its diagnostic.
Type Checker::ScalarOperatorType(const ast::Expr& e, ir::ExprOp op, const std::vector<ir::ExprPtr>& args) {
  auto mismatch = [&](const std::string& what) {
    diags_.Emit(DiagKind::TypeMismatch, e.span, what);
    return Type::Error;
  };
  switch (op) {
    case ir::ExprOp::Neg:
      if (!NumericType(args[0]->type)) {
        return mismatch(fmt::format("operator `-` needs a number, not {}", ir::TypeName(args[0]->type)));
      }
      return Type::Float;
    case ir::ExprOp::Add:
      return (args[0]->type == Type::String || args[1]->type == Type::String) ? Type::String
             : (args[0]->type == Type::Any || args[1]->type == Type::Any)     ? Type::Any
                                                                              : Type::Float;
    case ir::ExprOp::Not:
    case ir::ExprOp::Eq:
    case ir::ExprOp::Ne:
    case ir::ExprOp::And:
    case ir::ExprOp::Or:
      return Type::Bool;
    case ir::ExprOp::Select: {
      if (args[0]->type == Type::String || ir::IsArray(args[0]->type)) {
        diags_.Emit(DiagKind::ConditionNotBool, args[0]->span, ir::TypeName(args[0]->type));
        return Type::Error;
      }
      Type a = args[1]->type, b = args[2]->type;
      return a == b ? a : Type::Any;
    }
    default: {
      for (auto& a : args) {
        if (!NumericType(a->type)) {
          return mismatch(
              fmt::format("operator `{}` needs numbers, not {}", ast::OpSpelling(e.op), ir::TypeName(a->type)));
        }
      }
      bool cmp = op == ir::ExprOp::Lt || op == ir::ExprOp::Le || op == ir::ExprOp::Gt || op == ir::ExprOp::Ge;
      return cmp ? Type::Bool : Type::Float;
    }
  }
}

// An operator whose operands are all constants, applied now.
ir::ExprPtr Checker::FoldOperator(const ast::Expr& e, ir::ExprOp op, std::vector<ir::ExprPtr>& args) {
  if (op == ir::ExprOp::Select) {
    return std::move(args[0]->constant.truthy() ? args[1] : args[2]);
  }
  std::vector<ir::Value> vals;
  for (auto& a : args) vals.push_back(a->constant);
  ir::EvalResult r = ir::ApplyOperator(op, vals.data(), vals.size());
  if (!r.ok()) {
    if (r.error == "division by zero") {
      diags_.Emit(DiagKind::DivisionByZero, e.span);
    } else {
      diags_.Emit(DiagKind::TypeMismatch, e.span, r.error);
    }
    return Poison(e.span);
  }
  return Const(r.value, e.span);
}

ir::ExprPtr Checker::LowerOperator(const ast::Expr& e, ExprCtx& ctx) {
  std::vector<ir::ExprPtr> args;
  for (const auto& a : e.args) {
    args.push_back(LowerExpr(*a, ctx));
    if (IsPoison(*args.back())) {
      return Poison(e.span);
    }
  }
  if (e.kind == ast::ExprKind::Unary && e.op == ast::Op::Plus) {
    return std::move(args[0]);
  }
  ir::ExprOp op = e.kind == ast::ExprKind::Ternary ? ir::ExprOp::Select : IrOp(e.op);
  bool arrays = std::any_of(args.begin(), args.end(), [](auto& a) { return ir::IsArray(a->type); });
  Type type = arrays && op != ir::ExprOp::Select ? ArrayOperatorType(e, op, args) : ScalarOperatorType(e, op, args);
  if (type == Type::Error) return Poison(e.span);
  if (std::all_of(args.begin(), args.end(), [](auto& a) { return IsConst(*a); })) return FoldOperator(e, op, args);
  auto x = std::make_unique<ir::Expr>();
  x->op = op;
  x->type = type;
  x->args = std::move(args);
  x->span = e.span;
  return x;
}

}  // namespace sg::check
