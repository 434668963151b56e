// The optional JIT: native code, through LLVM's ORC LLJIT, for the number and
// bool expressions of a program (conditions, attr and function values,
// operation arguments, split sizes), calling back into the interpreter for
// what it reads (attrs, parameters, shape attributes, the random stream).
// The interpreter (runtime/interp/worker.cpp) looks an expression's native
// function up by Expr::id; anything native code cannot compute exactly as the
// interpreter would (a string or an array where a number was expected, a
// division by zero, calls nested too deep) makes it "deoptimize": the caller
// evaluates the expression again in the interpreter, with the random stream
// put back, so the two engines give the same bytes.
//
// This header does not include LLVM; jit_llvm.cpp is the only file that does
// (jit_none.cpp stands in when SPLITGRAM_WITH_LLVM is OFF).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "compiler/ir/ir.h"

namespace sg::jit {

// What native code calls; `ctx` is the interpreter's state for one evaluation.
struct Hooks {
  // An attr's, a parameter's (or rule local's) or a shape attribute's value
  // as a number; a value that is not one deoptimizes.
  double (*attr)(void* ctx, uint32_t index);
  double (*param)(void* ctx, uint32_t index);
  double (*shape_attr)(void* ctx, uint32_t kind);
  // The next number of the shape's random stream, in [0, 1).
  double (*rand01)(void* ctx);
  void (*deopt)(void* ctx);
  // Around each call of a compiled function: enter returns 0 (and
  // deoptimizes) when calls are nested deeper than the interpreter allows.
  int32_t (*enter)(void* ctx);
  void (*leave)(void* ctx);
};

using NativeFn = double (*)(void* ctx);

// The expressions native code takes: the largest trees of numbers and bools
// whose result type is known (a number or a bool), of two nodes or more, and
// every function such a tree calls whose body is one too.
struct Plan {
  std::vector<const ir::Expr*> roots;
  // By Expr::id: the interpreter's work a root stands for (its nodes, and a
  // called function's body once), 0 for every other node. The auto engine
  // counts it to decide when compiling pays.
  std::vector<uint16_t> weight;
  // Nodes compiled: the roots' and the compiled functions'.
  uint64_t nodes = 0;
  size_t functions = 0;
  // The analysis's result kind of each grammar function (jit_plan.h's Kind),
  // so that keying and compiling the plan do not find them again.
  std::vector<uint8_t> function_kinds;
};
Plan PlanNative(const ir::Program& program);
// A canonical text of everything a plan compiles (each node's number,
// operator, type, index and constant bits, the compiled functions'): equal
// keys give equal code, so it keys the cache.
std::string PlanKey(const Plan& plan, const ir::Program& program);

struct Entry {
  NativeFn fn = nullptr;
  // The root's value is a bool (else a float).
  bool boolean = false;
};

// A program's native code, by Expr::id.
struct Table {
  std::vector<Entry> entries;
  size_t roots = 0;
  uint64_t nodes = 0;
  double compile_seconds = 0;
  // Taken from the in-memory cache (same key) instead of compiled again.
  bool cached = false;
  // What holds the code (the LLJIT instance): alive while any table is.
  std::shared_ptr<const void> owner;
};

// Whether this build has the JIT (SPLITGRAM_WITH_LLVM).
bool Available();
// The native code for a plan, compiled once per key and kept in a small
// in-memory cache; null with a reason when the JIT is not built or LLVM fails.
std::shared_ptr<const Table> Compile(const Plan& plan, const ir::Program& program, const Hooks& hooks,
                                     std::string& error);
// Empties that cache (benchmarks, to time each compilation).
void ClearCache();

}  // namespace sg::jit
