// The JIT when the build has no LLVM (SPLITGRAM_WITH_LLVM=OFF): derive runs
// every expression in the interpreter.

#include "runtime/jit/jit.h"

namespace sg::jit {

bool Available() { return false; }

void ClearCache() {}

std::shared_ptr<const Table> Compile(const Plan&, const ir::Program&, const Hooks&, std::string& error) {
  error = "this splitgram was built without LLVM (SPLITGRAM_WITH_LLVM=OFF)";
  return nullptr;
}

}  // namespace sg::jit
