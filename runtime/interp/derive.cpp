#include "runtime/interp/derive.h"

#include "runtime/geometry/uv_ops.h"
#include "runtime/geometry/primitives.h"
#include "runtime/geometry/scatter.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/interp/shape_builtins.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "compiler/ir/eval.h"
#include "runtime/geometry/footprint_ops.h"
#include "runtime/geometry/geometry.h"
#include "runtime/geometry/polygons.h"
#include "runtime/interp/assets.h"
#include "runtime/interp/work_pool.h"

namespace sg {

namespace {

using geo::Geometry;
using geo::Scope;
using geo::Vec3;
using ir::Value;

constexpr double kDegToRad = M_PI / 180.0;

uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t ChildSeed(uint64_t parent, uint64_t ordinal) { return SplitMix(parent ^ SplitMix(ordinal + 1)); }

// Everything a shape carries besides the code it runs.
struct ShapeState {
  Scope scope;
  Geometry geom;
  std::array<float, 3> color{0.8f, 0.8f, 0.8f};
  // Whether color() set the colour: CGA's shape material, when set, overrides
  // the geometry's own (an inserted asset's); unset, the asset's shows.
  bool color_set = false;
  std::shared_ptr<const std::string> material;
  // The materials the geometry's faces refer to (Face::material k > 0 is
  // element k - 1), from the asset i() inserted.
  std::shared_ptr<const std::vector<MeshMaterial>> geom_materials;
  // texture(): the colour map (a resolved path); setupProjection's
  // projection of uv set 0, which projectUV applies.
  std::shared_ptr<const std::string> texture;
  std::shared_ptr<const geo::UvProjection> projection;
  int32_t split_index = 0, split_total = 1, comp_index = 0, comp_total = 1;
  // The selector of the last comp (comp.sel); it points into the program.
  const std::string* comp_sel = nullptr;
  uint64_t seed = 0;
  uint32_t depth = 0;
  uint32_t lot = 0;
  // Attr values given by set(attr, value) on this shape or an ancestor.
  std::shared_ptr<const std::vector<std::pair<uint32_t, Value>>> set_attrs;
};

// A new shape made from `cur` by a split, repeat, comp or setback: it keeps the
// colour, material, lot and set attrs; the caller gives it scope, geometry and indices.
ShapeState Successor(const ShapeState& cur) {
  ShapeState child;
  child.color = cur.color;
  child.color_set = cur.color_set;
  child.material = cur.material;
  child.geom_materials = cur.geom_materials;
  child.texture = cur.texture;
  child.projection = cur.projection;
  child.lot = cur.lot;
  child.set_attrs = cur.set_attrs;
  child.comp_sel = cur.comp_sel;
  return child;
}

// The values of a rule's parameters, shared by the shapes its body makes.
using Frame = std::vector<Value>;

struct Task {
  ShapeState shape;
  const ir::Body* body = nullptr;
  std::shared_ptr<const Frame> frame;
  uint32_t rule = 0;
};

// One lot's attribute values.
struct LotContext {
  std::vector<Value> attrs;
  // The start shape's scope origin (initialShape.origin.p*).
  Vec3 origin;
};

// Triangles of every chunk one thread ran, back to back in huge-page blocks.
struct Arena {
  BlockBuffer<float> positions, normals;
  BlockBuffer<uint32_t> indices, tri_group;
  // Texture coordinates of the few vertices that have them (textured asset
  // faces): the vertex (chunk-local) and its u, v.
  BlockBuffer<uint32_t> uv_vertex;
  BlockBuffer<float> uv_value;
  // First vertex (chunk-local) of each terminal instance with geometry, and
  // the start shape (lot) it grew from.
  BlockBuffer<uint32_t> instances, instance_lots;
};

// Where one chunk's output lies in its thread's arena.
struct ArenaRange {
  size_t positions = 0, indices = 0, tri_group = 0, instances = 0, uvs = 0;
};

// Output of one piece of the derivation, in depth-first order; the pieces
// after it are its children, in order. A chunk runs start to end on one
// thread, so its triangles are one contiguous range of that thread's arena.
struct Chunk {
  int arena = -1;
  ArenaRange begin, end;
  // Local groups as (symbol, local material).
  std::vector<std::pair<uint32_t, uint32_t>> groups;
  std::vector<MeshMaterial> materials;
  std::vector<uint64_t> symbol_instances;
  std::vector<std::string> log;
  // Repeat constructs applied by this chunk, by construct.
  std::map<const void*, PatternTally> patterns;
  std::vector<std::unique_ptr<Chunk>> children;
};

// State shared by every worker of one derivation.
struct Shared {
  const ir::Program& program;
  const DeriveOptions& options;
  std::vector<LotContext> lots;
  AssetCache assets;
  std::atomic<uint64_t> shapes{0};
  std::atomic<uint64_t> triangles{0};
  std::atomic<bool> stop{false};
  // One output arena per worker thread.
  std::vector<Arena> arenas;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mutex error_mutex;
  // Errors with the DFS position of the task that raised them, so the
  // reported order does not depend on thread timing.
  std::vector<Diagnostic> errors;
  // Warnings that let derivation go on (Warn), once per source position.
  std::vector<Diagnostic> warnings;
  WorkPool* pool = nullptr;

  Shared(const ir::Program& p, const DeriveOptions& o)
      : program(p), options(o), assets(o.limits.mesh()) {}

  void Fail(DiagKind kind, Span span, std::string message) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (errors.size() < 20) {
      Diagnostic d{kind, InfoOf(kind).severity, span, std::move(message), {}, {}};
      errors.push_back(std::move(d));
    }
    stop = true;
  }

  // A warning that does not stop derivation, once per source position.
  void Warn(DiagKind kind, Span span, std::string message) {
    std::lock_guard<std::mutex> lock(error_mutex);
    for (const Diagnostic& d : warnings) {
      if (d.kind == kind && d.span.file == span.file && d.span.begin == span.begin) return;
    }
    if (warnings.size() < 20) warnings.push_back({kind, InfoOf(kind).severity, span, std::move(message), {}, {}});
  }
};

// Evaluation state for one expression.
struct EvalCtx {
  const LotContext* lot = nullptr;
  const Frame* frame = nullptr;
  const ShapeState* shape = nullptr;
  uint64_t* rand_counter = nullptr;
  int call_depth = 0;
  std::string error;
  Span error_span;
};

class Worker {
 public:
  Worker(Shared& shared, Chunk& out, Arena& arena) : s_(shared), p_(shared.program), out_(out), arena_(arena) {
    out_.symbol_instances.assign(p_.symbols.size(), 0);
    out_.begin = Mark();
    out_.end = out_.begin;
  }

  ArenaRange Mark() const {
    return {arena_.positions.size(), arena_.indices.size(), arena_.tri_group.size(), arena_.instances.size(),
            arena_.uv_vertex.size()};
  }

  ~Worker() {
    Flush();
    out_.end = Mark();
  }

  // Runs one task: picks its branch, executes its sequence, pushes its
  // successors on `stack` (last first, so they pop in order).
  void Run(Task& task, std::vector<Task>& stack);

  void Flush() {
    if (local_shapes_) {
      s_.shapes += local_shapes_;
      if (s_.options.progress) *s_.options.progress += local_shapes_;
      local_shapes_ = 0;
    }
  }

  uint64_t processed() const { return processed_; }

  Value Eval(const ir::Expr& e, EvalCtx& ctx);

 private:
  bool Check(EvalCtx& ctx) {
    if (!ctx.error.empty()) {
      s_.Fail(DiagKind::RuntimeTypeError, ctx.error_span, ctx.error);
      return false;
    }
    return true;
  }

  Value EvalShapeAttr(ir::ShapeAttrKind a, const ShapeState& s, const LotContext* lot);
  // A repeat's or scatter's count within --max-repeat; else the error is raised.
  bool WithinCopyLimit(const char* what, double count, Span span) {
    if (std::isfinite(count) && count <= static_cast<double>(s_.options.limits.max_repeat)) return true;
    s_.Fail(DiagKind::LimitReached, span,
            fmt::format("{} count {} is more than the limit of {} (raise it with `--max-repeat`)", what, count,
                        s_.options.limits.max_repeat));
    return false;
  }
  void Tally(const void* construct, Span span, uint64_t copies) {
    PatternTally& t = out_.patterns[construct];
    t.span = span;
    ++t.applications;
    t.copies += copies;
  }
  Value EvalShapeBuiltin(ir::BuiltinKind b, const Value* args, size_t n, const ir::Expr& e, EvalCtx& ctx) {
    struct Draw {
      Worker* w;
      EvalCtx* ctx;
    } draw{this, &ctx};
    ShapeBuiltinCtx c;
    c.program = &p_;
    c.scope = &ctx.shape->scope;
    c.geom = &ctx.shape->geom;
    c.file = e.span.file;
    c.assets = &s_.assets;
    c.log = &out_.log;
    c.draw = [](void* d) { return static_cast<Draw*>(d)->w->Rand01(*static_cast<Draw*>(d)->ctx); };
    c.draw_state = &draw;
    std::string warning;
    c.missing_assets_warn = s_.options.missing_assets_warn;
    c.warning = &warning;
    Value out = Value::Float(0);
    std::string error;
    if (!ApplyShapeBuiltin(b, args, n, c, out, error) && ctx.error.empty()) {
      ctx.error = error;
      ctx.error_span = e.span;
    }
    if (!warning.empty()) s_.Warn(DiagKind::MissingAsset, e.span, warning);
    return out;
  }
  // CGA's comp function (ir::ExprOp::CompValues): one value per face, or per
  // edge of the first face, from the first selector that takes it.
  Value CompValues(const ir::Expr& e, EvalCtx& ctx);
  double Rand01(EvalCtx& ctx) {
    uint64_t bits = SplitMix(ctx.shape->seed ^ SplitMix(0x5eedull + (*ctx.rand_counter)++));
    return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);
  }
  // A number an operation consumes (a size, an angle, a count): strings and
  // values that are not finite (sqrt(-1), pow(10, 400)) stop derivation here,
  // before they reach the geometry.
  double Num(const ir::Expr& e, EvalCtx& ctx) {
    Value v = Eval(e, ctx);
    if (!ctx.error.empty()) {
      return 0;
    }
    if (v.type == ir::Type::String) {
      ctx.error = fmt::format("expected a number, got the string \"{}\"", v.text());
      ctx.error_span = e.span;
      return 0;
    }
    if (v.arr) {
      ctx.error = fmt::format("expected a number, got the array {}", v.ToString());
      ctx.error_span = e.span;
      return 0;
    }
    if (!std::isfinite(v.num)) {
      ctx.error = fmt::format("this value is not a finite number ({})", v.num);
      ctx.error_span = e.span;
      return 0;
    }
    return v.num;
  }

  const ir::Body* Select(const ir::Body* body, EvalCtx& ctx);
  bool Execute(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<ShapeState>& pushed,
               std::vector<Task>& kids, EvalCtx& ctx, uint64_t& ordinal);
  bool ApplyOperation(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<ShapeState>& pushed,
                      std::vector<Task>& kids, EvalCtx& ctx, uint64_t& ordinal);
  void Split(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
             uint64_t& ordinal);
  void Repeat(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
              uint64_t& ordinal);
  // `index` holds each case's face index (computed ones evaluated for this shape).
  void Comp(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, uint64_t& ordinal,
            const std::vector<int>& index);
  void CompEdgesOrVertices(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids,
                           uint64_t& ordinal, bool edges, const std::vector<int>& index);
  void Scatter(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
               uint64_t& ordinal);
  void SetbackOp(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
                 uint64_t& ordinal);
  bool Insert(const ir::Instr& in, ShapeState& cur, EvalCtx& ctx);
  bool Texturing(const ir::Instr& in, ShapeState& cur, EvalCtx& ctx);
  Task MakeChild(const ShapeState& shape, const ir::Body* body, const Task& parent, uint64_t& ordinal);
  void Emit(const ShapeState& shape, uint32_t symbol, Span span);
  // The group of a face of `shape`: the asset's own material of the face
  // unless the shape's material is set, else the shape's; `*textured` when
  // that material has a texture and the face texture coordinates for it.
  uint32_t GroupOf(uint32_t symbol, const ShapeState& shape, uint16_t face_material, bool has_uvs, bool* textured);
  bool CountShape(Span span);

  Shared& s_;
  const ir::Program& p_;
  Chunk& out_;
  Arena& arena_;
  uint64_t local_shapes_ = 0;
  uint64_t processed_ = 0;
  // Last group used, since consecutive terminals usually share one.
  uint32_t last_symbol_ = UINT32_MAX;
  std::array<float, 3> last_color_{};
  const std::string* last_material_ = nullptr;
  const MeshMaterial* last_own_ = nullptr;
  const std::string* last_texture_ = nullptr;
  uint32_t last_group_ = 0;
  std::vector<uint32_t> tri_scratch_;
  std::vector<geo::Vec2> flat_scratch_;
  std::vector<ShapeState> pushed_;
  Scope entry_scope_;
};

bool Worker::CountShape(Span span) {
  if (++local_shapes_ >= 4096) {
    Flush();
    const DeriveLimits& lim = s_.options.limits;
    if (s_.shapes > lim.max_shapes) {
      s_.Fail(DiagKind::LimitReached, span,
              fmt::format("derivation made more than {} shapes (raise it with `--max-shapes`)", lim.max_shapes));
      return false;
    }
    if (lim.max_seconds > 0) {
      double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - s_.start).count();
      if (secs > lim.max_seconds) {
        s_.Fail(DiagKind::LimitReached, span,
                fmt::format("derivation ran longer than {} s (raise it with `--max-seconds`)", lim.max_seconds));
        return false;
      }
    }
  }
  return true;
}

Value Worker::EvalShapeAttr(ir::ShapeAttrKind a, const ShapeState& s, const LotContext* lot) {
  using A = ir::ShapeAttrKind;
  const Scope& sc = s.scope;
  switch (a) {
    case A::ScopeSx:
      return Value::Float(sc.size.x);
    case A::ScopeSy:
      return Value::Float(sc.size.y);
    case A::ScopeSz:
      return Value::Float(sc.size.z);
    case A::ScopeTx:
      return Value::Float(sc.origin.x);
    case A::ScopeTy:
      return Value::Float(sc.origin.y);
    case A::ScopeTz:
      return Value::Float(sc.origin.z);
    case A::ScopeRx:
    case A::ScopeRy:
    case A::ScopeRz: {
      // Euler angles (XYZ) of the scope's rotation matrix [x y z].
      const Vec3 &X = sc.axis[0], &Y = sc.axis[1], &Z = sc.axis[2];
      double ry = std::asin(std::clamp(Z.x, -1.0, 1.0));
      double rx = std::atan2(-Z.y, Z.z);
      double rz = std::atan2(-Y.x, X.x);
      double v = a == A::ScopeRx ? rx : a == A::ScopeRy ? ry : rz;
      return Value::Float(v / kDegToRad);
    }
    case A::SplitIndex:
      return Value::Float(s.split_index);
    case A::SplitTotal:
      return Value::Float(s.split_total);
    case A::CompIndex:
      return Value::Float(s.comp_index);
    case A::CompTotal:
      return Value::Float(s.comp_total);
    case A::CompSel:
      return Value::String(s.comp_sel ? *s.comp_sel : std::string());
    case A::ScopeElevation:
      return Value::Float(sc.origin.y);
    case A::GeometryArea:
      return Value::Float(geo::Area(s.geom));
    case A::LotIndex:
      return Value::Float(s.lot);
    case A::InitialStartRule:
      return Value::String(p_.rules.empty() ? std::string() : p_.rules[p_.start_rule].name);
    case A::InitialName:
      return Value::String(fmt::format("lot{}", s.lot));
    case A::InitialOriginPx:
    case A::InitialOriginPy:
    case A::InitialOriginPz: {
      Vec3 o = lot ? lot->origin : Vec3{};
      return Value::Float(o[static_cast<int>(a) - static_cast<int>(A::InitialOriginPx)]);
    }
  }
  return Value::Float(0);
}

Value Worker::Eval(const ir::Expr& e, EvalCtx& ctx) {
  if (!ctx.error.empty()) {
    return Value::Float(0);
  }
  switch (e.op) {
    case ir::ExprOp::Const:
      return e.constant;
    case ir::ExprOp::Attr:
      if (ctx.shape != nullptr && ctx.shape->set_attrs) {
        for (const auto& [index, value] : *ctx.shape->set_attrs) {
          if (index == e.index) return value;
        }
      }
      return ctx.lot->attrs[e.index];
    case ir::ExprOp::Param:
      return ctx.frame != nullptr && e.index < ctx.frame->size() ? (*ctx.frame)[e.index] : Value::Float(0);
    case ir::ExprOp::ShapeAttr:
      return EvalShapeAttr(static_cast<ir::ShapeAttrKind>(e.index), *ctx.shape, ctx.lot);
    case ir::ExprOp::Builtin: {
      auto b = static_cast<ir::BuiltinKind>(e.index);
      Value args[3];
      size_t n = std::min<size_t>(e.args.size(), 3);
      for (size_t i = 0; i < n; ++i) args[i] = Eval(*e.args[i], ctx);
      if (b == ir::BuiltinKind::Rand) {
        double lo = n == 2 ? args[0].num : 0, hi = n == 2 ? args[1].num : n == 1 ? args[0].num : 1;
        return Value::Float(lo + (hi - lo) * Rand01(ctx));
      }
      if (ir::NeedsShape(b)) return EvalShapeBuiltin(b, args, n, e, ctx);
      if (b == ir::BuiltinKind::ListRandom) {
        return Value::String(ir::ListPick(args[0].type == ir::Type::String ? args[0].text() : args[0].ToString(),
                                          Rand01(ctx)));
      }
      if (b == ir::BuiltinKind::Prob) {
        return Value::Bool(Rand01(ctx) < args[0].num);
      }
      ir::EvalResult r = ir::ApplyBuiltin(b, args, n);
      if (!r.ok() && ctx.error.empty()) {
        ctx.error = r.error;
        ctx.error_span = e.span;
      }
      return r.value;
    }
    case ir::ExprOp::Function: {
      if (ctx.call_depth >= 256) {
        if (ctx.error.empty()) {
          ctx.error = fmt::format("function `{}` called itself more than 256 times deep", p_.functions[e.index].name);
          ctx.error_span = e.span;
        }
        return Value::Float(0);
      }
      const ir::Function& fn = p_.functions[e.index];
      Frame args;
      args.reserve(e.args.size() + fn.locals.size());
      for (const auto& a : e.args) args.push_back(Eval(*a, ctx));
      const Frame* saved = ctx.frame;
      ctx.frame = &args;
      ++ctx.call_depth;
      for (const auto& local : fn.locals) {
        Value v = Eval(*local, ctx);
        args.push_back(std::move(v));
      }
      Value v = Eval(*p_.functions[e.index].body, ctx);
      --ctx.call_depth;
      ctx.frame = saved;
      return v;
    }
    case ir::ExprOp::Select:
      return Eval(*e.args[0], ctx).truthy() ? Eval(*e.args[1], ctx) : Eval(*e.args[2], ctx);
    case ir::ExprOp::CompValues:
      return CompValues(e, ctx);
    case ir::ExprOp::Chance: {
      double r = Rand01(ctx) * 100.0, acc = 0;
      for (size_t i = 0; i + 1 < e.args.size(); i += 2) {
        acc += Num(*e.args[i], ctx);
        if (r < acc) return Eval(*e.args[i + 1], ctx);
      }
      return Eval(*e.args.back(), ctx);
    }
    case ir::ExprOp::MakeArray:
    case ir::ExprOp::Index: {
      std::vector<Value> vals;
      vals.reserve(e.args.size());
      for (const auto& a : e.args) vals.push_back(Eval(*a, ctx));
      if (!ctx.error.empty()) return Value::Float(0);
      ir::EvalResult r = e.op == ir::ExprOp::MakeArray ? ir::MakeArrayValue(vals.data(), vals.size(), e.index)
                                                       : ir::IndexValue(vals[0], vals.data() + 1, vals.size() - 1);
      if (!r.ok()) {
        ctx.error = r.error;
        ctx.error_span = e.span;
      }
      return r.value;
    }
    case ir::ExprOp::And: {
      if (!Eval(*e.args[0], ctx).truthy()) return Value::Bool(false);
      return Value::Bool(Eval(*e.args[1], ctx).truthy());
    }
    case ir::ExprOp::Or: {
      if (Eval(*e.args[0], ctx).truthy()) return Value::Bool(true);
      return Value::Bool(Eval(*e.args[1], ctx).truthy());
    }
    default: {
      Value args[2];
      size_t n = std::min<size_t>(e.args.size(), 2);
      for (size_t i = 0; i < n; ++i) args[i] = Eval(*e.args[i], ctx);
      ir::EvalResult r = ir::ApplyOperator(e.op, args, n);
      if (!r.ok() && ctx.error.empty()) {
        ctx.error = r.error;
        ctx.error_span = e.span;
      }
      return r.value;
    }
  }
}

const ir::Body* Worker::Select(const ir::Body* body, EvalCtx& ctx) {
  while (body != nullptr && body->kind != ir::Body::Kind::Sequence) {
    const ir::Body* next = nullptr;
    if (body->kind == ir::Body::Kind::Case) {
      for (const ir::Branch& br : body->branches) {
        if (Eval(*br.guard, ctx).truthy()) {
          next = br.body.get();
          break;
        }
      }
    } else {
      double r = Rand01(ctx) * 100.0;
      double acc = 0;
      for (const ir::Branch& br : body->branches) {
        acc += Num(*br.guard, ctx);
        if (r < acc) {
          next = br.body.get();
          break;
        }
      }
    }
    if (!ctx.error.empty()) {
      return nullptr;
    }
    body = next != nullptr ? next : body->otherwise.get();
  }
  return body;
}

Task Worker::MakeChild(const ShapeState& shape, const ir::Body* body, const Task& parent, uint64_t& ordinal) {
  Task t;
  t.shape = shape;
  t.shape.seed = ChildSeed(parent.shape.seed, ordinal++);
  t.shape.depth = parent.shape.depth + 1;
  t.body = body;
  t.frame = parent.frame;
  t.rule = parent.rule;
  return t;
}

void Worker::Run(Task& task, std::vector<Task>& stack) {
  ++processed_;
  if (!CountShape(p_.rules[task.rule].span)) {
    return;
  }
  if (task.shape.depth > s_.options.limits.max_depth) {
    s_.Fail(DiagKind::LimitReached, p_.rules[task.rule].span,
            fmt::format("derivation is deeper than {} shapes at rule `{}` (raise it with `--max-depth`)",
                        s_.options.limits.max_depth, p_.rules[task.rule].name));
    return;
  }
  uint64_t rand_counter = 0;
  EvalCtx ctx;
  ctx.lot = &s_.lots[task.shape.lot];
  ctx.frame = task.frame.get();
  ctx.shape = &task.shape;
  ctx.rand_counter = &rand_counter;
  const ir::Rule& rule = p_.rules[task.rule];
  if (!rule.locals.empty() && task.body == rule.body.get()) {
    // Entering the rule: its local variables join the frame, once for this shape
    // and everything its body makes.
    auto frame = std::make_shared<Frame>(task.frame ? *task.frame : Frame());
    frame->reserve(frame->size() + rule.locals.size());
    ctx.frame = frame.get();
    for (const auto& local : rule.locals) {
      Value v = Eval(*local, ctx);
      frame->push_back(std::move(v));
    }
    if (!Check(ctx)) return;
    task.frame = std::move(frame);
    ctx.frame = task.frame.get();
  }
  const ir::Body* seq = Select(task.body, ctx);
  if (!Check(ctx) || seq == nullptr) {
    return;
  }
  ShapeState cur = std::move(task.shape);
  // Successors are made from `task` (MakeChild reads its seed and depth).
  task.shape.seed = cur.seed;
  task.shape.depth = cur.depth;
  // center() without a push refers to the scope the rule started with.
  entry_scope_ = cur.scope;
  ctx.shape = &cur;
  pushed_.clear();
  // Successors collect here and go on the stack last first, so they pop in order.
  size_t first_kid = stack.size();
  uint64_t ordinal = 0;
  for (const ir::Instr& in : seq->instrs) {
    if (!Execute(in, cur, task, pushed_, stack, ctx, ordinal)) {
      stack.resize(first_kid);
      return;
    }
  }
  if (!seq->has_successors) {
    Emit(cur, p_.rules[task.rule].self_symbol, p_.rules[task.rule].span);
  }
  std::reverse(stack.begin() + static_cast<std::ptrdiff_t>(first_kid), stack.end());
}

bool Worker::Execute(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<ShapeState>& pushed,
                     std::vector<Task>& kids, EvalCtx& ctx, uint64_t& ordinal) {
  switch (in.kind) {
    case ir::InstrKind::Nil:
    case ir::InstrKind::Ignored:
      return true;
    case ir::InstrKind::Push:
      pushed.push_back(cur);
      return true;
    case ir::InstrKind::Pop:
      if (!pushed.empty()) {
        cur = std::move(pushed.back());
        pushed.pop_back();
      }
      return true;
    case ir::InstrKind::Leaf:
      Emit(cur, in.target, in.span);
      return true;
    case ir::InstrKind::Call: {
      auto frame = std::make_shared<Frame>();
      frame->reserve(in.call_args.size());
      for (const auto& a : in.call_args) frame->push_back(Eval(*a, ctx));
      if (!Check(ctx)) return false;
      Task t = MakeChild(cur, p_.rules[in.target].body.get(), task, ordinal);
      t.frame = frame->empty() ? nullptr : std::move(frame);
      t.rule = in.target;
      kids.push_back(std::move(t));
      return true;
    }
    case ir::InstrKind::Operation:
      return ApplyOperation(in, cur, task, pushed, kids, ctx, ordinal);
  }
  return true;
}

// Size of each part of a split, CGA's way: absolute and relative parts take
// their size, floating parts share what is left in proportion to their nominal
// sizes, a repeat group is laid as many times as fits (rounded, stretching its
// floating parts; floor when it has none). Zero and negative sizes make no part.
struct Slot {
  double lo, hi;
  const ir::SplitPart* part;
};

class SplitLayout {
 public:
  using OnGroup = std::function<void(const void* construct, Span span, uint64_t copies)>;
  SplitLayout(std::function<double(const ir::Expr&)> eval, OnGroup on_group)
      : eval_(std::move(eval)), on_group_(std::move(on_group)) {}

  bool Lay(const std::vector<ir::SplitPart>& parts, bool repeat_all, double total, std::vector<Slot>& out,
           uint64_t max_parts, std::string& error) {
    max_parts_ = max_parts;
    if (repeat_all) {
      return LayGroup(parts, total, total, 0, out, error, &parts, Span{});
    }
    double fixed = 0, floats = 0;
    int groups = 0;
    std::vector<double> sizes(parts.size(), 0);
    for (size_t i = 0; i < parts.size(); ++i) {
      const ir::SplitPart& p = parts[i];
      if (p.group) {
        ++groups;
        continue;
      }
      sizes[i] = Size(p, total);
      if (sizes[i] <= 0) continue;
      (p.kind == ir::SizeKind::Floating ? floats : fixed) += sizes[i];
    }
    double rest = total - fixed;
    double float_scale = 1;
    double per_group = 0;
    if (groups > 0) {
      per_group = std::max(0.0, rest - floats) / groups;
    } else if (floats > 0) {
      float_scale = std::max(0.0, rest) / floats;
    }
    double pos = 0;
    for (size_t i = 0; i < parts.size(); ++i) {
      const ir::SplitPart& p = parts[i];
      if (p.group) {
        if (!LayGroup(p.parts, per_group, total, pos, out, error, &p, p.span)) return false;
        pos += per_group;
        continue;
      }
      double sz = sizes[i];
      if (sz <= 0) continue;
      if (p.kind == ir::SizeKind::Floating) sz *= float_scale;
      if (!Add(pos, sz, total, &p, out, error)) return false;
      pos += sz;
    }
    return true;
  }

 private:
  double Size(const ir::SplitPart& p, double total) {
    double v = eval_(*p.size);
    return p.kind == ir::SizeKind::Relative ? v * total : v;
  }

  bool Add(double pos, double size, double total, const ir::SplitPart* p, std::vector<Slot>& out,
           std::string& error) {
    if (pos >= total - 1e-9 * std::max(1.0, total)) {
      return true;
    }
    if (out.size() >= max_parts_) {
      error = fmt::format("a split would make more than {} parts (raise it with `--max-shapes`)", max_parts_);
      return false;
    }
    out.push_back({pos, std::min(pos + size, total), p});
    return true;
  }

  bool LayGroup(const std::vector<ir::SplitPart>& parts, double length, double total, double start,
                std::vector<Slot>& out, std::string& error, const void* construct, Span span) {
    double fixed = 0, floats = 0;
    std::vector<double> sizes(parts.size(), 0);
    for (size_t i = 0; i < parts.size(); ++i) {
      if (parts[i].group) continue;
      sizes[i] = Size(parts[i], total);
      if (sizes[i] <= 0) continue;
      (parts[i].kind == ir::SizeKind::Floating ? floats : fixed) += sizes[i];
    }
    double nominal = fixed + floats;
    if (nominal <= 0 || length <= 0) {
      return true;
    }
    double n;
    double float_scale = 1;
    if (floats > 0) {
      n = std::max(1.0, std::round(length / nominal));
      float_scale = std::max(0.0, length / n - fixed) / floats;
    } else {
      n = std::floor(length / nominal + 1e-9);
    }
    if (n * static_cast<double>(parts.size()) > static_cast<double>(max_parts_)) {
      error = fmt::format("a repeat split would make {} parts, more than the limit of {} (raise it with `--max-shapes`)",
                          n * static_cast<double>(parts.size()), max_parts_);
      return false;
    }
    double pos = start;
    double end = start + length;
    if (on_group_) on_group_(construct, span, static_cast<uint64_t>(n));
    for (uint64_t r = 0; r < static_cast<uint64_t>(n); ++r) {
      for (size_t i = 0; i < parts.size(); ++i) {
        if (parts[i].group || sizes[i] <= 0) continue;
        double sz = parts[i].kind == ir::SizeKind::Floating ? sizes[i] * float_scale : sizes[i];
        if (!Add(pos, std::min(sz, end - pos), std::min(end, total), &parts[i], out, error)) return false;
        pos += sz;
      }
    }
    return true;
  }

  std::function<double(const ir::Expr&)> eval_;
  OnGroup on_group_;
  uint64_t max_parts_ = 0;
};

void Worker::Split(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
                   uint64_t& ordinal) {
  int k = static_cast<int>(in.axis);
  double total = cur.scope.size[k];
  std::vector<Slot> slots;
  std::string error;
  SplitLayout layout([&](const ir::Expr& e) { return Num(e, ctx); },
                     [&](const void* construct, Span span, uint64_t copies) {
                       Tally(construct, span.valid() ? span : in.span, copies);
                     });
  if (!layout.Lay(in.parts, in.repeat_all, total, slots, s_.options.limits.max_shapes, error)) {
    s_.Fail(DiagKind::LimitReached, in.span, error);
    return;
  }
  if (!Check(ctx)) return;
  bool adjust = in.args.size() < 2 || in.args[1].keyword != 1;
  for (size_t i = 0; i < slots.size(); ++i) {
    const Slot& slot = slots[i];
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.scope.origin += cur.scope.axis[k] * slot.lo;
    child.scope.size[k] = slot.hi - slot.lo;
    geo::ClipSlab(cur.geom, k, slot.lo, slot.hi, child.geom);
    if (adjust && !child.geom.empty()) {
      // CGA's default: the child's scope fits its geometry.
      geo::FitScope(child.scope, child.geom);
    }
    child.comp_index = cur.comp_index;
    child.comp_total = cur.comp_total;
    child.split_index = static_cast<int32_t>(i);
    child.split_total = static_cast<int32_t>(slots.size());
    kids.push_back(MakeChild(child, slot.part->body.get(), task, ordinal));
  }
}

void Worker::Repeat(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
                    uint64_t& ordinal) {
  int k = static_cast<int>(in.axis);
  double count = std::round(Num(*in.args[1].value, ctx));
  double step = Num(*in.args[2].value, ctx);
  Vec3 turn;
  for (int i = 0; i < 3; ++i) {
    turn[i] = in.args.size() > static_cast<size_t>(3 + i) ? Num(*in.args[3 + i].value, ctx) * kDegToRad : 0.0;
  }
  const ir::SplitPart& part = in.parts[0];
  double size = Num(*part.size, ctx);
  if (part.kind == ir::SizeKind::Relative) size *= cur.scope.size[k];
  if (!Check(ctx)) return;
  if (!WithinCopyLimit("repeat", count, in.span)) return;
  if (count >= 1) Tally(&in, in.span, static_cast<uint64_t>(count));
  for (int64_t i = 0; i < static_cast<int64_t>(count); ++i) {
    double lo = static_cast<double>(i) * step;
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.scope.origin += cur.scope.axis[k] * lo;
    child.scope.size[k] = size;
    geo::ClipSlab(cur.geom, k, lo, lo + size, child.geom);
    if (child.geom.empty()) {
      // Beyond the parent's geometry an instance is a box of its own size.
      child.geom = geo::Geometry();
    }
    if (turn.x != 0 || turn.y != 0 || turn.z != 0) {
      // Turn about the instance's centre, i steps of (rx, ry, rz).
      Vec3 centre = child.scope.ToWorld(child.scope.size * 0.5);
      for (int a = 0; a < 3; ++a) {
        double angle = turn[a] * static_cast<double>(i);
        if (angle == 0) continue;
        Vec3 about = child.scope.axis[a];
        for (Vec3& ax : child.scope.axis) ax = geo::RotateAbout(ax, about, angle);
      }
      child.scope.origin = centre - child.scope.DirToWorld(child.scope.size * 0.5);
    }
    child.split_index = static_cast<int32_t>(i);
    child.split_total = static_cast<int32_t>(count);
    kids.push_back(MakeChild(child, part.body.get(), task, ordinal));
  }
}

namespace {

// Classifies a face normal (in the parent scope's coordinates) for comp.
bool Matches(ir::Selector sel, int index, int face, const Vec3& n, geo::FaceTag tag) {
  using S = ir::Selector;
  constexpr double kTop = 0.70710678;
  bool top = n.y >= kTop, bottom = n.y <= -kTop;
  bool side = !top && !bottom;
  switch (sel) {
    case S::Top:
      return top;
    case S::Bottom:
      return bottom;
    case S::Side:
      return side;
    case S::Horizontal:
      return top || bottom;
    case S::Vertical:
      return std::fabs(n.y) < 0.1;
    case S::Front:
      return side && n.z >= std::fabs(n.x);
    case S::Back:
      return side && -n.z >= std::fabs(n.x);
    case S::Right:
      return side && n.x > std::fabs(n.z);
    case S::Left:
      return side && -n.x > std::fabs(n.z);
    case S::Inside:
      return tag == geo::FaceTag::Inside;
    case S::Border:
      return tag == geo::FaceTag::Border;
    case S::All:
      return true;
    case S::Index:
      return face == index;
    case S::Aslant:
      return n.y >= 0.1 && n.y < 0.995;
    case S::Nutant:
      return n.y <= -0.1 && n.y > -0.995;
    case S::Remainder:
    case S::Eave:
    case S::Ridge:
    case S::Hip:
    case S::Valley:
      // Edges only (CompEdgesOrVertices); no face is one.
      return false;
  }
  return false;
}

bool IsEdgeSelector(ir::Selector s) {
  using S = ir::Selector;
  return s == S::Vertical || s == S::Horizontal || s == S::Eave || s == S::Ridge || s == S::Hip || s == S::Valley;
}

// An edge by its direction (world y of `dir`) and height: vertical, horizontal,
// eave (horizontal at the shape's bottom), ridge (horizontal at its top), hip
// and valley (sloped; splitgram does not tell the two apart).
bool EdgeMatches(ir::Selector sel, const Vec3& dir, double y, double low, double high) {
  using S = ir::Selector;
  double tol = 1e-6 * std::max(1.0, high - low);
  bool level = std::fabs(dir.y) < 0.1;
  switch (sel) {
    case S::Vertical:
      return std::fabs(dir.y) > 0.995;
    case S::Horizontal:
      return level;
    case S::Eave:
      return level && y <= low + tol;
    case S::Ridge:
      return level && y >= high - tol && high - low > tol;
    case S::Hip:
    case S::Valley:
      return !level && std::fabs(dir.y) <= 0.995;
    default:
      return false;
  }
}

// A face's own scope: x along its first edge, z along its normal, y = z x x,
// origin at the minimum corner of its bounds; `local` gets its vertices.
void FaceScope(const Scope& parent, const Vec3* pts, uint32_t n, Scope& scope, Geometry& local) {
  Vec3 nz = geo::PolygonNormal(pts, n);
  Vec3 nx;
  for (uint32_t i = 0; i < n; ++i) {
    Vec3 e = pts[(i + 1) % n] - pts[i];
    e = e - nz * geo::Dot(e, nz);
    if (geo::Length(e) > 1e-12) {
      nx = geo::Normalized(e);
      break;
    }
  }
  Vec3 ny = geo::Cross(nz, nx);
  scope.axis[0] = parent.DirToWorld(nx);
  scope.axis[1] = parent.DirToWorld(ny);
  scope.axis[2] = parent.DirToWorld(nz);
  scope.origin = parent.ToWorld(pts[0]);
  local.verts.clear();
  local.faces.clear();
  local.uvs.clear();
  Vec3 q[64];
  std::vector<Vec3> big;
  Vec3* dst = q;
  if (n > 64) {
    big.resize(n);
    dst = big.data();
  }
  for (uint32_t i = 0; i < n; ++i) {
    Vec3 d = pts[i] - pts[0];
    dst[i] = {geo::Dot(d, nx), geo::Dot(d, ny), geo::Dot(d, nz)};
  }
  local.AddFace(dst, n);
  geo::FitScope(scope, local);
}

// Gives the one face FaceScope made the tag, material and texture coordinates
// of the face it came from (its corners are the same, in the same order).
void CarryFaceLook(const Geometry& src, const geo::Face& from, Geometry& local) {
  if (local.faces.empty()) return;
  geo::Face& f = local.faces[0];
  f.tag = from.tag;
  f.material = from.material;
  const float* uv = src.FaceUvs(from);
  if (uv != nullptr && f.count == from.count) local.uvs.assign(uv, uv + 2 * static_cast<size_t>(from.count));
}

// Turns a scope about its x axis so that y points along `up` (local), as CGA
// roofs have y along the footprint's normal; the geometry stays in place.
void UpAlignScope(ShapeState& s, const Vec3& up) {
  if (geo::Length(up) < 0.5 || up.y > 1 - 1e-12) {
    geo::FitScope(s.scope, s.geom);
    return;
  }
  Vec3 y = geo::Normalized(up);
  Vec3 x = Vec3{1, 0, 0} - y * y.x;
  if (geo::Length(x) < 1e-9) x = Vec3{0, 0, 1} - y * y.z;
  x = geo::Normalized(x);
  Vec3 z = geo::Cross(x, y);
  Scope next = s.scope;
  next.axis[0] = s.scope.DirToWorld(x);
  next.axis[1] = s.scope.DirToWorld(y);
  next.axis[2] = s.scope.DirToWorld(z);
  for (Vec3& v : s.geom.verts) v = {geo::Dot(v, x), geo::Dot(v, y), geo::Dot(v, z)};
  s.scope = next;
  geo::FitScope(s.scope, s.geom);
}

}  // namespace

Value Worker::CompValues(const ir::Expr& e, EvalCtx& ctx) {
  const geo::Geometry& g = ctx.shape->geom;
  const geo::Scope& scope = ctx.shape->scope;
  std::vector<Vec3> normals;
  bool edges = e.index == 1;
  if (edges) {
    normals = geo::EdgeOutwardNormals(g);
  } else {
    for (const geo::Face& f : g.faces) normals.push_back(geo::PolygonNormal(g.FaceVerts(f), f.count));
  }
  std::vector<Value> out;
  for (size_t k = 0; k < normals.size(); ++k) {
    double v = 0;
    for (size_t i = 0; i + 1 < e.args.size(); i += 2) {
      int code = static_cast<int>(e.args[i]->constant.num);
      auto sel = static_cast<ir::Selector>(code / 2);
      Vec3 n = code % 2 ? scope.DirToWorld(normals[k]) : normals[k];
      bool m = edges && sel == ir::Selector::Side ? Matches(ir::Selector::Left, 0, 0, n, {}) ||
                                                        Matches(ir::Selector::Right, 0, 0, n, {})
                                                  : Matches(sel, 0, static_cast<int>(k), n, {});
      if (m) {
        v = Num(*e.args[i + 1], ctx);
        break;
      }
    }
    out.push_back(Value::Float(v));
  }
  return Value::MakeArray(ir::Type::Float, 1, std::move(out));
}

void Worker::Comp(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, uint64_t& ordinal,
                  const std::vector<int>& index) {
  if (in.args[0].keyword != 0) {
    CompEdgesOrVertices(in, cur, task, kids, ordinal, in.args[0].keyword == 1, index);
    return;
  }
  uint32_t nf = cur.geom.faces.size();
  std::vector<int> owner(nf, -1);
  std::vector<int> per_case(in.cases.size(), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    const geo::Face& face = cur.geom.faces[f];
    Vec3 n = geo::PolygonNormal(cur.geom.FaceVerts(face), face.count);
    Vec3 world = cur.scope.DirToWorld(n);
    for (size_t c = 0; c < in.cases.size(); ++c) {
      if (Matches(in.cases[c].selector, index[c], static_cast<int>(f), in.cases[c].world ? world : n, face.tag)) {
        owner[f] = static_cast<int>(c);
        ++per_case[c];
        break;
      }
    }
  }
  // `selector = body`: one shape holding every face the selector took, in the
  // parent's scope orientation.
  for (size_t c = 0; c < in.cases.size(); ++c) {
    if (!in.cases[c].merged || per_case[c] == 0) continue;
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    for (uint32_t f = 0; f < nf; ++f) {
      if (owner[f] != static_cast<int>(c)) continue;
      const geo::Face& face = cur.geom.faces[f];
      child.geom.AddFaceFrom(cur.geom, face, cur.geom.FaceVerts(face), face.count);
    }
    geo::FitScope(child.scope, child.geom);
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_sel = &in.cases[c].name;
    kids.push_back(MakeChild(child, in.cases[c].body.get(), task, ordinal));
  }
  std::vector<int> seen(in.cases.size(), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    if (owner[f] < 0 || in.cases[owner[f]].merged) continue;
    const geo::Face& face = cur.geom.faces[f];
    ShapeState child = Successor(cur);
    FaceScope(cur.scope, cur.geom.FaceVerts(face), face.count, child.scope, child.geom);
    CarryFaceLook(cur.geom, face, child.geom);
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_index = seen[owner[f]]++;
    child.comp_total = per_case[owner[f]];
    child.comp_sel = &in.cases[owner[f]].name;
    kids.push_back(MakeChild(child, in.cases[owner[f]].body.get(), task, ordinal));
  }
}

void Worker::CompEdgesOrVertices(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids,
                                 uint64_t& ordinal, bool edges, const std::vector<int>& index) {
  std::vector<geo::Element> elements = edges ? geo::Edges(cur.geom) : geo::Vertices(cur.geom);
  std::vector<int> owner(elements.size(), -1);
  std::vector<int> per_case(in.cases.size(), 0);
  // The shape's lowest and highest world y, for eave and ridge edges.
  auto [low, high] = geo::WorldHeightRange(cur.scope, cur.geom);
  for (size_t i = 0; i < elements.size(); ++i) {
    const geo::Element& el = elements[i];
    Vec3 world = cur.scope.DirToWorld(el.normal);
    geo::FaceTag tag = el.border ? geo::FaceTag::Border : geo::FaceTag::Inside;
    for (size_t c = 0; c < in.cases.size(); ++c) {
      const ir::SelectorCase& sc = in.cases[c];
      // An edge is vertical or horizontal by its direction, the rest by its normal.
      Vec3 dir = sc.world ? cur.scope.DirToWorld(el.x) : el.x;
      bool m = edges && IsEdgeSelector(sc.selector)
                   ? EdgeMatches(sc.selector, dir, cur.scope.ToWorld(el.origin).y, low, high)
                   : Matches(sc.selector, index[c], static_cast<int>(i), sc.world ? world : el.normal, tag);
      if (m) {
        owner[i] = static_cast<int>(c);
        ++per_case[c];
        break;
      }
    }
  }
  std::vector<int> seen(in.cases.size(), 0);
  for (size_t i = 0; i < elements.size(); ++i) {
    if (owner[i] < 0) continue;
    const geo::Element& el = elements[i];
    ShapeState child = Successor(cur);
    Vec3 z = el.normal, x = el.x;
    child.scope.axis[0] = cur.scope.DirToWorld(x);
    child.scope.axis[1] = cur.scope.DirToWorld(geo::Cross(z, x));
    child.scope.axis[2] = cur.scope.DirToWorld(z);
    child.scope.origin = cur.scope.ToWorld(el.origin);
    child.scope.size = {el.length, 0, 0};
    child.split_index = cur.split_index;
    child.split_total = cur.split_total;
    child.comp_index = seen[owner[i]]++;
    child.comp_total = per_case[owner[i]];
    child.comp_sel = &in.cases[owner[i]].name;
    kids.push_back(MakeChild(child, in.cases[owner[i]].body.get(), task, ordinal));
  }
}

// scatter(domain, n [, distribution [, centre, sigma]]) { Body }: KeywordsOf(Scatter)
// in the checker orders surface, volume, scope, uniform, gaussian, then the centres.
void Worker::Scatter(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
                     uint64_t& ordinal) {
  double count = std::round(Num(*in.args[1].value, ctx));
  double sigma = in.args.size() > 4 ? Num(*in.args[4].value, ctx) : 0.16;
  if (!Check(ctx)) return;
  if (!WithinCopyLimit("scatter", count, in.span)) return;
  if (count < 1) return;
  geo::ScatterSpec spec;
  spec.domain = in.args[0].keyword == 0 ? geo::ScatterDomain::Surface : geo::ScatterDomain::Box;
  spec.count = static_cast<int>(count);
  spec.gaussian = in.args.size() > 2 && in.args[2].keyword == 4;
  const Vec3& s = cur.scope.size;
  int where = in.args.size() > 3 ? in.args[3].keyword : 5;
  // centre, front (+z), back, left, right (+x), top (+y), bottom.
  const Vec3 centers[] = {s * 0.5, {s.x / 2, s.y / 2, s.z}, {s.x / 2, s.y / 2, 0}, {0, s.y / 2, s.z / 2},
                          {s.x, s.y / 2, s.z / 2}, {s.x / 2, s.y, s.z / 2}, {s.x / 2, 0, s.z / 2}};
  spec.center = centers[std::clamp(where - 5, 0, 6)];
  spec.sigma = s * std::max(0.0, sigma);
  Tally(&in, in.span, static_cast<uint64_t>(count));
  std::vector<Vec3> points = geo::ScatterPoints(cur.geom, s, spec, [&] { return Rand01(ctx); });
  int index = 0;
  for (const Vec3& p : points) {
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.scope.origin = cur.scope.ToWorld(p);
    child.scope.size = {0, 0, 0};
    child.split_index = index++;
    child.split_total = static_cast<int32_t>(points.size());
    kids.push_back(MakeChild(child, in.cases[0].body.get(), task, ordinal));
  }
}

void Worker::SetbackOp(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<Task>& kids, EvalCtx& ctx,
                       uint64_t& ordinal) {
  // One distance for all edges, or an array with one per edge (missing ones 0).
  Value dv = Eval(*in.args[0].value, ctx);
  std::vector<double> d;
  if (dv.arr) {
    for (const Value& item : dv.arr->items) d.push_back(std::isfinite(item.num) ? item.num : 0.0);
  } else {
    d.push_back(Num(*in.args[0].value, ctx));
  }
  if (!Check(ctx)) return;
  std::vector<Vec3> outward = geo::EdgeOutwardNormals(cur.geom);
  if (dv.arr) d.resize(outward.size(), 0.0);
  std::vector<int> owner(outward.size(), -1);
  const ir::SelectorCase* remainder = nullptr;
  for (size_t e = 0; e < outward.size(); ++e) {
    for (size_t c = 0; c < in.cases.size(); ++c) {
      ir::Selector sel = in.cases[c].selector;
      if (sel == ir::Selector::Remainder) continue;
      Vec3 n = in.cases[c].world ? cur.scope.DirToWorld(outward[e]) : outward[e];
      // For a setback, `side` means the left and right edges.
      bool m = sel == ir::Selector::Side ? Matches(ir::Selector::Left, 0, 0, n, {}) ||
                                               Matches(ir::Selector::Right, 0, 0, n, {})
                                         : Matches(sel, 0, 0, n, {});
      if (m) {
        owner[e] = static_cast<int>(c);
        break;
      }
    }
  }
  for (const ir::SelectorCase& c : in.cases) {
    if (c.selector == ir::Selector::Remainder) remainder = &c;
  }
  std::vector<bool> selected(outward.size());
  for (size_t e = 0; e < outward.size(); ++e) selected[e] = owner[e] >= 0;
  std::vector<geo::SetbackPiece> pieces;
  std::string error;
  if (!geo::Setback(cur.geom, d, selected, pieces, error)) {
    s_.Fail(DiagKind::RuntimeTypeError, in.span, "setback: " + error);
    return;
  }
  int index = 0;
  for (const geo::SetbackPiece& piece : pieces) {
    const ir::SelectorCase* target = piece.edge < 0 ? remainder : &in.cases[owner[piece.edge]];
    if (target == nullptr) continue;
    ShapeState child = Successor(cur);
    child.scope = cur.scope;
    child.geom.AddFace(piece.polygon.data(), static_cast<uint32_t>(piece.polygon.size()));
    if (piece.edge >= 0) {
      // A strip's scope runs along its edge, the face normal as y.
      const geo::Face& f0 = cur.geom.faces[0];
      const Vec3* pts = cur.geom.FaceVerts(f0);
      Vec3 ex = geo::Normalized(pts[(piece.edge + 1) % f0.count] - pts[piece.edge]);
      Vec3 ny = geo::PolygonNormal(pts, f0.count);
      Vec3 ez = geo::Cross(ex, ny);
      Geometry local;
      std::vector<Vec3> q;
      for (const Vec3& v : piece.polygon) q.push_back({geo::Dot(v, ex), geo::Dot(v, ny), geo::Dot(v, ez)});
      local.AddFace(q.data(), static_cast<uint32_t>(q.size()));
      child.scope.axis[0] = cur.scope.DirToWorld(ex);
      child.scope.axis[1] = cur.scope.DirToWorld(ny);
      child.scope.axis[2] = cur.scope.DirToWorld(ez);
      child.geom = std::move(local);
    }
    geo::FitScope(child.scope, child.geom);
    child.split_index = index++;
    child.split_total = static_cast<int32_t>(pieces.size());
    kids.push_back(MakeChild(child, target->body.get(), task, ordinal));
  }
}

bool Worker::Insert(const ir::Instr& in, ShapeState& cur, EvalCtx& ctx) {
  Value v = Eval(*in.args[0].value, ctx);
  if (!Check(ctx)) return false;
  auto missing = [&](const std::string& why) {
    if (!s_.options.missing_assets_warn) {
      s_.Fail(DiagKind::AssetError, in.span, fmt::format("cannot insert `{}`: {}", v.text(), why));
      return false;
    }
    s_.Warn(DiagKind::MissingAsset, in.span,
            fmt::format("cannot insert `{}`: {}; the shape gets no geometry (--missing-assets warn)", v.text(), why));
    cur.geom = geo::Geometry();
    return true;
  };
  std::shared_ptr<const Asset> asset;
  std::string error;
  if (v.text() == "builtin:cube" || v.text() == "builtin:cube:notex") {
    // CityEngine's built-in unit cube.
    static const auto cube = std::make_shared<const Asset>(Asset{geo::Box({1, 1, 1}), {1, 1, 1}, nullptr});
    asset = cube;
  } else {
    Project::Resolved where = ResolveAsset(p_, in.span.file, v.text());
    if (!where.ok()) return missing(where.error);
    asset = s_.assets.Get(where.path, error);
    if (!asset) return missing(error);
  }
  // i(asset, upAxis, mode): KeywordsOf(Insert) in the checker lists yUp, zUp,
  // alignSizeAndPosition, keepSizeAndPosition, keepSizeAlignPosition in that order.
  bool z_up = in.args.size() > 1 && in.args[1].keyword == 1;
  int mode = in.args.size() > 2 ? in.args[2].keyword : 2;
  geo::Geometry geom = asset->geometry;
  cur.geom_materials = asset->materials;
  Vec3 size = asset->size;
  if (z_up) {
    // The asset's z is up: turn it so that it is y, minimum back at the origin.
    for (Vec3& p : geom.verts) p = {p.x, p.z, size.y - p.y};
    size = {size.x, size.z, size.y};
  }
  if (mode != 2) {
    // Kept at its own size: keepSizeAlignPosition centres it in the scope's x
    // and z; keepSizeAndPosition leaves its minimum at the scope origin (assets
    // are read with their minimum at the origin).
    if (mode == 4) {
      cur.scope.origin += cur.scope.axis[0] * ((cur.scope.size.x - size.x) / 2) +
                          cur.scope.axis[2] * ((cur.scope.size.z - size.z) / 2);
    }
    cur.scope.size = size;
    cur.geom = std::move(geom);
    return true;
  }
  // Scale each axis to the scope; an axis where the scope is flat keeps the
  // asset's proportions (the mean scale of the other axes).
  Vec3 f;
  double sum = 0;
  int nonzero = 0;
  for (int k = 0; k < 3; ++k) {
    if (cur.scope.size[k] > 1e-12 && size[k] > 1e-12) {
      f[k] = cur.scope.size[k] / size[k];
      sum += f[k];
      ++nonzero;
    }
  }
  double mean = nonzero > 0 ? sum / nonzero : 1.0;
  for (int k = 0; k < 3; ++k) {
    if (!(cur.scope.size[k] > 1e-12 && size[k] > 1e-12)) {
      f[k] = mean;
      cur.scope.size[k] = size[k] * mean;
    }
  }
  cur.geom = std::move(geom);
  geo::ScaleAxes(cur.geom, f);
  return true;
}

// The texturing operations, on uv set 0 (the checker warns of others).
bool Worker::Texturing(const ir::Instr& in, ShapeState& cur, EvalCtx& ctx) {
  auto arg = [&](size_t i) { return i < in.args.size() && in.args[i].value ? Num(*in.args[i].value, ctx) : 0.0; };
  if (in.op == ir::OpKind::Texture) {
    Value v = Eval(*in.args[0].value, ctx);
    if (!Check(ctx)) return false;
    if (v.text().empty()) {
      cur.texture = nullptr;
      return true;
    }
    Project::Resolved where = ResolveAsset(p_, in.span.file, v.text());
    if (!where.ok()) {
      s_.Warn(DiagKind::MissingAsset, in.span,
              fmt::format("texture `{}` is not used: {}; the shape keeps its colour", v.text(), where.error));
      cur.texture = nullptr;
      return true;
    }
    cur.texture = std::make_shared<const std::string>(where.path);
    return true;
  }
  const double set = arg(0);
  if (!Check(ctx)) return false;
  if (std::lround(set) != 0) return true;
  switch (in.op) {
    case ir::OpKind::SetupProjection: {
      const int axes = in.args[1].keyword;
      double size[2] = {arg(2), arg(3)};
      const double off_u = arg(4), off_v = arg(5);
      if (!Check(ctx)) return false;
      for (int k = 0; k < 2; ++k) {
        const ir::Arg& a = in.args[static_cast<size_t>(2 + k)];
        const double span = cur.scope.size[geo::ProjectionAxis(axes, k)];
        if (a.relative) size[k] *= span;
        // ~w: the nearest whole number of tiles across the scope.
        if (a.floating && std::fabs(size[k]) > 1e-12 && span > 1e-12) {
          size[k] = std::copysign(span / std::max(1.0, std::round(span / std::fabs(size[k]))), size[k]);
        }
      }
      geo::UvProjection proj;
      if (!geo::SetupProjection(cur.scope, axes, size[0], size[1], off_u, off_v, proj)) {
        s_.Fail(DiagKind::RuntimeTypeError, in.span,
                fmt::format("`setupProjection`: a texture tile of {} x {} is not a size", size[0], size[1]));
        return false;
      }
      cur.projection = std::make_shared<const geo::UvProjection>(proj);
      return true;
    }
    case ir::OpKind::ProjectUV:
      // Without a projection, every coordinate is (0, 0), as in CityEngine.
      geo::ProjectUV(cur.geom, cur.scope, cur.projection ? *cur.projection : geo::UvProjection{});
      return true;
    case ir::OpKind::ScaleUV:
      geo::ScaleUV(cur.geom, arg(1), arg(2));
      return Check(ctx);
    case ir::OpKind::TranslateUV:
      geo::TranslateUV(cur.geom, arg(1), arg(2));
      return Check(ctx);
    case ir::OpKind::RotateUV:
      geo::RotateUV(cur.geom, arg(1));
      return Check(ctx);
    case ir::OpKind::DeleteUV:
      cur.geom.uvs.clear();
      return true;
    default:
      return true;
  }
}

bool Worker::ApplyOperation(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<ShapeState>& pushed,
                            std::vector<Task>& kids, EvalCtx& ctx, uint64_t& ordinal) {
  auto arg = [&](size_t i) { return i < in.args.size() && in.args[i].value ? Num(*in.args[i].value, ctx) : 0.0; };
  auto fail_geometry = [&](const std::string& what) {
    s_.Fail(DiagKind::RuntimeTypeError, in.span, fmt::format("`{}`: {}", ir::InfoOf(in.op).name, what));
    return false;
  };
  switch (in.op) {
    case ir::OpKind::Extrude: {
      // extrude([direction,] h): KeywordsOf(Extrude) in the checker orders
      // the directions so that odd ones are world up and 4.. level the top.
      bool directed = in.args.size() == 2;
      int keyword = directed ? in.args[0].keyword : 0;
      double h = arg(directed ? 1 : 0);
      if (!Check(ctx)) return false;
      Vec3 up = cur.scope.DirToLocal({0, 1, 0});
      cur.geom = geo::Extrude(cur.geom, h, keyword % 2 == 1 ? &up : nullptr, keyword >= 4);
      geo::FitScope(cur.scope, cur.geom);
      return true;
    }
    case ir::OpKind::Comp: {
      std::vector<int> index;
      for (const ir::SelectorCase& c : in.cases) {
        double i = c.index_expr ? Num(*c.index_expr, ctx) : c.index;
        index.push_back(std::isfinite(i) && std::fabs(i) < 1e9 ? static_cast<int>(std::lround(i)) : -1);
      }
      if (!Check(ctx)) return false;
      Comp(in, cur, task, kids, ordinal, index);
      return true;
    }
    case ir::OpKind::Split:
      Split(in, cur, task, kids, ctx, ordinal);
      return !s_.stop;
    case ir::OpKind::Repeat:
      Repeat(in, cur, task, kids, ctx, ordinal);
      return !s_.stop;
    case ir::OpKind::Scatter:
      Scatter(in, cur, task, kids, ctx, ordinal);
      return !s_.stop;
    case ir::OpKind::Setback:
      SetbackOp(in, cur, task, kids, ctx, ordinal);
      return !s_.stop;
    case ir::OpKind::Translate: {
      Vec3 d;
      for (int k = 0; k < 3; ++k) d[k] = arg(k) * (in.args[k].relative ? cur.scope.size[k] : 1.0);
      if (!Check(ctx)) return false;
      cur.scope.origin += cur.scope.DirToWorld(d);
      return true;
    }
    case ir::OpKind::Rotate:
    case ir::OpKind::RotateScope: {
      // r(scopeCenter, x, y, z) turns about the scope's centre instead of its origin.
      size_t first = in.args.size() == 4 ? 1 : 0;
      bool about_center = first == 1 && in.args[0].keyword == 1;
      Vec3 angles{arg(first), arg(first + 1), arg(first + 2)};
      if (!Check(ctx)) return false;
      Scope before = cur.scope;
      for (int a = 0; a < 3; ++a) {
        if (angles[a] == 0) continue;
        Vec3 about = cur.scope.axis[a];
        for (Vec3& ax : cur.scope.axis) ax = geo::RotateAbout(ax, about, angles[a] * kDegToRad);
      }
      if (about_center) {
        Vec3 center = before.ToWorld(before.size * 0.5);
        cur.scope.origin = center - cur.scope.DirToWorld(cur.scope.size * 0.5);
      }
      if (in.op == ir::OpKind::RotateScope) {
        // The geometry stays where it was in the world.
        for (Vec3& v : cur.geom.verts) v = cur.scope.ToLocal(before.ToWorld(v));
        geo::FitScope(cur.scope, cur.geom);
      }
      return true;
    }
    case ir::OpKind::Scale: {
      Vec3 size;
      for (int k = 0; k < 3; ++k) size[k] = arg(k) * (in.args[k].relative ? cur.scope.size[k] : 1.0);
      if (!Check(ctx)) return false;
      Vec3 f;
      for (int k = 0; k < 3; ++k) f[k] = cur.scope.size[k] > 1e-12 ? size[k] / cur.scope.size[k] : 1.0;
      geo::ScaleAxes(cur.geom, f);
      cur.scope.size = size;
      return true;
    }
    case ir::OpKind::Center: {
      const Scope& ref = pushed.empty() ? entry_scope_ : pushed.back().scope;
      Vec3 d = ref.ToWorld(ref.size * 0.5) - cur.scope.ToWorld(cur.scope.size * 0.5);
      Vec3 local = cur.scope.DirToLocal(d);
      static const int kMasks[] = {1, 2, 4, 3, 5, 6, 7};
      int mask = kMasks[std::clamp(in.args[0].keyword, 0, 6)];
      for (int k = 0; k < 3; ++k) {
        if (mask & (1 << k)) cur.scope.origin += cur.scope.axis[k] * local[k];
      }
      return true;
    }
    case ir::OpKind::Insert:
      return Insert(in, cur, ctx);
    case ir::OpKind::Mirror: {
      bool flip[3];
      for (int k = 0; k < 3; ++k) flip[k] = arg(static_cast<size_t>(k)) != 0;
      if (!Check(ctx)) return false;
      geo::MirrorAxes(cur.geom, cur.scope.size, flip);
      return true;
    }
    case ir::OpKind::PrimitiveCube:
    case ir::OpKind::PrimitiveQuad:
      // primitiveCube(w, h, d) and primitiveQuad(w, l) also set the scope's size.
      for (size_t k = 0; k < in.args.size(); ++k) {
        double v = arg(k);
        if (!Check(ctx)) return false;
        cur.scope.size[in.op == ir::OpKind::PrimitiveQuad && k == 1 ? 1 : static_cast<int>(k)] = v;
      }
      cur.geom = in.op == ir::OpKind::PrimitiveCube ? geo::Box(cur.scope.size) : geo::Rectangle(cur.scope.size);
      return true;
    case ir::OpKind::Color: {
      if (in.args.size() == 1) {
        Value v = Eval(*in.args[0].value, ctx);
        if (!Check(ctx)) return false;
        float rgb[3];
        if (!ir::ParseColor(v.text(), rgb)) {
          s_.Fail(DiagKind::BadColor, in.span, fmt::format("`{}` is not a colour; write `\"#rrggbb\"`", v.text()));
          return false;
        }
        cur.color = {rgb[0], rgb[1], rgb[2]};
      } else {
        for (int k = 0; k < 3; ++k) cur.color[k] = static_cast<float>(std::clamp(arg(k), 0.0, 1.0));
        if (!Check(ctx)) return false;
      }
      cur.color_set = true;
      return true;
    }
    case ir::OpKind::Material: {
      Value v = Eval(*in.args[0].value, ctx);
      if (!Check(ctx)) return false;
      cur.material = v.text().empty() ? nullptr : std::make_shared<const std::string>(v.text());
      return true;
    }
    case ir::OpKind::Offset: {
      double d = arg(0);
      if (!Check(ctx)) return false;
      static const geo::OffsetKeep kKeep[] = {geo::OffsetKeep::All, geo::OffsetKeep::Inside, geo::OffsetKeep::Border};
      geo::OffsetKeep keep = in.args.size() > 1 ? kKeep[std::clamp(in.args[1].keyword, 0, 2)] : geo::OffsetKeep::All;
      Geometry out;
      std::string error;
      if (!geo::Offset(cur.geom, d, keep, out, error)) return fail_geometry(error);
      cur.geom = std::move(out);
      geo::FitScope(cur.scope, cur.geom);
      return true;
    }
    case ir::OpKind::RoofGable:
    case ir::OpKind::RoofHip:
    case ir::OpKind::RoofPyramid:
    case ir::OpKind::RoofShed: {
      double angle = arg(0);
      int edge = static_cast<int>(arg(1));
      // roofGable(angle, overhangX, overhangY, even, index), overhangY
      // defaulting to overhangX; roofHip(angle, overhang).
      bool gable = in.op == ir::OpKind::RoofGable;
      double over_x = gable || in.op == ir::OpKind::RoofHip ? arg(1) : 0.0;
      double over_y = gable && in.args.size() > 2 ? arg(2) : over_x;
      int ridge = gable && in.args.size() > 4 ? static_cast<int>(arg(4)) : -1;
      if (!Check(ctx)) return false;
      if (!(angle > 0 && angle < 90)) return fail_geometry(fmt::format("roof angle {} is not between 0 and 90 degrees", angle));
      if (over_x < 0 || over_y < 0) return fail_geometry(fmt::format("a roof overhang of {} is negative", std::min(over_x, over_y)));
      Geometry out;
      std::string error;
      bool ok = gable ? geo::RoofGable(cur.geom, angle, out, error, ridge < 0 ? -1 : ridge, over_x, over_y)
                : in.op == ir::OpKind::RoofHip   ? geo::RoofHip(cur.geom, angle, out, error, over_x)
                : in.op == ir::OpKind::RoofPyramid ? geo::RoofPyramid(cur.geom, angle, out, error)
                                                 : geo::RoofShed(cur.geom, angle, edge, out, error);
      if (!ok) return fail_geometry(error);
      Vec3 up = cur.geom.faces.empty() ? Vec3{0, 1, 0}
                                       : geo::PolygonNormal(cur.geom.FaceVerts(cur.geom.faces[0]), cur.geom.faces[0].count);
      cur.geom = std::move(out);
      UpAlignScope(cur, up);
      return true;
    }
    case ir::OpKind::AlignScopeToAxes: {
      Scope world;
      world.origin = cur.scope.origin;
      if (!in.args.empty() && in.args[0].keyword == 1) {
        // Only y: keep the heading of x in the horizontal plane.
        Vec3 x = cur.scope.axis[0];
        x.y = 0;
        if (geo::Length(x) < 1e-9) x = {1, 0, 0};
        world.axis[0] = geo::Normalized(x);
        world.axis[1] = {0, 1, 0};
        world.axis[2] = geo::Cross(world.axis[0], world.axis[1]);
      }
      for (Vec3& v : cur.geom.verts) v = world.ToLocal(cur.scope.ToWorld(v));
      world.size = cur.scope.size;
      cur.scope = world;
      geo::FitScope(cur.scope, cur.geom);
      return true;
    }
    case ir::OpKind::Set: {
      Value v = Eval(*in.args[1].value, ctx);
      if (!Check(ctx)) return false;
      auto attrs = cur.set_attrs ? std::make_shared<std::vector<std::pair<uint32_t, Value>>>(*cur.set_attrs)
                                 : std::make_shared<std::vector<std::pair<uint32_t, Value>>>();
      auto index = static_cast<uint32_t>(in.args[0].keyword);
      auto it = std::find_if(attrs->begin(), attrs->end(), [&](const auto& kv) { return kv.first == index; });
      if (it != attrs->end()) {
        it->second = std::move(v);
      } else {
        attrs->emplace_back(index, std::move(v));
      }
      cur.set_attrs = std::move(attrs);
      return true;
    }
    case ir::OpKind::PrimitiveCylinder:
    case ir::OpKind::PrimitiveCone:
    case ir::OpKind::PrimitiveSphere:
    case ir::OpKind::PrimitiveDisk: {
      // The first argument (or two, for a sphere) counts sides; the rest set
      // the scope's size (radius: x and z, height: y).
      bool sphere = in.op == ir::OpKind::PrimitiveSphere;
      bool disk = in.op == ir::OpKind::PrimitiveDisk;
      double n = in.args.empty() ? 16 : arg(0);
      double m = sphere && in.args.size() > 1 ? arg(1) : 16;
      size_t sizes = sphere ? 2 : 1;
      double radius = in.args.size() > sizes ? arg(sizes) : -1;
      double height = !sphere && !disk && in.args.size() > 2 ? arg(2) : -1;
      if (!Check(ctx)) return false;
      if (!(n >= 3 && n <= 4096) || !(m >= 3 && m <= 4096)) {
        return fail_geometry(fmt::format("needs 3 to 4096 sides, not {}", n < 3 || n > 4096 ? n : m));
      }
      if (radius >= 0) {
        cur.scope.size.x = 2 * radius;
        (disk ? cur.scope.size.y : cur.scope.size.z) = 2 * radius;
        if (sphere) cur.scope.size.y = 2 * radius;
      }
      if (height >= 0) cur.scope.size.y = height;
      int sides = static_cast<int>(std::lround(n));
      cur.geom = in.op == ir::OpKind::PrimitiveCylinder ? geo::Cylinder(cur.scope.size, sides)
                 : in.op == ir::OpKind::PrimitiveCone   ? geo::Cone(cur.scope.size, sides)
                 : sphere ? geo::Sphere(cur.scope.size, sides, static_cast<int>(std::lround(m)))
                          : geo::Disk(cur.scope.size, sides);
      return true;
    }
    case ir::OpKind::Taper: {
      double h = arg(0);
      if (!Check(ctx)) return false;
      cur.geom = geo::Taper(cur.geom, h);
      geo::FitScope(cur.scope, cur.geom);
      return true;
    }
    case ir::OpKind::Convexify:
      cur.geom = geo::Convexify(cur.geom);
      return true;
    case ir::OpKind::ReverseNormals:
      geo::ReverseNormals(cur.geom);
      return true;
    case ir::OpKind::SetupProjection:
    case ir::OpKind::ProjectUV:
    case ir::OpKind::Texture:
    case ir::OpKind::ScaleUV:
    case ir::OpKind::TranslateUV:
    case ir::OpKind::RotateUV:
    case ir::OpKind::DeleteUV:
      return Texturing(in, cur, ctx);
    case ir::OpKind::ResetMaterial: {
      ShapeState fresh;
      cur.color = fresh.color;
      cur.color_set = false;
      cur.material = nullptr;
      cur.texture = nullptr;
      return true;
    }
    case ir::OpKind::DeleteHoles:
      return true;
    case ir::OpKind::MirrorScope: {
      bool flip[3];
      for (int k = 0; k < 3; ++k) {
        Value v = Eval(*in.args[k].value, ctx);
        flip[k] = v.truthy();
      }
      if (!Check(ctx)) return false;
      geo::MirrorScope(cur.scope, cur.geom, flip);
      return true;
    }
    case ir::OpKind::TranslateCga:
    case ir::OpKind::RotateCga: {
      // KeywordsOf in the checker: rel, abs, scope, world, object, pivot.
      bool absolute = in.args[0].keyword == 1, world = in.args[1].keyword == 3;
      Vec3 v{arg(2), arg(3), arg(4)};
      if (!Check(ctx)) return false;
      if (in.op == ir::OpKind::TranslateCga) {
        geo::TranslateScope(cur.scope, absolute, world, v);
      } else {
        geo::RotateShape(cur.scope, absolute, world, v);
      }
      return true;
    }
    case ir::OpKind::AlignScopeToGeometry: {
      int face = in.args.size() > 1 ? static_cast<int>(std::lround(arg(1))) : -1;
      int edge = in.args.size() > 2 ? static_cast<int>(std::lround(arg(2))) : -1;
      if (!Check(ctx)) return false;
      std::string error;
      if (!geo::AlignScopeToGeometry(cur.scope, cur.geom, in.args[0].keyword == 1, face, edge, error)) {
        return fail_geometry(error);
      }
      return true;
    }
    case ir::OpKind::Print: {
      Value v = Eval(*in.args[0].value, ctx);
      if (!Check(ctx)) return false;
      out_.log.push_back(v.ToString());
      return true;
    }
  }
  return true;
}

uint32_t Worker::GroupOf(uint32_t symbol, const ShapeState& shape, uint16_t face_material, bool has_uvs,
                         bool* textured) {
  // CGA: material attributes set on the shape (color(), texture()) override
  // the geometry's own material; unset, an inserted asset's shows.
  const MeshMaterial* asset = nullptr;
  if (face_material > 0 && !shape.color_set && !shape.texture && shape.geom_materials &&
      face_material <= shape.geom_materials->size()) {
    asset = &(*shape.geom_materials)[face_material - 1];
  }
  const std::string* texture = asset == nullptr && has_uvs ? shape.texture.get() : nullptr;
  *textured = has_uvs && (asset != nullptr ? asset->textured() : texture != nullptr);
  const std::string* mat = shape.material.get();
  if (symbol == last_symbol_ && asset == last_own_ &&
      (asset != nullptr ||
       (shape.color == last_color_ && texture == last_texture_ &&
        (mat == last_material_ || (mat && last_material_ && *mat == *last_material_))))) {
    return last_group_;
  }
  MeshMaterial m;
  if (asset != nullptr) {
    m = *asset;
  } else {
    m.color = shape.color;
    if (mat) m.name = *mat;
    if (texture != nullptr) m.texture = *texture;
  }
  uint32_t mi = 0;
  while (mi < out_.materials.size() && !(out_.materials[mi] == m)) ++mi;
  if (mi == out_.materials.size()) out_.materials.push_back(std::move(m));
  uint32_t gi = 0;
  while (gi < out_.groups.size() && !(out_.groups[gi].first == symbol && out_.groups[gi].second == mi)) ++gi;
  if (gi == out_.groups.size()) out_.groups.push_back({symbol, mi});
  last_symbol_ = symbol;
  last_color_ = shape.color;
  last_material_ = mat;
  last_texture_ = texture;
  last_own_ = asset;
  last_group_ = gi;
  return gi;
}

void Worker::Emit(const ShapeState& shape, uint32_t symbol, Span span) {
  if (shape.geom.empty()) {
    ++out_.symbol_instances[symbol];
    return;
  }
  const Scope& sc = shape.scope;
  uint64_t tris = 0;
  arena_.instances.push_back(static_cast<uint32_t>((arena_.positions.size() - out_.begin.positions) / 3));
  arena_.instance_lots.push_back(shape.lot);
  for (const geo::Face& f : shape.geom.faces) {
    const Vec3* p = shape.geom.FaceVerts(f);
    Vec3 n = geo::PolygonNormal(p, f.count);
    if (geo::Length(n) < 0.5) continue;
    Vec3 wn = sc.DirToWorld(n);
    const float* uv = shape.geom.FaceUvs(f);
    bool textured = false;
    const uint32_t group = GroupOf(symbol, shape, f.material, uv != nullptr, &textured);
    // Vertex numbers are local to the chunk; Collect rebases them.
    uint32_t base = static_cast<uint32_t>((arena_.positions.size() - out_.begin.positions) / 3);
    if (textured) {
      for (uint32_t i = 0; i < f.count; ++i) {
        arena_.uv_vertex.push_back(base + i);
        arena_.uv_value.append(uv[2 * i], uv[2 * i + 1]);
      }
    }
    for (uint32_t i = 0; i < f.count; ++i) {
      Vec3 w = sc.ToWorld(p[i]);
      arena_.positions.append(static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z));
      arena_.normals.append(static_cast<float>(wn.x), static_cast<float>(wn.y), static_cast<float>(wn.z));
    }
    if (geo::IsConvex(p, f.count, n)) {
      for (uint32_t i = 1; i + 1 < f.count; ++i) {
        arena_.indices.append(base, base + i, base + i + 1);
        arena_.tri_group.push_back(group);
      }
      tris += f.count - 2;
    } else {
      // Concave faces: a constrained triangulation in the face's plane.
      Vec3 u = geo::Normalized(p[1] - p[0]);
      Vec3 v = geo::Cross(n, u);
      flat_scratch_.clear();
      for (uint32_t i = 0; i < f.count; ++i) flat_scratch_.push_back({geo::Dot(p[i], u), geo::Dot(p[i], v)});
      tri_scratch_.clear();
      if (!geo::TriangulatePolygon(flat_scratch_, tri_scratch_)) {
        for (uint32_t i = 1; i + 1 < f.count; ++i) tri_scratch_.insert(tri_scratch_.end(), {0, i, i + 1});
      }
      for (size_t t = 0; t + 2 < tri_scratch_.size(); t += 3) {
        // Keep the face's winding so that the normal points outwards.
        Vec3 a = p[tri_scratch_[t]], b = p[tri_scratch_[t + 1]], c = p[tri_scratch_[t + 2]];
        bool flip = geo::Dot(geo::Cross(b - a, c - a), n) < 0;
        arena_.indices.append(base + tri_scratch_[t], base + tri_scratch_[flip ? t + 2 : t + 1],
                              base + tri_scratch_[flip ? t + 1 : t + 2]);
        arena_.tri_group.push_back(group);
      }
      tris += tri_scratch_.size() / 3;
    }
  }
  ++out_.symbol_instances[symbol];
  if ((s_.triangles += tris) > s_.options.limits.max_triangles) {
    s_.Fail(DiagKind::LimitReached, span,
            fmt::format("derivation made more than {} triangles (raise it with `--max-triangles`)",
                        s_.options.limits.max_triangles));
  }
}

// Runs a stack of tasks depth first. When the stack has grown and this piece
// has done some work, the remaining tasks are handed to child chunks that run
// in parallel; their output follows this chunk's, in the order a single thread
// would have produced it.
void RunChunk(Shared& shared, std::vector<Task> stack, Chunk* chunk, int thread) {
  constexpr size_t kSplitStack = 16;
  constexpr uint64_t kMinWork = 2048;
  constexpr size_t kMaxChildren = 8;
  chunk->arena = thread;
  Worker worker(shared, *chunk, shared.arenas[static_cast<size_t>(thread)]);
  while (!stack.empty() && !shared.stop) {
    if (stack.size() >= kSplitStack && worker.processed() >= kMinWork) {
      size_t n = std::min(kMaxChildren, stack.size());
      size_t per = (stack.size() + n - 1) / n;
      // Slices from the top of the stack (popped first) to the bottom.
      std::vector<std::vector<Task>> slices;
      size_t end = stack.size();
      while (end > 0) {
        size_t begin = end > per ? end - per : 0;
        std::vector<Task> slice;
        slice.reserve(end - begin);
        for (size_t i = begin; i < end; ++i) slice.push_back(std::move(stack[i]));
        slices.push_back(std::move(slice));
        end = begin;
      }
      for (auto& slice : slices) {
        chunk->children.push_back(std::make_unique<Chunk>());
        Chunk* child = chunk->children.back().get();
        // std::function needs a copyable item, so the slice travels in a shared_ptr.
        auto tasks = std::make_shared<std::vector<Task>>(std::move(slice));
        shared.pool->Run([&shared, tasks, child](int t) { RunChunk(shared, std::move(*tasks), child, t); });
      }
      return;
    }
    Task task = std::move(stack.back());
    stack.pop_back();
    worker.Run(task, stack);
  }
}

// Flattens the chunk tree in order into one mesh.
void Collect(Chunk& root, Shared& shared, Mesh& mesh, std::vector<std::string>& log,
             std::vector<PatternTally>& patterns) {
  std::map<const void*, PatternTally> tallies;
  const ir::Program& program = shared.program;
  std::vector<Chunk*> order;
  std::vector<Chunk*> work = {&root};
  while (!work.empty()) {
    Chunk* c = work.back();
    work.pop_back();
    order.push_back(c);
    for (auto it = c->children.rbegin(); it != c->children.rend(); ++it) work.push_back(it->get());
  }
  size_t verts = 0, indices = 0;
  for (Chunk* c : order) {
    verts += c->end.positions - c->begin.positions;
    indices += c->end.indices - c->begin.indices;
  }
  mesh.positions.reserve(verts);
  mesh.normals.reserve(verts);
  mesh.indices.reserve(indices);
  mesh.triangle_group.reserve(indices / 3);
  mesh.symbol_instances.assign(program.symbols.size(), 0);
  for (Chunk* c : order) {
    uint32_t base = static_cast<uint32_t>(mesh.positions.size() / 3);
    // Map local materials and groups to global ones by first appearance.
    std::vector<uint32_t> mat_map(c->materials.size()), group_map(c->groups.size());
    for (size_t i = 0; i < c->materials.size(); ++i) {
      auto it = std::find(mesh.materials.begin(), mesh.materials.end(), c->materials[i]);
      mat_map[i] = static_cast<uint32_t>(it - mesh.materials.begin());
      if (it == mesh.materials.end()) mesh.materials.push_back(c->materials[i]);
    }
    for (size_t i = 0; i < c->groups.size(); ++i) {
      MeshGroup g{c->groups[i].first, mat_map[c->groups[i].second]};
      size_t k = 0;
      while (k < mesh.groups.size() && !(mesh.groups[k].symbol == g.symbol && mesh.groups[k].material == g.material)) ++k;
      if (k == mesh.groups.size()) mesh.groups.push_back(g);
      group_map[i] = static_cast<uint32_t>(k);
    }
    if (c->arena >= 0) {
      Arena& a = shared.arenas[static_cast<size_t>(c->arena)];
      a.positions.CopyRange(c->begin.positions, c->end.positions, mesh.positions);
      a.normals.CopyRange(c->begin.positions, c->end.positions, mesh.normals);
      a.indices.CopyRange(c->begin.indices, c->end.indices, mesh.indices, [base](uint32_t i) { return i + base; });
      a.tri_group.CopyRange(c->begin.tri_group, c->end.tri_group, mesh.triangle_group,
                            [&group_map](uint32_t g) { return group_map[g]; });
      a.instances.CopyRange(c->begin.instances, c->end.instances, mesh.instance_starts,
                            [base](uint32_t v) { return v + base; });
      a.instance_lots.CopyRange(c->begin.instances, c->end.instances, mesh.instance_lots);
      if (c->end.uvs > c->begin.uvs) {
        // Texture coordinates are kept for every vertex once any has them.
        mesh.uvs.resize(2 * static_cast<size_t>(mesh.positions.size() / 3), 0.0f);
        for (size_t k = c->begin.uvs; k < c->end.uvs; ++k) {
          size_t v = base + static_cast<size_t>(a.uv_vertex.at(k));
          mesh.uvs[2 * v] = a.uv_value.at(2 * k);
          mesh.uvs[2 * v + 1] = a.uv_value.at(2 * k + 1);
        }
      }
    }
    for (size_t i = 0; i < c->symbol_instances.size(); ++i) mesh.symbol_instances[i] += c->symbol_instances[i];
    log.insert(log.end(), c->log.begin(), c->log.end());
    for (const auto& [key, t] : c->patterns) {
      PatternTally& sum = tallies[key];
      sum.span = t.span;
      sum.applications += t.applications;
      sum.copies += t.copies;
    }
  }
  if (!mesh.uvs.empty()) mesh.uvs.resize(2 * static_cast<size_t>(mesh.positions.size() / 3), 0.0f);
  for (const auto& [key, t] : tallies) patterns.push_back(t);
  std::sort(patterns.begin(), patterns.end(), [](const PatternTally& a, const PatternTally& b) {
    if (a.span.file != b.span.file) return a.span.file < b.span.file;
    return a.span.begin < b.span.begin;
  });
  shared.arenas.clear();
  for (const ir::Symbol& s : program.symbols) {
    MeshSymbol ms;
    ms.name = s.name;
    ms.rule = s.rule;
    ms.line = s.line;
    mesh.symbols.push_back(std::move(ms));
  }
}

// The initial shape: a lot's scope has x along its first edge and y up; a box
// start shape is axis aligned.
bool MakeStart(const StartShape& start, uint32_t lot, ShapeState& shape, std::string& error) {
  shape.lot = lot;
  if (!start.footprint.empty()) {
    std::vector<Vec3> pts = start.footprint;
    for (const Vec3& p : pts) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        error = "the footprint has a coordinate that is not a finite number";
        return false;
      }
    }
    if (pts.size() < 3) {
      error = fmt::format("a footprint needs at least 3 points, not {}", pts.size());
      return false;
    }
    Vec3 n = geo::PolygonNormal(pts.data(), static_cast<uint32_t>(pts.size()));
    if (geo::Length(n) < 0.5) {
      error = "the footprint has no area";
      return false;
    }
    if (n.y < 0) {
      // Wind it counter-clockwise seen from above, keeping the first edge
      // (the street side in CGA) first: v1, v0, vn-1, ..., v2.
      std::reverse(pts.begin(), pts.end());
      std::rotate(pts.begin(), pts.end() - 2, pts.end());
      n = -n;
    }
    Vec3 x;
    for (size_t i = 0; i < pts.size(); ++i) {
      Vec3 e = pts[(i + 1) % pts.size()] - pts[i];
      e = e - n * geo::Dot(e, n);
      if (geo::Length(e) > 1e-12) {
        x = geo::Normalized(e);
        break;
      }
    }
    shape.scope.axis[0] = x;
    shape.scope.axis[1] = n;
    shape.scope.axis[2] = geo::Cross(x, n);
    shape.scope.origin = pts[0];
    std::vector<Vec3> local;
    for (const Vec3& p : pts) local.push_back(shape.scope.ToLocal(p));
    shape.geom.AddFace(local.data(), static_cast<uint32_t>(local.size()));
    geo::FitScope(shape.scope, shape.geom);
    return true;
  }
  const Vec3& b = start.box;
  if (!(std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z)) || b.x < 0 || b.y < 0 || b.z < 0) {
    error = "the start scope must have finite, non-negative sizes";
    return false;
  }
  shape.scope.size = b;
  if (b.y == 0) {
    Vec3 q[4] = {{0, 0, 0}, {0, 0, b.z}, {b.x, 0, b.z}, {b.x, 0, 0}};
    shape.geom.AddFace(q, 4);
  } else if (b.z == 0) {
    shape.geom = geo::Rectangle(b);
  } else {
    shape.geom = geo::Box(b);
  }
  return true;
}

}  // namespace

bool DeriveResult::ok() const {
  return std::none_of(diagnostics.begin(), diagnostics.end(),
                      [](const Diagnostic& d) { return d.severity == Severity::Error; });
}

bool ParseAttrValue(const ir::Attr& attr, const std::string& text, Value& out, std::string& error) {
  if (ir::IsArray(attr.type)) {
    // `1,2,3` or `[1,2,3]`: the items, each parsed as the array's item type.
    std::string body = text;
    if (body.size() >= 2 && body.front() == '[' && body.back() == ']') body = body.substr(1, body.size() - 2);
    ir::Attr item;
    item.name = attr.name;
    item.type = ir::ElementOf(attr.type);
    std::vector<Value> items;
    size_t start = 0;
    while (!body.empty() && start <= body.size()) {
      size_t comma = body.find(',', start);
      std::string piece = body.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      while (!piece.empty() && piece.front() == ' ') piece.erase(piece.begin());
      while (!piece.empty() && piece.back() == ' ') piece.pop_back();
      if (item.type == ir::Type::String && piece.size() >= 2 && piece.front() == '"' && piece.back() == '"') {
        piece = piece.substr(1, piece.size() - 2);
      }
      Value v;
      if (!ParseAttrValue(item, piece, v, error)) {
        error = fmt::format("`{}` is a {}; item {} (`{}`) is not a {}", attr.name, ir::TypeName(attr.type),
                            items.size() + 1, piece, ir::TypeName(item.type));
        return false;
      }
      items.push_back(std::move(v));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    out = Value::MakeArray(item.type, 1, std::move(items));
    return true;
  }
  switch (attr.type) {
    case ir::Type::Bool:
      if (text == "true" || text == "false") {
        out = Value::Bool(text == "true");
        return true;
      }
      error = fmt::format("`{}` is a bool; give `true` or `false`, not `{}`", attr.name, text);
      return false;
    case ir::Type::String:
      out = Value::String(text);
      return true;
    default: {
      char* end = nullptr;
      double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
        if (attr.type == ir::Type::Any) {
          out = Value::String(text);
          return true;
        }
        error = fmt::format("`{}` is a number; `{}` is not a finite number", attr.name, text);
        return false;
      }
      if ((attr.range_min && v < *attr.range_min) || (attr.range_max && v > *attr.range_max)) {
        error = fmt::format("`{}` = {} is outside its @Range({}, {})", attr.name, text,
                            attr.range_min.value_or(-INFINITY), attr.range_max.value_or(INFINITY));
        return false;
      }
      out = Value::Float(v);
      return true;
    }
  }
}

DeriveResult Derive(const ir::Program& program, const std::vector<StartShape>& starts, const DeriveOptions& options) {
  DeriveResult result;
  Shared shared(program, options);
  std::vector<Task> roots;
  for (uint32_t lot = 0; lot < starts.size(); ++lot) {
    Task t;
    std::string error;
    if (!MakeStart(starts[lot], lot, t.shape, error)) {
      Diagnostic d{DiagKind::RuntimeTypeError, Severity::Error, Span{}, fmt::format("lot {}: {}", lot, error), {}, {}};
      result.diagnostics.push_back(std::move(d));
      return result;
    }
    t.shape.seed = ChildSeed(options.seed, lot);
    t.body = program.rules.empty() ? nullptr : program.rules[program.start_rule].body.get();
    t.rule = program.start_rule;
    // Attribute values of this lot, evaluated in dependency order.
    LotContext lc;
    lc.attrs.assign(program.attrs.size(), Value::Float(0));
    lc.origin = t.shape.scope.origin;
    uint64_t counter = 0;
    EvalCtx ctx;
    ctx.lot = &lc;
    ctx.shape = &t.shape;
    ctx.rand_counter = &counter;
    Chunk scratch;
    Arena scratch_arena;
    Worker w(shared, scratch, scratch_arena);
    for (int a : program.attr_order) {
      const ir::Attr& attr = program.attrs[a];
      auto it = std::find_if(starts[lot].attrs.begin(), starts[lot].attrs.end(),
                             [&](auto& kv) { return kv.first == attr.name; });
      if (it != starts[lot].attrs.end() && !attr.is_const) {
        lc.attrs[a] = it->second;
        continue;
      }
      if (!attr.init) continue;
      // Attrs may read the start shape (`scope.sx`) and earlier attrs.
      EvalCtx c = ctx;
      lc.attrs[a] = w.Eval(*attr.init, c);
      if (!c.error.empty()) {
        Diagnostic d{DiagKind::RuntimeTypeError, Severity::Error, c.error_span, c.error, {}, {}};
        result.diagnostics.push_back(std::move(d));
      }
    }
    if (!result.ok()) return result;
    shared.lots.push_back(std::move(lc));
    roots.push_back(std::move(t));
  }
  if (program.rules.empty()) {
    return result;
  }
  // Assets named by constant paths are read up front, in one reader process.
  shared.assets.Preload(ConstantAssetPaths(program));
  // Lots run in parallel as separate chunks; the first in stack order is lot 0.
  std::reverse(roots.begin(), roots.end());
  Chunk root;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  shared.arenas.resize(static_cast<size_t>(threads));
  {
    WorkPool pool(threads);
    shared.pool = &pool;
    pool.Run([&](int t) { RunChunk(shared, std::move(roots), &root, t); });
    pool.Wait();
    shared.pool = nullptr;
  }
  result.shapes = shared.shapes;
  if (!shared.errors.empty()) {
    std::stable_sort(shared.errors.begin(), shared.errors.end(), [](const Diagnostic& a, const Diagnostic& b) {
      return a.span.begin < b.span.begin;
    });
    result.diagnostics.push_back(shared.errors.front());
    return result;
  }
  Collect(root, shared, result.mesh, result.log, result.patterns);
  std::stable_sort(shared.warnings.begin(), shared.warnings.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::tie(a.span.file, a.span.begin) < std::tie(b.span.file, b.span.begin);
  });
  for (Diagnostic& w : shared.warnings) result.diagnostics.push_back(std::move(w));
  return result;
}

Project::Resolved ResolveAsset(const ir::Program& program, uint32_t file, const std::string& text) {
  std::string dir = program.file_dirs.empty() ? std::string() : program.file_dirs[file < program.file_dirs.size() ? file : 0];
  std::string root = program.project_root.empty() ? dir : program.project_root;
  return Project::At(root, program.allow_outside_project).Resolve(dir, text, Project::Kind::Asset);
}

std::vector<std::string> ConstantAssetPaths(const ir::Program& program) {
  std::vector<std::string> paths;
  for (const ir::Rule& r : program.rules) {
    ir::ForEachInstr(r.body.get(), [&](const ir::Instr& in) {
      if (in.kind != ir::InstrKind::Operation || in.op != ir::OpKind::Insert || in.args.empty() || !in.args[0].value ||
          in.args[0].value->op != ir::ExprOp::Const || in.args[0].value->constant.type != ir::Type::String) {
        return;
      }
      Project::Resolved where = ResolveAsset(program, in.span.file, in.args[0].value->constant.text());
      if (where.ok()) paths.push_back(where.path);
    });
  }
  std::sort(paths.begin(), paths.end());
  paths.erase(std::unique(paths.begin(), paths.end()), paths.end());
  return paths;
}

}  // namespace sg
