// libFuzzer target: bytes as a small triangle soup (vertices on a coarse
// grid, faces by index, a few named parts) through the extractor's S, D and
// grammar output, in process. Whatever the soup, the written grammar must
// compile without an error: the extractor never writes a grammar that
// splitgram rejects.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "compiler/check/check.h"
#include "extractor/discover.h"
#include "extractor/emit.h"
#include "extractor/massing.h"
#include "extractor/model.h"
#include "extractor/segment.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 8) return 0;
  sg::IndexedMesh mesh;
  size_t parts = 1 + data[0] % 4;
  size_t nv = 3 + data[1] % 60;
  size_t pos = 2;
  for (size_t p = 0; p < parts; ++p) mesh.part_names.push_back(p % 2 ? "window_" + std::to_string(p) : "IfcWall_x/IfcMappedItem");
  for (size_t v = 0; v < nv && pos + 3 <= size; ++v, pos += 3) {
    mesh.positions.push_back({static_cast<int8_t>(data[pos]) * 0.25, static_cast<int8_t>(data[pos + 1]) * 0.25,
                              static_cast<int8_t>(data[pos + 2]) * 0.25});
  }
  if (mesh.positions.size() < 3) return 0;
  for (; pos + 3 <= size; pos += 3) {
    mesh.face_first.push_back(static_cast<uint32_t>(mesh.face_indices.size()));
    for (int k = 0; k < 3; ++k) mesh.face_indices.push_back(data[pos + k] % mesh.positions.size());
    mesh.face_part.push_back(static_cast<uint32_t>((pos / 3) % parts));
  }
  sg::extract::Model model;
  std::string error;
  if (!sg::extract::BuildModel(std::move(mesh), sg::extract::UpAxis::Y, model, error)) return 0;
  model.path = "fuzz.obj";
  sg::extract::Params params;
  // A parameter setting from the input, within the bounds, as the optimiser would choose.
  for (int i = 0; i < sg::extract::kParamCount; ++i) {
    const sg::extract::ParamInfo& info = sg::extract::InfoOf(static_cast<sg::extract::ParamId>(i));
    double t = static_cast<double>(data[(2 + i) % size]) / 255.0;
    params.values[static_cast<size_t>(i)] = info.integer ? std::round(info.lo + t * (info.hi - info.lo)) : info.lo + t * (info.hi - info.lo);
  }
  sg::extract::Segmentation seg = sg::extract::Segment(model, params);
  sg::extract::Discovery d = sg::extract::Discover(model, seg, params);
  auto must_compile = [](const std::string& text) {
    sg::DiagnosticEngine diags;
    sg::Compilation c = sg::CompileText("fuzz.sg", text, diags);
    if (diags.has_errors()) {
      std::fprintf(stderr, "the extracted grammar does not compile:\n%s\n", text.c_str());
      for (const sg::Diagnostic& diag : diags.diagnostics()) std::fprintf(stderr, "%s\n", diag.message.c_str());
      std::abort();
    }
  };
  must_compile(sg::extract::Emit(model, seg, d, params, "fuzz").text);
  // The massing form too, whenever the soup has a massing.
  sg::extract::Massing ms = sg::extract::FindMassing(model, seg, d, params);
  if (ms.found) must_compile(sg::extract::EmitMassing(model, seg, d, params, "fuzz", ms).text);
  return 0;
}
