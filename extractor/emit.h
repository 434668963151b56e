// The grammar's text and its terminal assets: the discovered rules built as
// an ast::File and written by the canonical printer (the one `splitgram fmt`
// uses), representative geometry written as binary glTF files beside it.
#pragma once

#include <string>
#include <vector>

#include "extractor/discover.h"
#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"
#include "runtime/mesh/mesh.h"

namespace sg::extract {

struct AssetOut {
  // Relative to the grammar's folder: `assets/<stem>/<Rule>.glb`.
  std::string path;
  Mesh mesh;
};

struct EmitResult {
  std::string text;
  std::vector<AssetOut> assets;
  // Attrs written (discovered dimensions).
  size_t attrs = 0;
};

EmitResult Emit(const Model& model, const Segmentation& seg, const Discovery& d, const Params& params,
                const std::string& stem);

// Writes the grammar as DIR/<stem>.sg and its assets under DIR/assets/<stem>/:
// everything goes to a staging folder first and is moved into place at the
// end, so a failure leaves no half-written output.
bool WriteGrammar(const EmitResult& e, const std::string& dir, const std::string& stem, std::string& error);

}  // namespace sg::extract
