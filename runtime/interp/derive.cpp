#include "runtime/interp/derive.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <thread>
#include <unordered_map>

#include "compiler/ir/eval.h"
#include "runtime/interp/worker.h"

namespace sg {

using geo::Vec3;
using interp::Arena;
using interp::Chunk;
using interp::EvalCtx;
using interp::LotContext;
using interp::PendingParts;
using interp::ShapeState;
using interp::Shared;
using interp::Task;
using interp::Worker;
using ir::Value;

namespace {

// Replaces the task on top of the stack, which stands for many parts of a
// split, by `pieces` tasks for consecutive runs of them, the first on top, so
// that they can go to other chunks.
void SplitPending(std::vector<Task>& stack, uint32_t pieces) {
  Task top = std::move(stack.back());
  stack.pop_back();
  const uint32_t n = top.end - top.next;
  for (uint32_t p = pieces; p-- > 0;) {
    Task piece;
    piece.parts = top.parts;
    piece.frame = top.frame;
    piece.rule = top.rule;
    piece.next = top.next + static_cast<uint32_t>(uint64_t{n} * p / pieces);
    piece.end = top.next + static_cast<uint32_t>(uint64_t{n} * (p + 1) / pieces);
    if (piece.next < piece.end) stack.push_back(std::move(piece));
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
    if (stack.size() < kSplitStack && worker.processed() >= kMinWork && stack.back().parts &&
        stack.back().end - stack.back().next >= kSplitStack) {
      SplitPending(stack, kSplitStack);
    }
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
  // Where mesh.materials holds each material (by MaterialHash) and
  // mesh.groups each (symbol, material) pair.
  MaterialIndex material_index;
  std::unordered_map<uint64_t, uint32_t> group_index;
  for (Chunk* c : order) {
    uint32_t base = static_cast<uint32_t>(mesh.positions.size() / 3);
    // Map local materials and groups to global ones by first appearance.
    std::vector<uint32_t> mat_map(c->materials.size()), group_map(c->groups.size());
    for (size_t i = 0; i < c->materials.size(); ++i) {
      mat_map[i] = material_index.FindOrAdd(mesh.materials, c->materials[i]);
    }
    for (size_t i = 0; i < c->groups.size(); ++i) {
      MeshGroup g{c->groups[i].first, mat_map[c->groups[i].second]};
      auto [slot, added] =
          group_index.try_emplace((uint64_t{g.symbol} << 32) | g.material, static_cast<uint32_t>(mesh.groups.size()));
      if (added) mesh.groups.push_back(g);
      group_map[i] = slot->second;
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

const char* NameOf(Engine engine) {
  switch (engine) {
    case Engine::Interp:
      return "interp";
    case Engine::Jit:
      return "jit";
    case Engine::Auto:
      break;
  }
  return "auto";
}

namespace {

// Under Engine::Auto the JIT compiles once the interpreter has evaluated this
// many nodes of the expressions native code would take: a fixed part and a
// part per compiled node, about the time compiling takes (bench/jit_bench
// prints both), so that a derivation pays at most about twice its best.
constexpr uint64_t kAutoBaseWork = 2'000'000;
constexpr uint64_t kAutoWorkPerNode = 20'000;

// Plans the JIT's part (and for Engine::Jit compiles it); false with the
// result's error when the JIT was asked for and cannot run.
bool SetUpEngine(Shared& shared, DeriveResult& result) {
  // SPLITGRAM_ENGINE=interp|jit stands in for auto (the default), so that a
  // whole test suite can run under one engine; an engine asked for by name stays.
  if (shared.engine == Engine::Auto) {
    const char* env = std::getenv("SPLITGRAM_ENGINE");
    std::string name = env ? env : "";
    if (name == "interp") shared.engine = Engine::Interp;
    if (name == "jit" && jit::Available()) shared.engine = Engine::Jit;
  }
  if (shared.engine == Engine::Interp) return true;
  if (!jit::Available()) {
    if (shared.engine == Engine::Auto) return true;
    result.engine.error = "this splitgram was built without LLVM (SPLITGRAM_WITH_LLVM=OFF)";
    return false;
  }
  // A grammar without an expression native code takes runs in the
  // interpreter alone, whatever the engine.
  auto plan = std::make_unique<jit::Plan>(jit::PlanNative(shared.program));
  if (plan->roots.empty()) return true;
  shared.plan = std::move(plan);
  shared.native_threshold = kAutoBaseWork + kAutoWorkPerNode * shared.plan->nodes;
  if (shared.engine == Engine::Jit) {
    std::string error;
    shared.native_started = true;
    shared.native_code = interp::CompileNative(*shared.plan, shared.program, error);
    if (!shared.native_code) {
      result.engine.error = error;
      return false;
    }
    shared.native.store(shared.native_code.get(), std::memory_order_release);
  }
  return true;
}

void ReportEngine(const Shared& shared, EngineReport& report) {
  report.deopts = shared.deopts;
  if (!shared.native_error.empty()) report.error = shared.native_error;
  if (const jit::Table* t = shared.native_code.get()) {
    report.native = true;
    report.native_roots = t->roots;
    report.native_nodes = t->nodes;
    report.compile_seconds = t->compile_seconds;
    report.cached = t->cached;
  }
}

}  // namespace

DeriveResult Derive(const ir::Program& program, const std::vector<StartShape>& starts, const DeriveOptions& options) {
  DeriveResult result;
  Shared shared(program, options);
  if (!SetUpEngine(shared, result)) {
    Diagnostic d{DiagKind::RuntimeTypeError, Severity::Error, Span{}, "--engine jit: " + result.engine.error, {}, {}};
    result.diagnostics.push_back(std::move(d));
    return result;
  }
  std::vector<Task> roots;
  for (uint32_t lot = 0; lot < starts.size(); ++lot) {
    Task t;
    std::string error;
    if (!MakeStart(starts[lot], lot, t.shape, error)) {
      Diagnostic d{DiagKind::RuntimeTypeError, Severity::Error, Span{}, fmt::format("lot {}: {}", lot, error), {}, {}};
      result.diagnostics.push_back(std::move(d));
      return result;
    }
    t.shape.seed = interp::ChildSeed(options.seed, lot);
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
  int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  shared.arenas.resize(static_cast<size_t>(threads));
  {
    WorkPool pool(threads);
    shared.pool = &pool;
    pool.Run([&](int t) { RunChunk(shared, std::move(roots), &root, t); });
    pool.Wait();
    shared.pool = nullptr;
  }
  result.shapes = shared.shapes;
  ReportEngine(shared, result.engine);
  if (!shared.errors.empty()) {
    std::stable_sort(shared.errors.begin(), shared.errors.end(),
                     [](const Diagnostic& a, const Diagnostic& b) { return a.span.begin < b.span.begin; });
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
  std::string dir =
      program.file_dirs.empty() ? std::string() : program.file_dirs[file < program.file_dirs.size() ? file : 0];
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
