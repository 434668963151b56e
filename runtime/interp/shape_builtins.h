// The built-ins that read the current shape, the project's files or assets
// (ir::NeedsShape): geometry.*, fileExists/fileSearch/fileRandom, assetInfo,
// print, and the occlusion queries splitgram approximates.
#pragma once

#include <string>
#include <vector>

#include "compiler/ir/ir.h"
#include "runtime/geometry/geometry.h"
#include "runtime/interp/assets.h"

namespace sg {

struct ShapeBuiltinCtx {
  const ir::Program* program = nullptr;
  const geo::Scope* scope = nullptr;
  const geo::Geometry* geom = nullptr;
  // The source file of the call (for paths relative to it).
  uint32_t file = 0;
  AssetCache* assets = nullptr;
  // print's lines go here.
  std::vector<std::string>* log = nullptr;
  // `--missing-assets warn`: assetInfo of an asset it cannot read gives 0 and
  // sets `warning` instead of failing.
  bool missing_assets_warn = false;
  std::string* warning = nullptr;
  // A draw in [0, 1) from the shape's random stream (fileRandom).
  double (*draw)(void*) = nullptr;
  void* draw_state = nullptr;
};

// The value, or false with `error` set.
bool ApplyShapeBuiltin(ir::BuiltinKind b, const ir::Value* args, size_t n, const ShapeBuiltinCtx& ctx,
                       ir::Value& out, std::string& error);

}  // namespace sg
