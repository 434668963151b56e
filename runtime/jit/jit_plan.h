// What native code can compute, shared by the plan (jit_plan.cpp) and the
// code generator (jit_llvm.cpp). Inside the JIT only.
#pragma once

#include <cstdint>
#include <vector>

#include "compiler/ir/ir.h"

namespace sg::jit::detail {

// The value an expression gives in native code: a float, a bool, a number
// of either type (a parameter), or None when native code cannot compute it.
// Bottom is "not known yet" while function results are being found.
enum class Kind : uint8_t { None, Bottom, Float, Bool, Num };

// The built-ins native code computes: the pure number functions and the
// random draws, with how many arguments each takes as given.
bool Compiled(ir::BuiltinKind b);

class Analysis {
 public:
  explicit Analysis(const ir::Program& program);
  // The analysis PlanNative made (Plan::function_kinds); found again when
  // they are not the program's.
  Analysis(const ir::Program& program, const std::vector<uint8_t>& function_kinds);
  std::vector<uint8_t> FunctionKinds() const;

  // The kind of `e` evaluated in function `fn` (parameters and locals are
  // native values) or, with fn < 0, anywhere else (they are read from the
  // interpreter's frame).
  Kind Of(const ir::Expr& e, int fn) const;
  bool FunctionCompiled(uint32_t f) const { return fn_kind_[f] != Kind::None; }
  Kind FunctionKind(uint32_t f) const { return fn_kind_[f] == Kind::Bottom ? Kind::Num : fn_kind_[f]; }

 private:
  void Solve();  // the fixed point over the functions

  const ir::Program& p_;
  std::vector<Kind> fn_kind_;
};

// Nodes in a tree.
uint32_t Size(const ir::Expr& e);

}  // namespace sg::jit::detail
