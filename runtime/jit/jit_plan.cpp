// Which expressions the JIT compiles (jit.h's Plan), without LLVM.

#include "runtime/jit/jit_plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <functional>

#include "runtime/jit/jit.h"

namespace sg::jit {

namespace detail {

using ir::BuiltinKind;
using ir::ExprOp;

bool Compiled(BuiltinKind b) {
  switch (b) {
    case BuiltinKind::Min:
    case BuiltinKind::Max:
    case BuiltinKind::Floor:
    case BuiltinKind::Ceil:
    case BuiltinKind::Round:
    case BuiltinKind::Rint:
    case BuiltinKind::Abs:
    case BuiltinKind::Sqrt:
    case BuiltinKind::Pow:
    case BuiltinKind::Exp:
    case BuiltinKind::Ln:
    case BuiltinKind::Log10:
    case BuiltinKind::Sin:
    case BuiltinKind::Cos:
    case BuiltinKind::Tan:
    case BuiltinKind::Asin:
    case BuiltinKind::Acos:
    case BuiltinKind::Atan:
    case BuiltinKind::Atan2:
    case BuiltinKind::Sign:
    case BuiltinKind::Clamp:
    case BuiltinKind::IsNan:
    case BuiltinKind::IsInf:
    case BuiltinKind::Rand:
    case BuiltinKind::Prob:
      return true;
    default:
      return false;
  }
}

namespace {

// The kind of a value that is one of two (a conditional's branches).
Kind Join(Kind a, Kind b) {
  if (a == Kind::None || b == Kind::None) return Kind::None;
  if (a == Kind::Bottom) return b;
  if (b == Kind::Bottom) return a;
  return a == b ? a : Kind::Num;
}

}  // namespace

Analysis::Analysis(const ir::Program& program) : p_(program), fn_kind_(program.functions.size(), Kind::Bottom) {
  Solve();
}

Analysis::Analysis(const ir::Program& program, const std::vector<uint8_t>& function_kinds) : p_(program) {
  if (function_kinds.size() != program.functions.size()) {
    fn_kind_.assign(program.functions.size(), Kind::Bottom);
    Solve();
    return;
  }
  for (uint8_t k : function_kinds) fn_kind_.push_back(static_cast<Kind>(k));
}

void Analysis::Solve() {
  const ir::Program& program = p_;
  // Every function starts as compilable with its result not known; each pass
  // finds the kinds the bodies give under what the last pass found, until
  // nothing changes (a function that fails stays failed, and kinds only rise
  // from Bottom, so this ends within a few passes per function).
  for (size_t pass = 0; pass < 4 * program.functions.size() + 2; ++pass) {
    bool changed = false;
    for (size_t f = 0; f < program.functions.size(); ++f) {
      if (fn_kind_[f] == Kind::None) continue;
      const ir::Function& fn = program.functions[f];
      Kind k = fn.body ? Of(*fn.body, static_cast<int>(f)) : Kind::None;
      for (const ir::ExprPtr& l : fn.locals) {
        if (Of(*l, static_cast<int>(f)) == Kind::None) k = Kind::None;
      }
      if (k != fn_kind_[f]) {
        fn_kind_[f] = k;
        changed = true;
      }
    }
    if (!changed) break;
  }
}

std::vector<uint8_t> Analysis::FunctionKinds() const {
  std::vector<uint8_t> out;
  for (Kind k : fn_kind_) out.push_back(static_cast<uint8_t>(k));
  return out;
}

Kind Analysis::Of(const ir::Expr& e, int fn) const {
  auto all = [&](Kind result) {
    for (const ir::ExprPtr& a : e.args) {
      if (Of(*a, fn) == Kind::None) return Kind::None;
    }
    return result;
  };
  switch (e.op) {
    case ExprOp::Const:
      return e.constant.type == ir::Type::Float  ? Kind::Float
             : e.constant.type == ir::Type::Bool ? Kind::Bool
                                                 : Kind::None;
    case ExprOp::Attr:
      // A string or array attr would hand every evaluation back.
      return e.type == ir::Type::Float || e.type == ir::Type::Bool || e.type == ir::Type::Any ? Kind::Num : Kind::None;
    case ExprOp::Param: {
      if (fn < 0) return Kind::Num;
      const ir::Function& f = p_.functions[static_cast<size_t>(fn)];
      if (e.index < f.params.size()) return Kind::Num;
      size_t local = e.index - f.params.size();
      return local < f.locals.size() ? Of(*f.locals[local], fn) : Kind::None;
    }
    case ExprOp::ShapeAttr:
      // The checker types the text ones (comp.sel, initialShape.name, ...) String.
      return e.type == ir::Type::Float ? Kind::Float : Kind::None;
    case ExprOp::Builtin: {
      auto b = static_cast<BuiltinKind>(e.index);
      if (!Compiled(b) || e.args.size() > 3) return Kind::None;
      bool boolean = b == BuiltinKind::IsNan || b == BuiltinKind::IsInf || b == BuiltinKind::Prob;
      return all(boolean ? Kind::Bool : Kind::Float);
    }
    case ExprOp::Function:
      if (e.index >= fn_kind_.size() || fn_kind_[e.index] == Kind::None) return Kind::None;
      return all(fn_kind_[e.index]);
    case ExprOp::Neg:
    case ExprOp::Add:
    case ExprOp::Sub:
    case ExprOp::Mul:
    case ExprOp::Div:
    case ExprOp::Mod:
      return all(Kind::Float);
    case ExprOp::Not:
    case ExprOp::Lt:
    case ExprOp::Le:
    case ExprOp::Gt:
    case ExprOp::Ge:
    case ExprOp::Eq:
    case ExprOp::Ne:
    case ExprOp::And:
    case ExprOp::Or:
      return all(Kind::Bool);
    case ExprOp::Select:
      if (e.args.size() != 3 || Of(*e.args[0], fn) == Kind::None) return Kind::None;
      return Join(Of(*e.args[1], fn), Of(*e.args[2], fn));
    default:
      return Kind::None;
  }
}

uint32_t Size(const ir::Expr& e) {
  uint32_t n = 1;
  for (const ir::ExprPtr& a : e.args) n += Size(*a);
  return n;
}

namespace {

// The canonical text of a tree: what code generation reads of each node.
void Describe(const ir::Expr& e, std::string& out) {
  uint64_t bits = 0;
  std::memcpy(&bits, &e.constant.num, sizeof bits);
  out += fmt::format("({} {} {} {} {:x}", e.id, static_cast<int>(e.op), static_cast<int>(e.constant.type), e.index,
                     e.op == ExprOp::Const ? bits : 0);
  for (const ir::ExprPtr& a : e.args) Describe(*a, out);
  out += ')';
}

// The work one evaluation of a root saves: its nodes, and once the body of
// each function it calls.
uint32_t Weight(const ir::Expr& e, const ir::Program& p) {
  uint32_t w = 1;
  if (e.op == ExprOp::Function && p.functions[e.index].body) w += Size(*p.functions[e.index].body);
  for (const ir::ExprPtr& a : e.args) w += Weight(*a, p);
  return w;
}

}  // namespace

}  // namespace detail

Plan PlanNative(const ir::Program& program) {
  using detail::Kind;
  detail::Analysis an(program);
  Plan plan;
  plan.weight.assign(program.expr_count + 1, 0);
  std::vector<bool> calls(program.functions.size(), false);
  std::function<void(const ir::Expr&)> visit = [&](const ir::Expr& e) {
    Kind k = an.Of(e, -1);
    if ((k == Kind::Float || k == Kind::Bool) && detail::Size(e) >= 2 && e.id != 0 && e.id <= program.expr_count) {
      plan.roots.push_back(&e);
      plan.weight[e.id] = static_cast<uint16_t>(std::min<uint32_t>(detail::Weight(e, program), 65535));
      plan.nodes += detail::Size(e);
      return;
    }
    for (const ir::ExprPtr& a : e.args) visit(*a);
  };
  ir::ForEachExprRoot(program, visit);
  plan.function_kinds = an.FunctionKinds();
  for (size_t f = 0; f < program.functions.size(); ++f) {
    if (!an.FunctionCompiled(static_cast<uint32_t>(f))) continue;
    const ir::Function& fn = program.functions[f];
    ++plan.functions;
    for (const ir::ExprPtr& l : fn.locals) plan.nodes += detail::Size(*l);
    plan.nodes += detail::Size(*fn.body);
  }
  return plan;
}

std::string PlanKey(const Plan& plan, const ir::Program& program) {
  detail::Analysis an(program, plan.function_kinds);
  std::string key;
  for (const ir::Expr* r : plan.roots) detail::Describe(*r, key);
  for (size_t f = 0; f < program.functions.size(); ++f) {
    if (!an.FunctionCompiled(static_cast<uint32_t>(f))) continue;
    const ir::Function& fn = program.functions[f];
    key += fmt::format("[f{} {} {}", f, fn.params.size(), fn.locals.size());
    for (const ir::ExprPtr& l : fn.locals) detail::Describe(*l, key);
    detail::Describe(*fn.body, key);
    key += ']';
  }
  return key;
}

}  // namespace sg::jit
