// The syntax tree of one splitgram file, with source spans. Built by
// compiler/parse (the only phase that sees ANTLR), consumed by compiler/check
// and by the printer (ast_print.h). Names are not resolved here.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/base/source.h"

namespace sg::ast {

enum class ExprKind {
  Number,
  String,
  Bool,
  // A plain or qualified name (`floors`, `scope.sx`, `x`).
  Name,
  // `name(args)`; `name` may be qualified.
  Call,
  Unary,
  Binary,
  Ternary,
  // A CGA array literal `[1, 2; 3, 4]`: `args` holds the items row by row.
  Array,
  // `a[i]` or `a[row, column]`: args[0] is the array, then the indices.
  Index,
  // CGA's value by chance `30% : a 20% : b else : c`: args are p1, v1, p2, v2,
  // ..., then the else value (percentages as written).
  Chance,
  // CGA's comp function `comp(fe) { sel : value | ... }`: text is `comp`,
  // args[0] the component keyword, then selector, value, selector, value...;
  // part_merged says which parts were written with `=`.
  CompFunction,
  // Poison: the parser already reported why this expression is missing.
  Error,
};

enum class Op {
  None,
  Neg,
  Not,
  Plus,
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
};

const char* OpSpelling(Op op);
// Binding strength used by the printer to place parentheses (higher binds tighter).
int OpPrecedence(Op op);

struct Expr {
  ExprKind kind = ExprKind::Error;
  Span span;
  Op op = Op::None;
  double number = 0;
  bool boolean = false;
  // The name for Name/Call, the decoded value for String, the source text for Number.
  std::string text;
  Span name_span;
  // Operands for Unary/Binary/Ternary, arguments for Call.
  std::vector<std::unique_ptr<Expr>> args;
  // True when the source wrapped this expression in parentheses.
  bool parenthesized = false;
  // A Ternary written as CGA's `case c : a else : b` (the printer keeps the form).
  bool case_form = false;
  // Array: the number of items in each row (one row unless the source used `;`).
  std::vector<uint32_t> row_sizes;
  // CompFunction: true for each part written `selector = value`.
  std::vector<bool> part_merged;
};
using ExprPtr = std::unique_ptr<Expr>;

// An operation argument; `relative` is CGA's `'` prefix (`s('1, 4, '0.5)`).
struct Arg {
  bool relative = false;
  // CGA's `~x`: a value the operation may round (tileUV, setupProjection).
  bool floating = false;
  ExprPtr value;
  Span span;
};

struct Body;
using BodyPtr = std::unique_ptr<Body>;

enum class SizeKind { Absolute, Relative, Floating };

// One part of a `{ ... }` block: a split part (`~3 : Floor`), a comp selector
// (`front : Facade`), or a nested repeat group (`{ 2 : A | ~1 : B }*`).
struct Part {
  enum class Kind { Sized, Group };
  Kind kind = Kind::Sized;
  SizeKind size_kind = SizeKind::Absolute;
  // The size, or for comp/setback the selector written as an expression (a name
  // or an index) that the checker interprets; null for a bare part
  // (`scatter(...) { Tree }`).
  ExprPtr key;
  BodyPtr body;
  std::vector<Part> group;
  // CGA's `selector = body`: the selected faces form one shape.
  bool merged = false;
  Span span;
};

enum class ElementKind {
  // `NIL`
  Nil,
  // `[ ... ]`
  Push,
  // `name(args)` or `name(args) { parts }`: an operation or a rule call; which
  // one is decided by the checker.
  Call,
};

struct Element {
  ElementKind kind = ElementKind::Call;
  Span span;
  std::string name;
  Span name_span;
  bool has_parens = false;
  std::vector<Arg> args;
  // A trailing dot: `Wall.` is a leaf even if a rule `Wall` exists.
  bool leaf = false;
  bool has_block = false;
  std::vector<Part> parts;
  // `{ ... }*` on a whole block.
  bool repeat = false;
  // Children of a push element.
  std::vector<Element> children;
};

struct Branch {
  // The condition of `case`, the probability of `30% :`, null for `else`.
  ExprPtr guard;
  BodyPtr body;
  Span span;
};

struct Body {
  enum class Kind { Sequence, Case, Stochastic };
  Kind kind = Kind::Sequence;
  Span span;
  std::vector<Element> elements;
  std::vector<Branch> branches;
  // The `else` branch, absent for a stochastic body without one.
  BodyPtr otherwise;
};

struct AnnotationArg {
  std::string key;
  ExprPtr value;
  Span span;
};

struct Annotation {
  std::string name;
  Span span;
  bool has_parens = false;
  std::vector<AnnotationArg> args;
};

struct Param {
  std::string name;
  Span span;
};

// A CGA local variable: `with (name := value; ...)` on a rule or function.
struct LocalVar {
  std::string name;
  Span span;
  ExprPtr value;
};

// An attr named after an import's path: protected (no value) or set.
struct ImportArg {
  std::string name;
  Span span;
  ExprPtr value;
};

enum class DeclKind { Version, Import, Style, Attr, Const, Function, Rule };

struct Decl {
  DeclKind kind = DeclKind::Rule;
  Span span;
  std::vector<Annotation> annotations;
  // The declared name (attr, const, function, rule, import alias, style).
  std::string name;
  Span name_span;
  // Version string or import path.
  std::string text;
  Span text_span;
  bool has_params = false;
  std::vector<Param> params;
  // Rule and function local variables, in order.
  std::vector<LocalVar> locals;
  // Attr, const and function value.
  ExprPtr value;
  // Rule body.
  BodyPtr body;
  // Import: `(...)` after the path, and what it says about attrs.
  bool has_import_args = false;
  std::vector<ImportArg> import_args;
};

// A comment kept for the printer, with the span of its text.
struct Comment {
  Span span;
  std::string text;
};

struct File {
  uint32_t file_id = Span::kNoFile;
  std::vector<Decl> decls;
  std::vector<Comment> comments;
};

ExprPtr MakeNumber(double v, Span span = {});
ExprPtr MakeName(std::string name, Span span = {});

}  // namespace sg::ast
