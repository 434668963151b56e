// The shape operations of the interpreter, one family per file:
//
//   split.cpp       split, repeat
//   comp.cpp        comp (faces, edges, vertices) and the comp() function
//   setback.cpp     setback, offset
//   scatter.cpp     scatter
//   transforms.cpp  t, r, s, center, mirror, mirrorScope, alignScopeTo*,
//                   translate, rotate
//   geometry.cpp    extrude, taper, convexify, reverseNormals, deleteHoles
//   roofs.cpp       roofGable, roofHip, roofPyramid, roofShed
//   insert.cpp      i and the primitives
//   material.cpp    color, material, resetMaterial, texture and the uv
//                   operations
//   state.cpp       set, print
//
// Each is a function over one OpCall: the instruction, the shape it changes
// and the successors it adds. dispatch.cpp maps every ir::OpKind to its
// function; Worker::Execute calls through that table.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/interp/worker.h"

namespace sg::interp {

// One application of an operation to the current shape.
struct OpCall {
  Worker& w;
  const ir::Instr& in;
  ShapeState& cur;
  Task& task;
  // The shapes push ([) saved, innermost last.
  std::vector<ShapeState>& pushed;
  // Successors, in the order they are derived.
  std::vector<Task>& kids;
  EvalCtx& ctx;
  uint64_t& ordinal;

  // Argument i as a number; 0 when it is absent or a keyword.
  double Arg(size_t i) { return i < in.args.size() && in.args[i].value ? w.Num(*in.args[i].value, ctx) : 0.0; }
  // False, with the error raised, when evaluating an argument failed.
  bool Check() { return w.Check(ctx); }
  // Raises "`op`: what" at the instruction and returns false.
  bool FailGeometry(const std::string& what);
  // Whether derivation goes on (no error anywhere).
  bool Ok() const { return !w.shared().stop; }
  // Adds `shape` as the next successor, deriving `body`.
  void AddChild(const ShapeState& shape, const ir::Body* body) {
    kids.push_back(w.MakeChild(shape, body, task, ordinal));
  }
};

// An operation: false stops the shape's sequence (an error was raised).
using OpFn = bool (*)(OpCall&);

// The function of an operation (never null: tests/unit/derive_test.cpp checks
// every kind has one).
OpFn OpFor(ir::OpKind op);

namespace ops {

bool Split(OpCall& op);
bool Repeat(OpCall& op);
bool Comp(OpCall& op);
bool Setback(OpCall& op);
bool Offset(OpCall& op);
bool Scatter(OpCall& op);
bool Translate(OpCall& op);
bool Rotate(OpCall& op);
bool Scale(OpCall& op);
bool Center(OpCall& op);
bool Mirror(OpCall& op);
bool MirrorScope(OpCall& op);
bool AlignScopeToAxes(OpCall& op);
bool AlignScopeToGeometry(OpCall& op);
bool TranslateOrRotateCga(OpCall& op);
bool Extrude(OpCall& op);
bool Taper(OpCall& op);
bool Convexify(OpCall& op);
bool ReverseNormals(OpCall& op);
bool DeleteHoles(OpCall& op);
bool Roof(OpCall& op);
bool Insert(OpCall& op);
bool PrimitiveBox(OpCall& op);
bool PrimitiveRound(OpCall& op);
bool Color(OpCall& op);
bool Material(OpCall& op);
bool ResetMaterial(OpCall& op);
bool Texture(OpCall& op);
bool UvOperation(OpCall& op);
bool Set(OpCall& op);
bool Print(OpCall& op);

// Part i of a split, as a successor of the split shape (without its seed
// and depth, which the caller sets).
ShapeState SplitPart(const PendingParts& parts, size_t i);

// CGA's comp function (ir::ExprOp::CompValues): one value per face, or per
// edge of the first face, from the first selector that takes it.
Value CompValues(Worker& w, const ir::Expr& e, EvalCtx& ctx);

// Whether a face (or edge) normal `n`, in the scope's or the world's
// coordinates, is taken by a comp or setback selector.
bool SelectorMatches(ir::Selector sel, int index, int face, const Vec3& n, geo::FaceTag tag);

}  // namespace ops
}  // namespace sg::interp
