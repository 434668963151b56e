// The JIT's code generator: LLVM IR for a Plan's roots and functions,
// optimized (-O2, no fast-math: every transform keeps IEEE results) and
// compiled by ORC's LLJIT. The only file that includes LLVM.

#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/ExecutionEngine/Orc/ThreadSafeModule.h>
#include <llvm/IR/IRBuilder.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/MDBuilder.h>
#include <llvm/IR/Module.h>
#include <llvm/IR/Verifier.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>

#include "runtime/jit/jit.h"
#include "runtime/jit/jit_plan.h"

namespace sg::jit {

namespace {

using detail::Kind;
using ir::BuiltinKind;
using ir::ExprOp;

constexpr double kDeg = M_PI / 180.0;

// The library functions native code calls, under names LLVM does not know
// (so it neither folds nor replaces them): the same calls eval.cpp makes.
extern "C" {
double SgJitPow(double x, double y) { return std::pow(x, y); }
double SgJitExp(double x) { return std::exp(x); }
double SgJitLog(double x) { return std::log(x); }
double SgJitLog10(double x) { return std::log10(x); }
double SgJitSin(double x) { return std::sin(x); }
double SgJitCos(double x) { return std::cos(x); }
double SgJitTan(double x) { return std::tan(x); }
double SgJitAsin(double x) { return std::asin(x); }
double SgJitAcos(double x) { return std::acos(x); }
double SgJitAtan(double x) { return std::atan(x); }
double SgJitAtan2(double y, double x) { return std::atan2(y, x); }
double SgJitFmod(double x, double y) { return std::fmod(x, y); }
}

struct Library {
  const char* name;
  void* address;
  int arity;
};

const Library kLibrary[] = {
    {"SgJitPow", reinterpret_cast<void*>(&SgJitPow), 2},     {"SgJitExp", reinterpret_cast<void*>(&SgJitExp), 1},
    {"SgJitLog", reinterpret_cast<void*>(&SgJitLog), 1},     {"SgJitLog10", reinterpret_cast<void*>(&SgJitLog10), 1},
    {"SgJitSin", reinterpret_cast<void*>(&SgJitSin), 1},     {"SgJitCos", reinterpret_cast<void*>(&SgJitCos), 1},
    {"SgJitTan", reinterpret_cast<void*>(&SgJitTan), 1},     {"SgJitAsin", reinterpret_cast<void*>(&SgJitAsin), 1},
    {"SgJitAcos", reinterpret_cast<void*>(&SgJitAcos), 1},   {"SgJitAtan", reinterpret_cast<void*>(&SgJitAtan), 1},
    {"SgJitAtan2", reinterpret_cast<void*>(&SgJitAtan2), 2}, {"SgJitFmod", reinterpret_cast<void*>(&SgJitFmod), 2},
};

// Builds one module: a function per compiled grammar function, then one per root.
class Codegen {
 public:
  Codegen(const Plan& plan, const ir::Program& program, llvm::LLVMContext& context, llvm::Module& module)
      : p_(program), an_(program, plan.function_kinds), c_(context), m_(module), b_(context) {
    dbl_ = b_.getDoubleTy();
    ptr_ = b_.getInt8PtrTy();
    auto fn = [&](const char* name, llvm::Type* result, std::vector<llvm::Type*> args) {
      return llvm::Function::Create(llvm::FunctionType::get(result, args, false), llvm::Function::ExternalLinkage, name,
                                    m_);
    };
    attr_ = fn("SgHookAttr", dbl_, {ptr_, b_.getInt32Ty()});
    param_ = fn("SgHookParam", dbl_, {ptr_, b_.getInt32Ty()});
    shape_attr_ = fn("SgHookShapeAttr", dbl_, {ptr_, b_.getInt32Ty()});
    rand_ = fn("SgHookRand", dbl_, {ptr_});
    deopt_ = fn("SgHookDeopt", b_.getVoidTy(), {ptr_});
    enter_ = fn("SgHookEnter", b_.getInt32Ty(), {ptr_});
    leave_ = fn("SgHookLeave", b_.getVoidTy(), {ptr_});
    for (const Library& l : kLibrary) {
      library_[l.name] = fn(l.name, dbl_, std::vector<llvm::Type*>(static_cast<size_t>(l.arity), dbl_));
    }
  }

  // Declares every compiled function, then defines them (they may call each
  // other, and themselves).
  void Functions() {
    functions_.assign(p_.functions.size(), nullptr);
    for (size_t f = 0; f < p_.functions.size(); ++f) {
      if (!an_.FunctionCompiled(static_cast<uint32_t>(f))) continue;
      std::vector<llvm::Type*> args(1 + p_.functions[f].params.size(), dbl_);
      args[0] = ptr_;
      functions_[f] = llvm::Function::Create(llvm::FunctionType::get(dbl_, args, false),
                                             llvm::Function::InternalLinkage, "fn" + std::to_string(f), m_);
    }
    for (size_t f = 0; f < p_.functions.size(); ++f) {
      if (functions_[f]) DefineFunction(f);
    }
  }

  // The native function of one root: double root<id>(ctx).
  std::string Root(const ir::Expr& e) {
    std::string name = "root" + std::to_string(e.id);
    llvm::Function* fn =
        llvm::Function::Create(llvm::FunctionType::get(dbl_, {ptr_}, false), llvm::Function::ExternalLinkage, name, m_);
    b_.SetInsertPoint(llvm::BasicBlock::Create(c_, "entry", fn));
    ctx_ = fn->getArg(0);
    frame_.clear();
    fn_ = -1;
    b_.CreateRet(Emit(e));
    return name;
  }

  Kind KindOf(const ir::Expr& e) const { return an_.Of(e, -1); }

 private:
  void DefineFunction(size_t f) {
    const ir::Function& def = p_.functions[f];
    llvm::Function* fn = functions_[f];
    b_.SetInsertPoint(llvm::BasicBlock::Create(c_, "entry", fn));
    ctx_ = fn->getArg(0);
    fn_ = static_cast<int>(f);
    frame_.clear();
    for (size_t i = 0; i < def.params.size(); ++i) frame_.push_back(fn->getArg(static_cast<unsigned>(i + 1)));
    llvm::BasicBlock* body = llvm::BasicBlock::Create(c_, "body", fn);
    llvm::BasicBlock* deep = llvm::BasicBlock::Create(c_, "deep", fn);
    b_.CreateCondBr(b_.CreateICmpNE(b_.CreateCall(enter_, {ctx_}), b_.getInt32(0)), body, deep);
    b_.SetInsertPoint(deep);
    b_.CreateRet(llvm::ConstantFP::get(dbl_, 0.0));
    b_.SetInsertPoint(body);
    for (const ir::ExprPtr& local : def.locals) frame_.push_back(Emit(*local));
    llvm::Value* v = Emit(*def.body);
    b_.CreateCall(leave_, {ctx_});
    b_.CreateRet(v);
  }

  llvm::Value* Const(double v) { return llvm::ConstantFP::get(dbl_, v); }
  llvm::Value* Truthy(llvm::Value* v) { return b_.CreateFCmpUNE(v, Const(0.0)); }
  llvm::Value* FromBool(llvm::Value* bit) { return b_.CreateSelect(bit, Const(1.0), Const(0.0)); }
  llvm::Value* Intrinsic(llvm::Intrinsic::ID id, llvm::Value* x) { return b_.CreateUnaryIntrinsic(id, x); }
  llvm::Value* Call(const char* name, std::vector<llvm::Value*> args) { return b_.CreateCall(library_[name], args); }
  // std::min and std::max as <algorithm> defines them (NaN handling included).
  llvm::Value* Min(llvm::Value* a, llvm::Value* b) { return b_.CreateSelect(b_.CreateFCmpOLT(b, a), b, a); }
  llvm::Value* Max(llvm::Value* a, llvm::Value* b) { return b_.CreateSelect(b_.CreateFCmpOLT(a, b), b, a); }

  // Calls the deopt hook when `bad` holds; the code goes on (its value is then unused).
  void DeoptIf(llvm::Value* bad) {
    llvm::Function* fn = b_.GetInsertBlock()->getParent();
    llvm::BasicBlock* slow = llvm::BasicBlock::Create(c_, "deopt", fn);
    llvm::BasicBlock* next = llvm::BasicBlock::Create(c_, "next", fn);
    b_.CreateCondBr(bad, slow, next, llvm::MDBuilder(c_).createBranchWeights(1, 1000));
    b_.SetInsertPoint(slow);
    b_.CreateCall(deopt_, {ctx_});
    b_.CreateBr(next);
    b_.SetInsertPoint(next);
  }

  // `cond ? then() : otherwise()`, each side evaluated only when taken.
  template <class Then, class Else>
  llvm::Value* Branch(llvm::Value* cond, Then then, Else otherwise) {
    llvm::Function* fn = b_.GetInsertBlock()->getParent();
    llvm::BasicBlock* a = llvm::BasicBlock::Create(c_, "then", fn);
    llvm::BasicBlock* b = llvm::BasicBlock::Create(c_, "else", fn);
    llvm::BasicBlock* join = llvm::BasicBlock::Create(c_, "join", fn);
    b_.CreateCondBr(cond, a, b);
    b_.SetInsertPoint(a);
    llvm::Value* va = then();
    llvm::BasicBlock* end_a = b_.GetInsertBlock();
    b_.CreateBr(join);
    b_.SetInsertPoint(b);
    llvm::Value* vb = otherwise();
    llvm::BasicBlock* end_b = b_.GetInsertBlock();
    b_.CreateBr(join);
    b_.SetInsertPoint(join);
    llvm::PHINode* phi = b_.CreatePHI(dbl_, 2);
    phi->addIncoming(va, end_a);
    phi->addIncoming(vb, end_b);
    return phi;
  }

  llvm::Value* Emit(const ir::Expr& e) {
    switch (e.op) {
      case ExprOp::Const:
        return Const(e.constant.num);
      case ExprOp::Attr:
        return b_.CreateCall(attr_, {ctx_, b_.getInt32(e.index)});
      case ExprOp::Param:
        if (fn_ >= 0) return frame_[e.index];
        return b_.CreateCall(param_, {ctx_, b_.getInt32(e.index)});
      case ExprOp::ShapeAttr:
        return b_.CreateCall(shape_attr_, {ctx_, b_.getInt32(e.index)});
      case ExprOp::Builtin:
        return EmitBuiltin(e);
      case ExprOp::Function: {
        std::vector<llvm::Value*> args{ctx_};
        for (const ir::ExprPtr& a : e.args) args.push_back(Emit(*a));
        return b_.CreateCall(functions_[e.index], args);
      }
      case ExprOp::Select: {
        llvm::Value* cond = Truthy(Emit(*e.args[0]));
        return Branch(
            cond, [&] { return Emit(*e.args[1]); }, [&] { return Emit(*e.args[2]); });
      }
      case ExprOp::And: {
        llvm::Value* first = Truthy(Emit(*e.args[0]));
        return Branch(
            first, [&] { return FromBool(Truthy(Emit(*e.args[1]))); }, [&] { return Const(0.0); });
      }
      case ExprOp::Or: {
        llvm::Value* first = Truthy(Emit(*e.args[0]));
        return Branch(
            first, [&] { return Const(1.0); }, [&] { return FromBool(Truthy(Emit(*e.args[1]))); });
      }
      case ExprOp::Neg:
        return b_.CreateFNeg(Emit(*e.args[0]));
      case ExprOp::Not:
        return FromBool(b_.CreateFCmpOEQ(Emit(*e.args[0]), Const(0.0)));
      default:
        break;
    }
    llvm::Value* l = Emit(*e.args[0]);
    llvm::Value* r = Emit(*e.args[1]);
    switch (e.op) {
      case ExprOp::Add:
        return b_.CreateFAdd(l, r);
      case ExprOp::Sub:
        return b_.CreateFSub(l, r);
      case ExprOp::Mul:
        return b_.CreateFMul(l, r);
      case ExprOp::Div:
        DeoptIf(b_.CreateFCmpOEQ(r, Const(0.0)));
        return b_.CreateFDiv(l, r);
      case ExprOp::Mod:
        DeoptIf(b_.CreateFCmpOEQ(r, Const(0.0)));
        return Call("SgJitFmod", {l, r});
      case ExprOp::Lt:
        return FromBool(b_.CreateFCmpOLT(l, r));
      case ExprOp::Le:
        return FromBool(b_.CreateFCmpOLE(l, r));
      case ExprOp::Gt:
        return FromBool(b_.CreateFCmpOGT(l, r));
      case ExprOp::Ge:
        return FromBool(b_.CreateFCmpOGE(l, r));
      case ExprOp::Eq:
        return FromBool(b_.CreateFCmpOEQ(l, r));
      case ExprOp::Ne:
        return FromBool(b_.CreateFCmpUNE(l, r));
      default:
        return Const(0.0);
    }
  }

  llvm::Value* EmitBuiltin(const ir::Expr& e) {
    std::vector<llvm::Value*> x;
    for (const ir::ExprPtr& a : e.args) x.push_back(Emit(*a));
    auto b = static_cast<BuiltinKind>(e.index);
    switch (b) {
      case BuiltinKind::Min:
        return Min(x[0], x[1]);
      case BuiltinKind::Max:
        return Max(x[0], x[1]);
      case BuiltinKind::Floor:
        return Intrinsic(llvm::Intrinsic::floor, x[0]);
      case BuiltinKind::Ceil:
        return Intrinsic(llvm::Intrinsic::ceil, x[0]);
      case BuiltinKind::Round:
        return Intrinsic(llvm::Intrinsic::round, x[0]);
      case BuiltinKind::Rint:
        return Intrinsic(llvm::Intrinsic::nearbyint, x[0]);
      case BuiltinKind::Abs:
        return Intrinsic(llvm::Intrinsic::fabs, x[0]);
      case BuiltinKind::Sqrt:
        return Intrinsic(llvm::Intrinsic::sqrt, x[0]);
      case BuiltinKind::Pow:
        return Call("SgJitPow", {x[0], x[1]});
      case BuiltinKind::Exp:
        return Call("SgJitExp", {x[0]});
      case BuiltinKind::Ln:
        return Call("SgJitLog", {x[0]});
      case BuiltinKind::Log10:
        return Call("SgJitLog10", {x[0]});
      case BuiltinKind::Sin:
        return Call("SgJitSin", {b_.CreateFMul(x[0], Const(kDeg))});
      case BuiltinKind::Cos:
        return Call("SgJitCos", {b_.CreateFMul(x[0], Const(kDeg))});
      case BuiltinKind::Tan:
        return Call("SgJitTan", {b_.CreateFMul(x[0], Const(kDeg))});
      case BuiltinKind::Asin:
        return b_.CreateFDiv(Call("SgJitAsin", {x[0]}), Const(kDeg));
      case BuiltinKind::Acos:
        return b_.CreateFDiv(Call("SgJitAcos", {x[0]}), Const(kDeg));
      case BuiltinKind::Atan:
        return b_.CreateFDiv(Call("SgJitAtan", {x[0]}), Const(kDeg));
      case BuiltinKind::Atan2:
        return b_.CreateFDiv(Call("SgJitAtan2", {x[0], x[1]}), Const(kDeg));
      case BuiltinKind::Sign:
        return b_.CreateSelect(b_.CreateFCmpOGT(x[0], Const(0.0)), Const(1.0),
                               b_.CreateSelect(b_.CreateFCmpOLT(x[0], Const(0.0)), Const(-1.0), Const(0.0)));
      case BuiltinKind::Clamp:
        return Min(Max(x[0], x[1]), x[2]);
      case BuiltinKind::IsNan:
        return FromBool(b_.CreateFCmpUNO(x[0], x[0]));
      case BuiltinKind::IsInf:
        return FromBool(b_.CreateFCmpOEQ(Intrinsic(llvm::Intrinsic::fabs, x[0]), Const(INFINITY)));
      case BuiltinKind::Rand: {
        llvm::Value* lo = x.size() == 2 ? x[0] : Const(0.0);
        llvm::Value* hi = x.size() == 2 ? x[1] : x.size() == 1 ? x[0] : Const(1.0);
        llvm::Value* u = b_.CreateCall(rand_, {ctx_});
        return b_.CreateFAdd(lo, b_.CreateFMul(b_.CreateFSub(hi, lo), u));
      }
      case BuiltinKind::Prob:
        return FromBool(b_.CreateFCmpOLT(b_.CreateCall(rand_, {ctx_}), x[0]));
      default:
        return Const(0.0);
    }
  }

  const ir::Program& p_;
  detail::Analysis an_;
  llvm::LLVMContext& c_;
  llvm::Module& m_;
  llvm::IRBuilder<> b_;
  llvm::Type* dbl_ = nullptr;
  llvm::Type* ptr_ = nullptr;
  llvm::Function *attr_, *param_, *shape_attr_, *rand_, *deopt_, *enter_, *leave_;
  std::map<std::string, llvm::Function*> library_;
  std::vector<llvm::Function*> functions_;
  llvm::Value* ctx_ = nullptr;
  std::vector<llvm::Value*> frame_;
  int fn_ = -1;
};

void Optimize(llvm::Module& m) {
  llvm::LoopAnalysisManager lam;
  llvm::FunctionAnalysisManager fam;
  llvm::CGSCCAnalysisManager cgam;
  llvm::ModuleAnalysisManager mam;
  llvm::PassBuilder pb;
  pb.registerModuleAnalyses(mam);
  pb.registerCGSCCAnalyses(cgam);
  pb.registerFunctionAnalyses(fam);
  pb.registerLoopAnalyses(lam);
  pb.crossRegisterProxies(lam, fam, cgam, mam);
  pb.buildPerModuleDefaultPipeline(llvm::OptimizationLevel::O2).run(m, mam);
}

std::string Message(llvm::Error e) {
  std::string text;
  llvm::raw_string_ostream os(text);
  os << e;
  return os.str();
}

// Programs compiled in this process, newest last (a few dozen at most: the
// extractor derives many small grammars in one run).
std::mutex cache_mutex;
std::deque<std::pair<std::string, std::shared_ptr<const Table>>> cache;
constexpr size_t kCacheSize = 32;

std::unique_ptr<llvm::orc::LLJIT> MakeJit(const Hooks& hooks, std::string& error) {
  static std::once_flag init;
  std::call_once(init, [] {
    llvm::InitializeNativeTarget();
    llvm::InitializeNativeTargetAsmPrinter();
  });
  auto jtmb = llvm::orc::JITTargetMachineBuilder::detectHost();
  if (!jtmb) {
    error = Message(jtmb.takeError());
    return nullptr;
  }
  // No fused multiply-add: the interpreter rounds every product.
  jtmb->getOptions().AllowFPOpFusion = llvm::FPOpFusion::Strict;
  auto jit = llvm::orc::LLJITBuilder().setJITTargetMachineBuilder(std::move(*jtmb)).create();
  if (!jit) {
    error = Message(jit.takeError());
    return nullptr;
  }
  llvm::orc::SymbolMap symbols;
  auto define = [&](const char* name, auto* address) {
    symbols[(*jit)->mangleAndIntern(name)] =
        llvm::JITEvaluatedSymbol(llvm::pointerToJITTargetAddress(address), llvm::JITSymbolFlags::Exported);
  };
  define("SgHookAttr", hooks.attr);
  define("SgHookParam", hooks.param);
  define("SgHookShapeAttr", hooks.shape_attr);
  define("SgHookRand", hooks.rand01);
  define("SgHookDeopt", hooks.deopt);
  define("SgHookEnter", hooks.enter);
  define("SgHookLeave", hooks.leave);
  for (const Library& l : kLibrary) define(l.name, l.address);
  if (llvm::Error e = (*jit)->getMainJITDylib().define(llvm::orc::absoluteSymbols(std::move(symbols)))) {
    error = Message(std::move(e));
    return nullptr;
  }
  return std::move(*jit);
}

}  // namespace

bool Available() { return true; }

void ClearCache() {
  std::lock_guard<std::mutex> lock(cache_mutex);
  cache.clear();
}

std::shared_ptr<const Table> Compile(const Plan& plan, const ir::Program& program, const Hooks& hooks,
                                     std::string& error) {
  // One compilation at a time: LLVM's setup is shared, and a second caller
  // of the same program then finds the first one's code.
  const std::string wanted = PlanKey(plan, program);
  std::lock_guard<std::mutex> lock(cache_mutex);
  for (auto& [key, table] : cache) {
    if (key == wanted) {
      auto copy = std::make_shared<Table>(*table);
      copy->cached = true;
      return copy;
    }
  }
  auto start = std::chrono::steady_clock::now();
  std::shared_ptr<llvm::orc::LLJIT> jit = MakeJit(hooks, error);
  if (!jit) return nullptr;
  auto context = std::make_unique<llvm::LLVMContext>();
  auto module = std::make_unique<llvm::Module>("splitgram", *context);
  module->setDataLayout(jit->getDataLayout());
  Codegen gen(plan, program, *context, *module);
  gen.Functions();
  std::vector<std::pair<uint32_t, std::string>> names;
  for (const ir::Expr* root : plan.roots) names.emplace_back(root->id, gen.Root(*root));
  std::string problems;
  llvm::raw_string_ostream os(problems);
  if (llvm::verifyModule(*module, &os)) {
    error = "the JIT made invalid code: " + os.str();
    return nullptr;
  }
  Optimize(*module);
  if (llvm::Error e = jit->addIRModule(llvm::orc::ThreadSafeModule(std::move(module), std::move(context)))) {
    error = Message(std::move(e));
    return nullptr;
  }
  auto table = std::make_shared<Table>();
  table->entries.assign(program.expr_count + 1, Entry{});
  for (size_t i = 0; i < names.size(); ++i) {
    auto symbol = jit->lookup(names[i].second);
    if (!symbol) {
      error = Message(symbol.takeError());
      return nullptr;
    }
    Entry& entry = table->entries[names[i].first];
    entry.fn = reinterpret_cast<NativeFn>(static_cast<uintptr_t>(symbol->getAddress()));
    entry.boolean = gen.KindOf(*plan.roots[i]) == Kind::Bool;
  }
  table->roots = plan.roots.size();
  table->nodes = plan.nodes;
  table->compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  table->owner = std::move(jit);
  cache.emplace_back(wanted, table);
  if (cache.size() > kCacheSize) cache.pop_front();
  return table;
}

}  // namespace sg::jit
