// The table from each ir::OpKind to the function that applies it.

#include <array>

#include "runtime/ops/ops.h"

namespace sg::interp {

namespace {

constexpr size_t kOpKinds = 0
#define OPERATION(kind, name, min_args, max_args, arg_kinds, block, doc) +1
#include "compiler/ir/operations.def"
#undef OPERATION
    ;

using ir::OpKind;

std::array<OpFn, kOpKinds> MakeTable() {
  std::array<OpFn, kOpKinds> table{};
  auto set = [&table](std::initializer_list<OpKind> kinds, OpFn fn) {
    for (OpKind k : kinds) table[static_cast<size_t>(k)] = fn;
  };
  set({OpKind::Split}, ops::Split);
  set({OpKind::Repeat}, ops::Repeat);
  set({OpKind::Comp}, ops::Comp);
  set({OpKind::Setback}, ops::Setback);
  set({OpKind::Offset}, ops::Offset);
  set({OpKind::Scatter}, ops::Scatter);
  set({OpKind::Translate}, ops::Translate);
  set({OpKind::Rotate, OpKind::RotateScope}, ops::Rotate);
  set({OpKind::Scale}, ops::Scale);
  set({OpKind::Center}, ops::Center);
  set({OpKind::Mirror}, ops::Mirror);
  set({OpKind::MirrorScope}, ops::MirrorScope);
  set({OpKind::AlignScopeToAxes}, ops::AlignScopeToAxes);
  set({OpKind::AlignScopeToGeometry}, ops::AlignScopeToGeometry);
  set({OpKind::TranslateCga, OpKind::RotateCga}, ops::TranslateOrRotateCga);
  set({OpKind::Extrude}, ops::Extrude);
  set({OpKind::Taper}, ops::Taper);
  set({OpKind::Convexify}, ops::Convexify);
  set({OpKind::ReverseNormals}, ops::ReverseNormals);
  set({OpKind::DeleteHoles}, ops::DeleteHoles);
  set({OpKind::RoofGable, OpKind::RoofHip, OpKind::RoofPyramid, OpKind::RoofShed}, ops::Roof);
  set({OpKind::Insert}, ops::Insert);
  set({OpKind::PrimitiveCube, OpKind::PrimitiveQuad}, ops::PrimitiveBox);
  set({OpKind::PrimitiveCylinder, OpKind::PrimitiveCone, OpKind::PrimitiveSphere, OpKind::PrimitiveDisk},
      ops::PrimitiveRound);
  set({OpKind::Color}, ops::Color);
  set({OpKind::Material}, ops::Material);
  set({OpKind::ResetMaterial}, ops::ResetMaterial);
  set({OpKind::Texture}, ops::Texture);
  set({OpKind::SetupProjection, OpKind::ProjectUV, OpKind::ScaleUV, OpKind::TranslateUV, OpKind::RotateUV,
       OpKind::DeleteUV, OpKind::TileUV, OpKind::NormalizeUV},
      ops::UvOperation);
  set({OpKind::Set}, ops::Set);
  set({OpKind::Print}, ops::Print);
  return table;
}

const std::array<OpFn, kOpKinds> kTable = MakeTable();

}  // namespace

OpFn OpFor(ir::OpKind op) {
  size_t i = static_cast<size_t>(op);
  return i < kTable.size() ? kTable[i] : nullptr;
}

bool OpCall::FailGeometry(const std::string& what) {
  w.shared().Fail(DiagKind::RuntimeTypeError, in.span, fmt::format("`{}`: {}", ir::InfoOf(in.op).name, what));
  return false;
}

}  // namespace sg::interp
