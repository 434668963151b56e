// The interpreter's side of the JIT (runtime/jit/jit.h): the hooks native
// code calls, running a native root with its deopt, and Engine::Auto's
// counting and tier-up at each worker's flush.

#include "runtime/interp/worker.h"

namespace sg::interp {

// What native code calls back (jit::Hooks): `p` is the JitFrame of the
// evaluation that called it.
struct JitFrame {
  Worker* worker;
  EvalCtx* ctx;
  bool deopt;
  int depth;
};

struct NativeCalls {
  static JitFrame& F(void* p) { return *static_cast<JitFrame*>(p); }
  static double Number(const Value& v, JitFrame& f) {
    if (v.type == ir::Type::Float || v.type == ir::Type::Bool) return v.num;
    f.deopt = true;
    return 0;
  }
  static double Attr(void* p, uint32_t index) {
    JitFrame& f = F(p);
    return Number(f.worker->AttrValue(index, *f.ctx), f);
  }
  static double Param(void* p, uint32_t index) {
    JitFrame& f = F(p);
    const Frame* frame = f.ctx->frame;
    return frame != nullptr && index < frame->size() ? Number((*frame)[index], f) : 0.0;
  }
  static double ShapeAttr(void* p, uint32_t kind) {
    JitFrame& f = F(p);
    return f.worker->EvalShapeAttr(static_cast<ir::ShapeAttrKind>(kind), *f.ctx->shape, f.ctx->lot).num;
  }
  static double Rand(void* p) { return F(p).worker->Rand01(*F(p).ctx); }
  static void Deopt(void* p) { F(p).deopt = true; }
  static int32_t Enter(void* p) {
    JitFrame& f = F(p);
    // The interpreter's limit (EvalCall); after a deopt nothing more is worth computing.
    if (f.deopt || f.depth >= 256) {
      f.deopt = true;
      return 0;
    }
    ++f.depth;
    return 1;
  }
  static void Leave(void* p) { --F(p).depth; }
  static const jit::Hooks& Hooks() {
    static const jit::Hooks hooks{&Attr, &Param, &ShapeAttr, &Rand, &Deopt, &Enter, &Leave};
    return hooks;
  }
};

// UBSan's function check reads a signature before the callee, which code the
// JIT made does not have.
#if defined(__clang__)
__attribute__((no_sanitize("function")))
#endif
Value Worker::RunNative(const jit::Entry& entry, const ir::Expr& e, EvalCtx& ctx) {
  const uint64_t counter = *ctx.rand_counter;
  JitFrame f{this, &ctx, false, ctx.call_depth};
  double v = entry.fn(&f);
  if (!f.deopt) return entry.boolean ? Value::Bool(v != 0) : Value::Float(v);
  // The interpreter takes the expression from the start, with the random
  // stream where it was (native code makes no other change).
  *ctx.rand_counter = counter;
  ++deopts_;
  // An expression that keeps handing back (a parameter that is always a
  // string) is left to the interpreter from then on, on this worker.
  if (declined_.empty()) declined_.assign(native_size_, 0);
  if (declined_[e.id] < kDeclineAfter) ++declined_[e.id];
  return Interpret(e, ctx);
}

void Worker::AdoptNative() {
  if (native_ != nullptr || !s_.plan) return;
  // Engine::Auto: the first worker to find the work past the threshold, at
  // its start or at a flush (never as it ends, when the work is done),
  // compiles; the others go on interpreting and take up the code at their
  // next start or flush.
  if (s_.engine == Engine::Auto && !closing_ && s_.native_work >= s_.native_threshold &&
      !s_.native_started.exchange(true)) {
    std::string error;
    s_.native_code = CompileNative(*s_.plan, p_, error);
    if (s_.native_code) {
      s_.native.store(s_.native_code.get(), std::memory_order_release);
    } else {
      // The interpreter gives the same output; the report says why it stayed.
      s_.native_error = error;
    }
  }
  if (const jit::Table* t = s_.native.load(std::memory_order_acquire)) {
    native_ = t->entries.data();
    native_size_ = t->entries.size();
    weights_ = nullptr;
    weights_size_ = 0;
  } else if (s_.engine == Engine::Auto) {
    weights_ = s_.plan->weight.data();
    weights_size_ = s_.plan->weight.size();
  }
}

void Worker::FlushNative() {
  if (deopts_ != 0) {
    s_.deopts += deopts_;
    deopts_ = 0;
  }
  if (native_work_ != 0) {
    s_.native_work += native_work_;
    native_work_ = 0;
  }
  AdoptNative();
}

std::shared_ptr<const jit::Table> CompileNative(const jit::Plan& plan, const ir::Program& program, std::string& error) {
  return jit::Compile(plan, program, NativeCalls::Hooks(), error);
}

}  // namespace sg::interp
