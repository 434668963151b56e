#include "compiler/ir/ir.h"

#include <fmt/format.h>

#include <cmath>

namespace sg::ir {

namespace {

const OpInfo kOps[] = {
#define OPERATION(kind, name, min_args, max_args, arg_kinds, block, doc) \
  {name, min_args, max_args, arg_kinds, BlockKind::block, doc},
#include "compiler/ir/operations.def"
#undef OPERATION
};

const BuiltinInfo kBuiltins[] = {
#define BUILTIN(kind, name, min_args, max_args, args, result, doc) {name, min_args, max_args, args, Type::result, doc},
#include "compiler/ir/builtins.def"
#undef BUILTIN
};

const char* const kShapeAttrs[] = {
#define SHAPE_ATTR(kind, name, doc) name,
#include "compiler/ir/shape_attrs.def"
#undef SHAPE_ATTR
};

const char* const kSelectors[] = {"front",      "back",   "left",   "right", "top",       "bottom", "side",
                                  "vertical",   "horizontal", "inside", "border", "all", "remainder", "index",
                                  "aslant",     "nutant", "eave", "ridge", "hip", "valley"};

}  // namespace

const char* TypeName(Type t) {
  switch (t) {
    case Type::Float:
      return "float";
    case Type::Bool:
      return "bool";
    case Type::String:
      return "string";
    case Type::FloatArray:
      return "float[]";
    case Type::BoolArray:
      return "bool[]";
    case Type::StringArray:
      return "string[]";
    case Type::Any:
      return "any";
    case Type::Error:
      return "error";
  }
  return "error";
}

bool IsArray(Type t) { return t == Type::FloatArray || t == Type::BoolArray || t == Type::StringArray; }

Type ArrayOf(Type element) {
  switch (element) {
    case Type::Float:
      return Type::FloatArray;
    case Type::Bool:
      return Type::BoolArray;
    case Type::String:
      return Type::StringArray;
    default:
      return Type::Any;
  }
}

Type ElementOf(Type array) {
  switch (array) {
    case Type::FloatArray:
      return Type::Float;
    case Type::BoolArray:
      return Type::Bool;
    case Type::StringArray:
      return Type::String;
    default:
      return Type::Any;
  }
}

Value Value::MakeArray(Type element, uint32_t rows, std::vector<Value> items) {
  auto a = std::make_shared<Array>();
  a->rows = items.empty() ? 0 : rows;
  a->columns = a->rows == 0 ? 0 : static_cast<uint32_t>(items.size() / a->rows);
  a->items = std::move(items);
  Value v;
  v.type = ArrayOf(element);
  if (v.type == Type::Any) v.type = Type::FloatArray;
  v.arr = std::move(a);
  return v;
}

bool Value::truthy() const {
  if (type == Type::String) return !text().empty();
  if (arr) return !arr->items.empty();
  return num != 0;
}

const std::string& Value::text() const {
  static const std::string kEmpty;
  return str ? *str : kEmpty;
}

std::string Value::ToString() const {
  if (arr) {
    std::string s = "[";
    for (size_t i = 0; i < arr->items.size(); ++i) {
      if (i) s += (arr->columns && i % arr->columns == 0) ? "; " : ", ";
      const Value& item = arr->items[i];
      s += item.type == Type::String ? "\"" + item.text() + "\"" : item.ToString();
    }
    return s + "]";
  }
  switch (type) {
    case Type::String:
      return text();
    case Type::Bool:
      return num != 0 ? "true" : "false";
    default: {
      if (std::isfinite(num) && num == std::floor(num) && std::fabs(num) < 1e15) {
        return fmt::format("{}", static_cast<long long>(num));
      }
      return fmt::format("{}", num);
    }
  }
}

const OpInfo& InfoOf(OpKind op) { return kOps[static_cast<int>(op)]; }

std::optional<OpKind> FindOperation(const std::string& name) {
  for (size_t i = 0; i < std::size(kOps); ++i) {
    if (name == kOps[i].name) {
      return static_cast<OpKind>(i);
    }
  }
  return std::nullopt;
}

const BuiltinInfo& InfoOf(BuiltinKind b) { return kBuiltins[static_cast<int>(b)]; }

std::optional<BuiltinKind> FindBuiltin(const std::string& name) {
  for (size_t i = 0; i < std::size(kBuiltins); ++i) {
    if (name == kBuiltins[i].name) {
      return static_cast<BuiltinKind>(i);
    }
  }
  return std::nullopt;
}

const char* NameOf(ShapeAttrKind a) { return kShapeAttrs[static_cast<int>(a)]; }

std::optional<ShapeAttrKind> FindShapeAttr(const std::string& name) {
  for (size_t i = 0; i < std::size(kShapeAttrs); ++i) {
    if (name == kShapeAttrs[i]) {
      return static_cast<ShapeAttrKind>(i);
    }
  }
  return std::nullopt;
}

const char* NameOf(Selector s) { return kSelectors[static_cast<int>(s)]; }

int Program::FindAttr(const std::string& name) const {
  for (size_t i = 0; i < attrs.size(); ++i) {
    if (attrs[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

int Program::FindRule(const std::string& name) const {
  for (size_t i = 0; i < rules.size(); ++i) {
    if (rules[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

namespace {

const char* ExprOpName(ExprOp op) {
  switch (op) {
    case ExprOp::Neg:
      return "neg";
    case ExprOp::Not:
      return "not";
    case ExprOp::Add:
      return "add";
    case ExprOp::Sub:
      return "sub";
    case ExprOp::Mul:
      return "mul";
    case ExprOp::Div:
      return "div";
    case ExprOp::Mod:
      return "mod";
    case ExprOp::Lt:
      return "lt";
    case ExprOp::Le:
      return "le";
    case ExprOp::Gt:
      return "gt";
    case ExprOp::Ge:
      return "ge";
    case ExprOp::Eq:
      return "eq";
    case ExprOp::Ne:
      return "ne";
    case ExprOp::And:
      return "and";
    case ExprOp::Or:
      return "or";
    case ExprOp::Select:
      return "select";
    case ExprOp::MakeArray:
      return "array";
    case ExprOp::Index:
      return "index";
    case ExprOp::Chance:
      return "chance";
    default:
      return "?";
  }
}

class Dumper {
 public:
  explicit Dumper(const Program& p) : p_(p) {}

  std::string Run() {
    for (size_t i = 0; i < p_.attrs.size(); ++i) {
      const Attr& a = p_.attrs[i];
      out_ += fmt::format("{} %{} {} : {} = {}", a.is_const ? "const" : "attr", i, a.name, TypeName(a.type),
                          ExprText(*a.init));
      if (a.range_min || a.range_max) {
        out_ += fmt::format(" range({}, {})", a.range_min.value_or(-INFINITY), a.range_max.value_or(INFINITY));
      }
      out_ += "\n";
    }
    for (size_t i = 0; i < p_.functions.size(); ++i) {
      const Function& f = p_.functions[i];
      out_ += fmt::format("func @{} {}({}) : {} = {}\n", i, f.name, fmt::join(f.params, ", "), TypeName(f.result),
                          ExprText(*f.body));
      DumpLocals(f.params.size(), f.locals);
    }
    for (size_t i = 0; i < p_.rules.size(); ++i) {
      const Rule& r = p_.rules[i];
      out_ += fmt::format("rule #{} {}({}){}\n", i, r.name, fmt::join(r.params, ", "),
                          i == p_.start_rule ? " start" : "");
      DumpLocals(r.params.size(), r.locals);
      DumpBody(*r.body, 1);
    }
    for (size_t i = 0; i < p_.symbols.size(); ++i) {
      const Symbol& s = p_.symbols[i];
      out_ += fmt::format("symbol ${} {} in {} line {}\n", i, s.name, s.rule, s.line);
    }
    return out_;
  }

 private:
  void Indent(int depth) { out_.append(static_cast<size_t>(depth) * 2, ' '); }

  std::string ExprText(const Expr& e) {
    switch (e.op) {
      case ExprOp::Const:
        return e.constant.type == Type::String ? fmt::format("\"{}\"", e.constant.text()) : e.constant.ToString();
      case ExprOp::Attr:
        return fmt::format("%{}", e.index);
      case ExprOp::Param:
        return fmt::format("$p{}", e.index);
      case ExprOp::ShapeAttr:
        return NameOf(static_cast<ShapeAttrKind>(e.index));
      case ExprOp::Builtin:
        return fmt::format("{}({})", InfoOf(static_cast<BuiltinKind>(e.index)).name, ArgsText(e));
      case ExprOp::Function:
        return fmt::format("@{}({})", e.index, ArgsText(e));
      default:
        return fmt::format("{}({})", ExprOpName(e.op), ArgsText(e));
    }
  }

  std::string ArgsText(const Expr& e) {
    std::string s;
    for (size_t i = 0; i < e.args.size(); ++i) {
      s += (i ? ", " : "") + ExprText(*e.args[i]);
    }
    return s;
  }

  void DumpLocals(size_t first, const std::vector<ExprPtr>& locals) {
    for (size_t k = 0; k < locals.size(); ++k) {
      out_ += fmt::format("  local $p{} = {}\n", first + k, ExprText(*locals[k]));
    }
  }

  void DumpBody(const Body& b, int depth) {
    switch (b.kind) {
      case Body::Kind::Sequence:
        for (const Instr& in : b.instrs) {
          DumpInstr(in, depth);
        }
        if (!b.has_successors) {
          Indent(depth);
          out_ += "terminal\n";
        }
        return;
      case Body::Kind::Case:
      case Body::Kind::Stochastic:
        for (const Branch& br : b.branches) {
          Indent(depth);
          out_ += fmt::format("{} {}:\n", b.kind == Body::Kind::Case ? "case" : "chance", ExprText(*br.guard));
          DumpBody(*br.body, depth + 1);
        }
        if (b.otherwise) {
          Indent(depth);
          out_ += "else:\n";
          DumpBody(*b.otherwise, depth + 1);
        }
        return;
    }
  }

  void DumpParts(const std::vector<SplitPart>& parts, int depth) {
    for (const SplitPart& part : parts) {
      Indent(depth);
      if (part.group) {
        out_ += "group*:\n";
        DumpParts(part.parts, depth + 1);
        continue;
      }
      const char* kind = part.kind == SizeKind::Floating ? "~" : part.kind == SizeKind::Relative ? "'" : "";
      out_ += fmt::format("{}{}:\n", kind, ExprText(*part.size));
      DumpBody(*part.body, depth + 1);
    }
  }

  void DumpInstr(const Instr& in, int depth) {
    Indent(depth);
    switch (in.kind) {
      case InstrKind::Nil:
        out_ += "nil\n";
        return;
      case InstrKind::Push:
        out_ += "push\n";
        return;
      case InstrKind::Pop:
        out_ += "pop\n";
        return;
      case InstrKind::Ignored:
        out_ += "ignored\n";
        return;
      case InstrKind::Leaf:
        out_ += fmt::format("leaf ${}\n", in.target);
        return;
      case InstrKind::Call: {
        std::string args;
        for (size_t i = 0; i < in.call_args.size(); ++i) {
          args += (i ? ", " : "") + ExprText(*in.call_args[i]);
        }
        out_ += fmt::format("call #{}({})\n", in.target, args);
        return;
      }
      case InstrKind::Operation:
        break;
    }
    const OpInfo& info = InfoOf(in.op);
    std::string args;
    for (size_t i = 0; i < in.args.size(); ++i) {
      const Arg& a = in.args[i];
      args += i ? ", " : "";
      if (a.keyword >= 0) {
        // set's first argument is the attr it sets.
        args += fmt::format(in.op == OpKind::Set && i == 0 ? "%{}" : "kw{}", a.keyword);
      } else {
        args += (a.relative ? "'" : "") + ExprText(*a.value);
      }
    }
    out_ += fmt::format("{}({})", info.name, args);
    if (info.block == BlockKind::Split) {
      out_ += fmt::format(" {}:\n", in.repeat_all ? "repeat" : "once");
      DumpParts(in.parts, depth + 1);
    } else if (info.block == BlockKind::Comp || info.block == BlockKind::Setback) {
      out_ += ":\n";
      for (const SelectorCase& c : in.cases) {
        Indent(depth + 1);
        if (c.selector == Selector::Index) {
          out_ += fmt::format("{}:\n", c.index);
        } else {
          out_ += fmt::format("{}{}{}\n", c.world ? "world." : "", NameOf(c.selector), c.merged ? " =" : ":");
        }
        DumpBody(*c.body, depth + 2);
      }
    } else if (info.block == BlockKind::Repeat) {
      out_ += ":\n";
      DumpParts(in.parts, depth + 1);
    } else {
      out_ += "\n";
    }
  }

  const Program& p_;
  std::string out_;
};

}  // namespace

std::string Dump(const Program& program) { return Dumper(program).Run(); }

namespace {
void ForEachInParts(const std::vector<SplitPart>& parts, const std::function<void(const Instr&)>& fn) {
  for (const SplitPart& p : parts) {
    ForEachInstr(p.body.get(), fn);
    ForEachInParts(p.parts, fn);
  }
}
}  // namespace

void ForEachInstr(const Body* body, const std::function<void(const Instr&)>& fn) {
  if (body == nullptr) return;
  for (const Instr& in : body->instrs) {
    fn(in);
    ForEachInParts(in.parts, fn);
    for (const SelectorCase& c : in.cases) ForEachInstr(c.body.get(), fn);
  }
  for (const Branch& b : body->branches) ForEachInstr(b.body.get(), fn);
  ForEachInstr(body->otherwise.get(), fn);
}

namespace {

void ForEachBodyExpr(const Body* body, const std::function<void(const Expr&)>& fn);

void ForEachPartExpr(const std::vector<SplitPart>& parts, const std::function<void(const Expr&)>& fn) {
  for (const SplitPart& p : parts) {
    if (p.size) fn(*p.size);
    ForEachBodyExpr(p.body.get(), fn);
    ForEachPartExpr(p.parts, fn);
  }
}

void ForEachBodyExpr(const Body* body, const std::function<void(const Expr&)>& fn) {
  if (body == nullptr) return;
  for (const Instr& in : body->instrs) {
    for (const Arg& a : in.args) {
      if (a.value) fn(*a.value);
    }
    for (const ExprPtr& a : in.call_args) fn(*a);
    ForEachPartExpr(in.parts, fn);
    for (const SelectorCase& c : in.cases) {
      if (c.index_expr) fn(*c.index_expr);
      ForEachBodyExpr(c.body.get(), fn);
    }
  }
  for (const Branch& b : body->branches) {
    if (b.guard) fn(*b.guard);
    ForEachBodyExpr(b.body.get(), fn);
  }
  ForEachBodyExpr(body->otherwise.get(), fn);
}

void NumberTree(Expr& e, uint32_t& next) {
  e.id = ++next;
  for (ExprPtr& a : e.args) NumberTree(*a, next);
}

}  // namespace

void ForEachExprRoot(const Program& program, const std::function<void(const Expr&)>& fn) {
  for (const Attr& a : program.attrs) {
    if (a.init) fn(*a.init);
  }
  for (const Function& f : program.functions) {
    for (const ExprPtr& l : f.locals) fn(*l);
    if (f.body) fn(*f.body);
  }
  for (const Rule& r : program.rules) {
    for (const ExprPtr& l : r.locals) fn(*l);
    ForEachBodyExpr(r.body.get(), fn);
  }
}

void NumberExprs(Program& program) {
  uint32_t next = 0;
  // The walk hands out const roots; the program is ours to number.
  ForEachExprRoot(program, [&](const Expr& e) { NumberTree(const_cast<Expr&>(e), next); });
  program.expr_count = next;
}

}  // namespace sg::ir
