// Pure evaluation of IR operators and built-ins, shared by the checker (constant
// folding) and the runtime, so both give the same value for the same input.
#pragma once

#include <string>

#include "compiler/ir/ir.h"

namespace sg::ir {

// The result of an operator, or an error message (e.g. "division by zero").
struct EvalResult {
  Value value;
  std::string error;
  bool ok() const { return error.empty(); }
};

// Unary and binary operators (ExprOp::Neg .. ExprOp::Or) on evaluated operands.
EvalResult ApplyOperator(ExprOp op, const Value* args, size_t count);
// The type of `l op r` (or `op l`) on single values of types l and r; operators
// on arrays give arrays of it.
Type ItemType(ExprOp op, Type l, Type r);
// The most items an array may have.
constexpr size_t kMaxArrayItems = 1u << 20;
// An array literal of `rows` rows (`[a, b; c, d]`); one-row arrays among the
// items of a one-row literal are joined (`[a, 4]`).
EvalResult MakeArrayValue(const Value* items, size_t count, uint32_t rows);
// `array[i]`, `array[row, column]`, `array[indexArray]` or `array[boolMask]`.
EvalResult IndexValue(const Value& array, const Value* indices, size_t count);
// Built-ins other than rand and p (which need a random stream).
EvalResult ApplyBuiltin(BuiltinKind b, const Value* args, size_t count);
// The string, string-list and colour built-ins (eval_strings.cpp).
bool IsStringBuiltin(BuiltinKind b);
EvalResult ApplyStringBuiltin(BuiltinKind b, const Value* args, size_t count);
// The item of a string list ("a;b;c;") that u in [0, 1) picks (listRandom).
std::string ListPick(const std::string& list, double u);
// Built-ins the runtime evaluates with the shape, the project or the log
// (runtime/interp/shape_builtins.h); ApplyBuiltin refuses them.
bool NeedsShape(BuiltinKind b);
// Pure built-ins can be folded when their arguments are constant.
bool IsPure(BuiltinKind b);
// Parses "#rgb" or "#rrggbb" into 0..1 components; false if it is not a colour.
bool ParseColor(const std::string& text, float rgb[3]);
// 0..1 components (clamped) as "#rrggbb", as CGA's colorRGBToHex gives them.
std::string ColorToHex(double r, double g, double b);

// Hue in degrees (any, taken modulo 360), saturation and value in [0, 1]
// (clamped) to red, green and blue in [0, 1], as CGA's colorHSVToHex does.
void HsvToRgb(double h, double s, double v, double rgb[3]);

}  // namespace sg::ir
