// The resolved, typed program: every name bound to a slot, every operation to a
// table entry, every body lowered to a flat instruction list. The checker
// produces it; the runtime sees only this (never the AST). ir_dump.cpp prints it
// in a stable text form (`splitgram dump --ir`).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/base/source.h"

namespace sg::ir {

// CGA's value types: float, bool, string and arrays of each (`float[]`, ...).
enum class Type : uint8_t { Float, Bool, String, FloatArray, BoolArray, StringArray, Any, Error };
const char* TypeName(Type t);
bool IsArray(Type t);
// float -> float[], ...; any other type gives Any.
Type ArrayOf(Type element);
// float[] -> float, ...; any other type gives Any.
Type ElementOf(Type array);

struct Array;

// A runtime value. Strings and arrays are shared and immutable, so copying a
// value is cheap.
struct Value {
  Type type = Type::Float;
  double num = 0;
  std::shared_ptr<const std::string> str;
  std::shared_ptr<const Array> arr;

  static Value Float(double v) { return {Type::Float, v, nullptr, nullptr}; }
  static Value Bool(bool v) { return {Type::Bool, v ? 1.0 : 0.0, nullptr, nullptr}; }
  static Value String(std::string s) {
    return {Type::String, 0, std::make_shared<const std::string>(std::move(s)), nullptr};
  }
  // An array of `rows` rows; items are row by row and all of type `element`.
  static Value MakeArray(Type element, uint32_t rows, std::vector<Value> items);
  bool truthy() const;
  const std::string& text() const;
  std::string ToString() const;
};

// A rows x columns array (CGA arrays are one row unless written with `;`).
struct Array {
  uint32_t rows = 0;
  uint32_t columns = 0;
  std::vector<Value> items;
};

enum class OpKind : uint8_t {
#define OPERATION(kind, name, min_args, max_args, arg_kinds, block, doc) kind,
#include "compiler/ir/operations.def"
#undef OPERATION
};

// Bare: one body without a size or selector (`scatter(...) { Tree }`), kept
// as the instruction's single case.
enum class BlockKind : uint8_t { None, Split, Comp, Setback, Repeat, Bare };

struct OpInfo {
  const char* name;
  int min_args;
  int max_args;
  const char* arg_kinds;
  BlockKind block;
  const char* doc;
};
const OpInfo& InfoOf(OpKind op);
// The texturing operations whose first argument is a uv set
// (setupProjection, projectUV, scaleUV, translateUV, rotateUV, deleteUV,
// tileUV, normalizeUV).
inline bool TakesUvSet(OpKind op) {
  return op == OpKind::SetupProjection || op == OpKind::ProjectUV || op == OpKind::ScaleUV ||
         op == OpKind::TranslateUV || op == OpKind::RotateUV || op == OpKind::DeleteUV || op == OpKind::TileUV ||
         op == OpKind::NormalizeUV;
}
// The letter of argument i in an operation's or built-in's argument kinds,
// whose last letter repeats; 0 when the string is empty.
inline char ArgKindAt(const char* kinds, size_t i) {
  size_t n = std::char_traits<char>::length(kinds);
  return n == 0 ? '\0' : kinds[i < n ? i : n - 1];
}
constexpr int kOperationCount = 0
#define OPERATION(kind, name, min_args, max_args, arg_kinds, block, doc) +1
#include "compiler/ir/operations.def"
#undef OPERATION
    ;
std::optional<OpKind> FindOperation(const std::string& name);

enum class BuiltinKind : uint8_t {
#define BUILTIN(kind, name, min_args, max_args, args, result, doc) kind,
#include "compiler/ir/builtins.def"
#undef BUILTIN
};

struct BuiltinInfo {
  const char* name;
  int min_args;
  int max_args;
  // One letter per argument (n number, v any value, a array); the last repeats.
  const char* args;
  Type result;
  const char* doc;
};
const BuiltinInfo& InfoOf(BuiltinKind b);
constexpr int kBuiltinCount = 0
#define BUILTIN(kind, name, min_args, max_args, args, result, doc) +1
#include "compiler/ir/builtins.def"
#undef BUILTIN
    ;
std::optional<BuiltinKind> FindBuiltin(const std::string& name);

enum class ShapeAttrKind : uint8_t {
#define SHAPE_ATTR(kind, name, doc) kind,
#include "compiler/ir/shape_attrs.def"
#undef SHAPE_ATTR
};
const char* NameOf(ShapeAttrKind a);
std::optional<ShapeAttrKind> FindShapeAttr(const std::string& name);

enum class ExprOp : uint8_t {
  Const,
  Attr,
  Param,
  ShapeAttr,
  Builtin,
  Function,
  Neg,
  Not,
  Add,
  Sub,
  Mul,
  Div,
  Mod,
  Lt,
  Le,
  Gt,
  Ge,
  Eq,
  Ne,
  And,
  Or,
  Select,
  // An array literal with `index` rows; args are its items row by row.
  MakeArray,
  // args[0][args[1]] or args[0][args[1], args[2]].
  Index,
  // A value by chance: args are percentage, value, ..., the else value.
  Chance,
  // CGA's comp function: a float array with one value per face (index 0) or
  // per edge of the first face (index 1); args are selector, value, ...,
  // each selector a Const whose number is Selector * 2 + (world ? 1 : 0).
  CompValues,
};

struct Expr {
  ExprOp op = ExprOp::Const;
  Type type = Type::Float;
  // Attr slot, parameter index, ShapeAttrKind, BuiltinKind or function index.
  uint32_t index = 0;
  Value constant;
  std::vector<std::unique_ptr<Expr>> args;
  Span span;
  // The node's number in its program, 1..Program::expr_count, given by
  // NumberExprs when checking ends (0: not numbered). The runtime keeps tables
  // by it (the JIT's native code for an expression, runtime/jit/jit.h).
  uint32_t id = 0;
};
using ExprPtr = std::unique_ptr<Expr>;

enum class Axis : uint8_t { X = 0, Y = 1, Z = 2 };

// An operation argument; relative (') values are multiplied by the scope size.
struct Arg {
  bool relative = false;
  // CGA's `~x` (setupProjection: rounded to whole tiles across the scope).
  bool floating = false;
  ExprPtr value;
  // Keyword arguments (axes, selectors) are resolved to a small integer.
  int keyword = -1;
};

struct Body;
using BodyPtr = std::unique_ptr<Body>;

enum class SizeKind : uint8_t { Absolute, Relative, Floating };

struct SplitPart {
  bool group = false;
  SizeKind kind = SizeKind::Absolute;
  ExprPtr size;
  BodyPtr body;
  // Parts of a repeat group `{ ... }*`.
  std::vector<SplitPart> parts;
  Span span;
};

// Face and edge selectors of comp(f) and setback.
enum class Selector : uint8_t {
  Front,
  Back,
  Left,
  Right,
  Top,
  Bottom,
  Side,
  Vertical,
  Horizontal,
  Inside,
  Border,
  All,
  Remainder,
  Index,
  // Faces neither vertical nor horizontal, facing up (aslant) or down (nutant).
  Aslant,
  Nutant,
  // Roof edges (comp(e)): horizontal at the bottom (eave) or top (ridge) of
  // the shape, and sloped (hip and valley alike: see docs/cga-coverage.md).
  Eave,
  Ridge,
  Hip,
  Valley,
};
const char* NameOf(Selector s);

struct SelectorCase {
  Selector selector = Selector::All;
  // For Selector::Index: the index, or an expression evaluated per shape.
  int index = 0;
  ExprPtr index_expr;
  // `world.top` etc.: classify by the face's world normal, not the scope's axes.
  bool world = false;
  // `side = Facade`: all the faces this selector takes become one shape.
  bool merged = false;
  // The selector as written (`front`, `world.up`, `3`): comp.sel of the shapes it makes.
  std::string name;
  BodyPtr body;
  Span span;
};

enum class InstrKind : uint8_t {
  Operation,
  // A successor with a rule: a new shape derived by that rule.
  Call,
  // A terminal: the current shape's geometry goes to the output.
  Leaf,
  Nil,
  Push,
  Pop,
  // A CGA operation splitgram ignores (already warned about).
  Ignored,
};

struct Instr {
  InstrKind kind = InstrKind::Nil;
  OpKind op = OpKind::Extrude;
  std::vector<Arg> args;
  // Split parts; a repeat has exactly one part (instance size and body).
  Axis axis = Axis::X;
  std::vector<SplitPart> parts;
  bool repeat_all = false;
  // Comp and setback.
  std::vector<SelectorCase> cases;
  // Call: rule index; Leaf: symbol index.
  uint32_t target = 0;
  std::vector<ExprPtr> call_args;
  Span span;
};

struct Branch {
  ExprPtr guard;
  BodyPtr body;
};

struct Body {
  enum class Kind : uint8_t { Sequence, Case, Stochastic };
  Kind kind = Kind::Sequence;
  std::vector<Instr> instrs;
  std::vector<Branch> branches;
  BodyPtr otherwise;
  // True when the sequence creates successors (calls, leaves, splits, comps, NIL);
  // a sequence that does not leaves its shape as a terminal of its rule.
  bool has_successors = false;
};

struct Attr {
  std::string name;
  Type type = Type::Float;
  bool is_const = false;
  ExprPtr init;
  std::optional<double> range_min, range_max;
  std::vector<Value> enum_values;
  std::string description;
  Span span;
};

struct Function {
  std::string name;
  std::vector<std::string> params;
  // `with (...)`: evaluated after the arguments, each into the next frame slot.
  std::vector<ExprPtr> locals;
  Type result = Type::Any;
  ExprPtr body;
  Span span;
};

struct Rule {
  std::string name;
  std::vector<std::string> params;
  // `with (...)`: evaluated when a shape enters the rule, into the frame slots
  // after the parameters.
  std::vector<ExprPtr> locals;
  BodyPtr body;
  // The symbol a shape becomes when this rule's body makes no successor.
  uint32_t self_symbol = 0;
  Span span;
};

// A terminal name in the output, with where it was written: glTF nodes, OBJ
// groups and PLY faces carry it back to the source.
struct Symbol {
  std::string name;
  // The rule whose body emitted it.
  std::string rule;
  Span span;
  uint32_t line = 0;
};

struct Program {
  std::vector<Attr> attrs;
  std::vector<Function> functions;
  std::vector<Rule> rules;
  std::vector<Symbol> symbols;
  uint32_t start_rule = 0;
  // Attr indices ordered so that each comes after the attrs its value reads.
  std::vector<int> attr_order;
  // Directory of each source file, for assets named relative to the grammar.
  std::vector<std::string> file_dirs;
  std::string main_file;
  // The project assets resolve in (compiler/base/project.h), and whether they
  // may come from outside it.
  std::string project_root;
  bool allow_outside_project = false;
  // `@StartScope(x=, y=, z=)` on the start rule: the start shape's size when
  // no lot or scope is given.
  std::optional<std::array<double, 3>> start_scope;
  // `@StartLot("x,z ...")` on the start rule: the footprint (world x, z) the
  // start shape is when no lot or scope is given; it wins over @StartScope.
  std::vector<std::array<double, 2>> start_lot;
  // `@Extracted(...)` on the start rule: the extractor's parameters and input.
  std::vector<std::pair<std::string, double>> extracted_params;
  std::string extracted_source;
  // How many expression nodes NumberExprs numbered.
  uint32_t expr_count = 0;

  int FindAttr(const std::string& name) const;
  int FindRule(const std::string& name) const;
};

// Calls fn for every instruction of a body and of everything nested in it:
// case and stochastic branches, split, repeat, comp and setback parts.
void ForEachInstr(const Body* body, const std::function<void(const Instr&)>& fn);

// Calls fn for the root of every expression tree in the program, in one fixed
// order: attr values, function locals and bodies, then each rule's locals
// and every expression its body holds (guards, operation and call arguments,
// split sizes, selector indices).
void ForEachExprRoot(const Program& program, const std::function<void(const Expr&)>& fn);
// Numbers every expression node (Expr::id), depth first in ForEachExprRoot's
// order, so one program text always gives the same numbers.
void NumberExprs(Program& program);

// Stable text form of the program (`splitgram dump --ir`).
std::string Dump(const Program& program);

}  // namespace sg::ir
