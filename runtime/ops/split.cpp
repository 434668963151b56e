// split and repeat: cutting a shape into parts along a scope axis.

#include <algorithm>
#include <cmath>
#include <functional>

#include "runtime/geometry/scope_ops.h"
#include "runtime/ops/ops.h"

namespace sg::interp {

namespace {

// Size of each part of a split, CGA's way: absolute and relative parts take
// their size, floating parts share what is left in proportion to their nominal
// sizes, a repeat group is laid as many times as fits (rounded, stretching its
// floating parts; floor when it has none). Zero and negative sizes make no part.
using Slot = SplitSlot;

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

  bool Add(double pos, double size, double total, const ir::SplitPart* p, std::vector<Slot>& out, std::string& error) {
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
      error =
          fmt::format("a repeat split would make {} parts, more than the limit of {} (raise it with `--max-shapes`)",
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

}  // namespace

namespace ops {

namespace {
// Splits into more parts than this leave one task for all of them (see
// PendingParts); fewer are made at once.
constexpr size_t kMadeAtOnce = 64;
}  // namespace

bool Split(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  int k = static_cast<int>(in.axis);
  double total = cur.scope.size[k];
  std::vector<Slot> slots;
  std::string error;
  SplitLayout layout([&](const ir::Expr& e) { return w.Num(e, ctx); },
                     [&](const void* construct, Span span, uint64_t copies) {
                       w.Tally(construct, span.valid() ? span : in.span, copies);
                     });
  if (!layout.Lay(in.parts, in.repeat_all, total, slots, w.shared().options.limits.max_shapes, error)) {
    w.shared().Fail(DiagKind::LimitReached, in.span, error);
    return op.Ok();
  }
  if (!op.Check()) return false;
  auto pending = std::make_shared<PendingParts>();
  pending->parent = cur;
  pending->slots = std::move(slots);
  pending->axis = static_cast<int>(in.axis);
  pending->adjust = in.args.size() < 2 || in.args[1].keyword != 1;
  const size_t n = pending->slots.size();
  if (n > kMadeAtOnce) {
    // One task for all the parts; each part's seed uses the ordinal it
    // would have had made at once.
    pending->seed = op.task.shape.seed;
    pending->depth = op.task.shape.depth;
    pending->first_ordinal = op.ordinal;
    op.ordinal += n;
    Task rest;
    rest.frame = op.task.frame;
    rest.rule = op.task.rule;
    rest.parts = std::move(pending);
    rest.next = 0;
    rest.end = static_cast<uint32_t>(n);
    op.kids.push_back(std::move(rest));
    return op.Ok();
  }
  for (size_t i = 0; i < n; ++i) op.AddChild(SplitPart(*pending, i), pending->slots[i].part->body.get());
  return op.Ok();
}

ShapeState SplitPart(const PendingParts& parts, size_t i) {
  const ShapeState& cur = parts.parent;
  const int k = parts.axis;
  const SplitSlot& slot = parts.slots[i];
  ShapeState child = Successor(cur);
  child.scope = cur.scope;
  child.scope.origin += cur.scope.axis[k] * slot.lo;
  child.scope.size[k] = slot.hi - slot.lo;
  geo::ClipSlab(cur.geom, k, slot.lo, slot.hi, child.geom);
  if (parts.adjust && !child.geom.empty()) {
    // CGA's default: the child's scope fits its geometry.
    geo::FitScope(child.scope, child.geom);
  }
  child.comp_index = cur.comp_index;
  child.comp_total = cur.comp_total;
  child.split_index = static_cast<int32_t>(i);
  child.split_total = static_cast<int32_t>(parts.slots.size());
  return child;
}

bool Repeat(OpCall& op) {
  Worker& w = op.w;
  const ir::Instr& in = op.in;
  ShapeState& cur = op.cur;
  EvalCtx& ctx = op.ctx;
  int k = static_cast<int>(in.axis);
  double count = std::round(w.Num(*in.args[1].value, ctx));
  double step = w.Num(*in.args[2].value, ctx);
  Vec3 turn;
  for (int i = 0; i < 3; ++i) {
    turn[i] = in.args.size() > static_cast<size_t>(3 + i) ? w.Num(*in.args[3 + i].value, ctx) * kDegToRad : 0.0;
  }
  const ir::SplitPart& part = in.parts[0];
  double size = w.Num(*part.size, ctx);
  if (part.kind == ir::SizeKind::Relative) size *= cur.scope.size[k];
  if (!op.Check()) return false;
  if (!w.WithinCopyLimit("repeat", count, in.span)) return op.Ok();
  if (count >= 1) w.Tally(&in, in.span, static_cast<uint64_t>(count));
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
    op.AddChild(child, part.body.get());
  }
  return op.Ok();
}

}  // namespace ops

}  // namespace sg::interp
