// The interpreter's inner state, shared by the derivation driver
// (derive.cpp), the worker that runs one task (worker.cpp) and the shape
// operations (runtime/ops/). Not part of the runtime's interface: only files
// of the interpreter include it.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "compiler/ir/ir.h"
#include "runtime/geometry/geometry.h"
#include "runtime/geometry/polygons.h"
#include "runtime/geometry/uv_ops.h"
#include "runtime/interp/assets.h"
#include "runtime/interp/derive.h"
#include "runtime/interp/work_pool.h"
#include "runtime/jit/jit.h"

namespace sg::interp {

using geo::Geometry;
using geo::Scope;
using geo::Vec3;
using ir::Value;

constexpr double kDegToRad = M_PI / 180.0;

inline uint64_t SplitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

inline uint64_t ChildSeed(uint64_t parent, uint64_t ordinal) { return SplitMix(parent ^ SplitMix(ordinal + 1)); }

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
inline ShapeState Successor(const ShapeState& cur) {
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

// A part of a split: [lo, hi) along the split axis, and the part laid there.
struct SplitSlot {
  double lo, hi;
  const ir::SplitPart* part;
};

// The parts of one split that are still to be made. A split into many parts
// leaves one task for all of them on the stack instead of a task per part;
// Worker::Run makes each part when the derivation reaches it, so a split
// into a million parts holds its slots, not a million shapes.
struct PendingParts {
  ShapeState parent;
  std::vector<SplitSlot> slots;
  int axis = 0;
  bool adjust = true;
  // The splitting task's seed and depth, and the ordinal of part 0 among its
  // successors (each part's seed is what it would have been made at once).
  uint64_t seed = 0;
  uint32_t depth = 0;
  uint64_t first_ordinal = 0;
};

struct Task {
  ShapeState shape;
  const ir::Body* body = nullptr;
  std::shared_ptr<const Frame> frame;
  uint32_t rule = 0;
  // Set: this task stands for parts [next, end) of a split, not for a shape.
  std::shared_ptr<const PendingParts> parts;
  uint32_t next = 0, end = 0;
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
  // The JIT: what native code would take (null with the interpreter alone),
  // the code once compiled (published to the workers through `native`), and
  // under Engine::Auto the interpreter's work on those expressions so far.
  Engine engine;
  std::unique_ptr<jit::Plan> plan;
  std::shared_ptr<const jit::Table> native_code;
  std::atomic<const jit::Table*> native{nullptr};
  std::atomic<uint64_t> native_work{0};
  uint64_t native_threshold = 0;
  std::atomic<bool> native_started{false};
  // Why compiling failed (written by the one worker that compiled).
  std::string native_error;
  std::atomic<uint64_t> deopts{0};

  Shared(const ir::Program& p, const DeriveOptions& o)
      : program(p), options(o), assets(o.limits.mesh()), engine(o.engine) {}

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

// Compiles a plan with the interpreter's hooks (native.cpp).
std::shared_ptr<const jit::Table> CompileNative(const jit::Plan& plan, const ir::Program& program,
                                                std::string& error);

// Runs tasks on one thread, writing the triangles of the terminals it reaches
// into its chunk's range of the thread's arena. The shape operations
// (runtime/ops/) call back into it to evaluate their arguments and to add
// successors.
class Worker {
 public:
  Worker(Shared& shared, Chunk& out, Arena& arena) : s_(shared), p_(shared.program), out_(out), arena_(arena) {
    out_.symbol_instances.assign(p_.symbols.size(), 0);
    out_.begin = Mark();
    out_.end = out_.begin;
    AdoptNative();
  }

  ~Worker() {
    // Work counted now is past: it no longer pays to compile for it.
    closing_ = true;
    Flush();
    out_.end = Mark();
  }

  // Runs one task: picks its branch, executes its sequence, pushes its
  // successors on `stack` (last first, so they pop in order).
  void Run(Task& task, std::vector<Task>& stack);

  uint64_t processed() const { return processed_; }

  // What the operations use.
  Shared& shared() { return s_; }
  const ir::Program& program() const { return p_; }
  std::vector<std::string>& log() { return out_.log; }
  // The scope the running rule started with (center() without a push).
  const Scope& entry_scope() const { return entry_scope_; }

  Value Eval(const ir::Expr& e, EvalCtx& ctx);
  // A number an operation consumes (a size, an angle, a count): strings and
  // values that are not finite (sqrt(-1), pow(10, 400)) stop derivation here,
  // before they reach the geometry.
  double Num(const ir::Expr& e, EvalCtx& ctx);
  double Rand01(EvalCtx& ctx) {
    uint64_t bits = SplitMix(ctx.shape->seed ^ SplitMix(0x5eedull + (*ctx.rand_counter)++));
    return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);
  }
  // False, with the error raised, when evaluation failed.
  bool Check(EvalCtx& ctx) {
    if (!ctx.error.empty()) {
      s_.Fail(DiagKind::RuntimeTypeError, ctx.error_span, ctx.error);
      return false;
    }
    return true;
  }
  // A repeat's or scatter's count within --max-repeat; else the error is raised.
  bool WithinCopyLimit(const char* what, double count, Span span);
  // Counts one application of a repeating construct that made `copies` copies.
  void Tally(const void* construct, Span span, uint64_t copies) {
    PatternTally& t = out_.patterns[construct];
    t.span = span;
    ++t.applications;
    t.copies += copies;
  }
  Task MakeChild(const ShapeState& shape, const ir::Body* body, const Task& parent, uint64_t& ordinal);

 private:
  ArenaRange Mark() const {
    return {arena_.positions.size(), arena_.indices.size(), arena_.tri_group.size(), arena_.instances.size(),
            arena_.uv_vertex.size()};
  }
  void Flush() {
    if (local_shapes_) {
      s_.shapes += local_shapes_;
      if (s_.options.progress) *s_.options.progress += local_shapes_;
      local_shapes_ = 0;
    }
    if (native_work_ != 0 || deopts_ != 0 || (native_ == nullptr && s_.plan)) FlushNative();
  }
  // The JIT's side of Flush: counts the work and deopts, then AdoptNative.
  void FlushNative();
  // Takes up published native code; under Engine::Auto first compiles it
  // when the work has passed the threshold (native.cpp).
  void AdoptNative();
  Value Interpret(const ir::Expr& e, EvalCtx& ctx);
  Value RunNative(const jit::Entry& entry, const ir::Expr& e, EvalCtx& ctx);
  const Value& AttrValue(uint32_t index, const EvalCtx& ctx) const;
  friend struct NativeCalls;
  Value EvalShapeAttr(ir::ShapeAttrKind a, const ShapeState& s, const LotContext* lot);
  Value EvalBuiltin(const ir::Expr& e, EvalCtx& ctx);
  Value EvalCall(const ir::Expr& e, EvalCtx& ctx);
  Value EvalShapeBuiltin(ir::BuiltinKind b, const Value* args, size_t n, const ir::Expr& e, EvalCtx& ctx);
  const ir::Body* Select(const ir::Body* body, EvalCtx& ctx);
  // Makes the next part of a pending split and pushes it, with the task for
  // the parts after it beneath.
  void NextPart(Task& task, std::vector<Task>& stack);
  bool Execute(const ir::Instr& in, ShapeState& cur, Task& task, std::vector<ShapeState>& pushed,
               std::vector<Task>& kids, EvalCtx& ctx, uint64_t& ordinal);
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
  // Last group used, since consecutive terminals usually share one. The
  // strings and the asset's materials it was made from are held, so that
  // their addresses stay theirs (a freed one reused would match wrongly).
  uint32_t last_symbol_ = UINT32_MAX;
  std::array<float, 3> last_color_{};
  std::shared_ptr<const std::string> last_material_;
  const MeshMaterial* last_own_ = nullptr;
  std::shared_ptr<const std::vector<MeshMaterial>> last_own_materials_;
  std::shared_ptr<const std::string> last_texture_;
  uint32_t last_group_ = 0;
  // Where out_.materials holds each material (by MaterialHash) and
  // out_.groups each (symbol, material) pair.
  MaterialIndex material_index_;
  std::unordered_map<uint64_t, uint32_t> group_index_;
  std::vector<uint32_t> tri_scratch_;
  std::vector<geo::Vec2> flat_scratch_;
  std::vector<ShapeState> pushed_;
  Scope entry_scope_;
  // Native code by Expr::id once this worker has it; before that, under
  // Engine::Auto, the work each root stands for (jit::Plan::weight).
  const jit::Entry* native_ = nullptr;
  size_t native_size_ = 0;
  const uint16_t* weights_ = nullptr;
  size_t weights_size_ = 0;
  uint64_t native_work_ = 0;
  uint64_t deopts_ = 0;
  bool closing_ = false;
  // Deopts per expression (allocated at the first); at kDeclineAfter the
  // interpreter keeps the expression.
  static constexpr uint8_t kDeclineAfter = 16;
  std::vector<uint8_t> declined_;
};

}  // namespace sg::interp
