// One worker: evaluates expressions, picks a rule's branch, runs its
// instructions (the operations through runtime/ops/) and writes the
// terminals' triangles.

#include "runtime/interp/worker.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "compiler/ir/eval.h"
#include "runtime/geometry/polygons.h"
#include "runtime/interp/shape_builtins.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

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

bool Worker::WithinCopyLimit(const char* what, double count, Span span) {
  if (std::isfinite(count) && count <= static_cast<double>(s_.options.limits.max_repeat)) return true;
  s_.Fail(DiagKind::LimitReached, span,
          fmt::format("{} count {} is more than the limit of {} (raise it with `--max-repeat`)", what, count,
                      s_.options.limits.max_repeat));
  return false;
}

double Worker::Num(const ir::Expr& e, EvalCtx& ctx) {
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

Value Worker::EvalShapeBuiltin(ir::BuiltinKind b, const Value* args, size_t n, const ir::Expr& e, EvalCtx& ctx) {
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
    case A::MaterialName:
      return Value::String(s.material ? *s.material : std::string());
    case A::MaterialColorR:
    case A::MaterialColorG:
    case A::MaterialColorB:
      // The colour is kept in floats: the double nearest the float's
      // shortest decimal (0.4, not 0.4000000059604645).
      return Value::Float(std::stod(
          fmt::format("{}", s.color[static_cast<size_t>(static_cast<int>(a) - static_cast<int>(A::MaterialColorR))])));
    case A::MaterialColorRgb:
      return Value::String(ir::ColorToHex(s.color[0], s.color[1], s.color[2]));
    case A::InitialOriginPx:
    case A::InitialOriginPy:
    case A::InitialOriginPz: {
      Vec3 o = lot ? lot->origin : Vec3{};
      return Value::Float(o[static_cast<int>(a) - static_cast<int>(A::InitialOriginPx)]);
    }
  }
  return Value::Float(0);
}

// A built-in function: rand, prob and listRandom draw from the shape's
// stream; those that read the shape go to shape_builtins.h.
Value Worker::EvalBuiltin(const ir::Expr& e, EvalCtx& ctx) {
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
    return Value::String(
        ir::ListPick(args[0].type == ir::Type::String ? args[0].text() : args[0].ToString(), Rand01(ctx)));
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

// A call of a grammar function: its arguments, then its locals, make its frame.
Value Worker::EvalCall(const ir::Expr& e, EvalCtx& ctx) {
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

const Value& Worker::AttrValue(uint32_t index, const EvalCtx& ctx) const {
  if (ctx.shape != nullptr && ctx.shape->set_attrs) {
    for (const auto& [i, value] : *ctx.shape->set_attrs) {
      if (i == index) return value;
    }
  }
  return ctx.lot->attrs[index];
}

Value Worker::Eval(const ir::Expr& e, EvalCtx& ctx) {
  if (!ctx.error.empty()) {
    return Value::Float(0);
  }
  if (native_ != nullptr) {
    if (e.id < native_size_ && native_[e.id].fn != nullptr &&
        (declined_.empty() || declined_[e.id] < kDeclineAfter)) {
      return RunNative(native_[e.id], e, ctx);
    }
  } else if (weights_ != nullptr && e.id < weights_size_) {
    native_work_ += weights_[e.id];
  }
  return Interpret(e, ctx);
}

Value Worker::Interpret(const ir::Expr& e, EvalCtx& ctx) {
  switch (e.op) {
    case ir::ExprOp::Const:
      return e.constant;
    case ir::ExprOp::Attr:
      return AttrValue(e.index, ctx);
    case ir::ExprOp::Param:
      return ctx.frame != nullptr && e.index < ctx.frame->size() ? (*ctx.frame)[e.index] : Value::Float(0);
    case ir::ExprOp::ShapeAttr:
      return EvalShapeAttr(static_cast<ir::ShapeAttrKind>(e.index), *ctx.shape, ctx.lot);
    case ir::ExprOp::Builtin:
      return EvalBuiltin(e, ctx);
    case ir::ExprOp::Function:
      return EvalCall(e, ctx);
    case ir::ExprOp::Select:
      return Eval(*e.args[0], ctx).truthy() ? Eval(*e.args[1], ctx) : Eval(*e.args[2], ctx);
    case ir::ExprOp::CompValues:
      return ops::CompValues(*this, e, ctx);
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

void Worker::NextPart(Task& task, std::vector<Task>& stack) {
  const PendingParts& parts = *task.parts;
  const uint32_t i = task.next;
  Task child;
  child.shape = ops::SplitPart(parts, i);
  child.shape.seed = ChildSeed(parts.seed, parts.first_ordinal + i);
  child.shape.depth = parts.depth + 1;
  child.body = parts.slots[i].part->body.get();
  child.frame = task.frame;
  child.rule = task.rule;
  if (i + 1 < task.end) {
    task.next = i + 1;
    stack.push_back(std::move(task));
  }
  stack.push_back(std::move(child));
}

void Worker::Run(Task& task, std::vector<Task>& stack) {
  if (task.parts) {
    NextPart(task, stack);
    return;
  }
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
    case ir::InstrKind::Operation: {
      OpCall call{*this, in, cur, task, pushed, kids, ctx, ordinal};
      return OpFor(in.op)(call);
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
      (asset != nullptr || (shape.color == last_color_ && texture == last_texture_.get() &&
                            (mat == last_material_.get() || (mat && last_material_ && *mat == *last_material_))))) {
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
  const uint32_t mi = material_index_.FindOrAdd(out_.materials, std::move(m));
  auto [slot, added] =
      group_index_.try_emplace((uint64_t{symbol} << 32) | mi, static_cast<uint32_t>(out_.groups.size()));
  if (added) out_.groups.push_back({symbol, mi});
  const uint32_t gi = slot->second;
  last_symbol_ = symbol;
  last_color_ = shape.color;
  last_material_ = shape.material;
  last_texture_ = texture != nullptr ? shape.texture : nullptr;
  last_own_ = asset;
  last_own_materials_ = asset != nullptr ? shape.geom_materials : nullptr;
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

}  // namespace sg::interp
