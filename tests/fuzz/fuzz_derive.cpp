// libFuzzer target: grammars that check cleanly are derived under tight limits
// on a lot and on a box, and the mesh is written as GLB to memory-backed temp
// storage. Limits must end every runaway; nothing may crash. With the JIT
// built, a grammar native code takes part of is derived again under
// --engine jit, and the two engines must agree (a trap if they do not).
#include <unistd.h>

#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <string>

#include "compiler/check/check.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"
#include "runtime/jit/jit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  sg::DiagnosticEngine diags;
  sg::Compilation c = sg::CompileText("fuzz.sg", std::string(reinterpret_cast<const char*>(data), size), diags);
  if (diags.has_errors() || c.program == nullptr) return 0;
  sg::DeriveOptions o;
  o.threads = 1;
  o.limits.max_shapes = 20000;
  o.limits.max_depth = 200;
  o.limits.max_triangles = 50000;
  o.limits.max_repeat = 1000;
  o.limits.max_seconds = 2;
  std::vector<sg::StartShape> starts(2);
  starts[0].footprint = {{0, 0, 0}, {12, 0, 0}, {12, 0, 8}, {6, 0, 4}, {0, 0, 8}};
  starts[1].box = {6, 9, 4};
  o.engine = sg::Engine::Interp;
  sg::DeriveResult r = sg::Derive(*c.program, starts, o);
  if (sg::jit::Available() && !sg::jit::PlanNative(*c.program).roots.empty()) {
    o.engine = sg::Engine::Jit;
    sg::DeriveResult j = sg::Derive(*c.program, starts, o);
    auto limited = [](const sg::DeriveResult& d) {
      for (const sg::Diagnostic& x : d.diagnostics) {
        if (x.kind == sg::DiagKind::LimitReached) return true;
      }
      return false;
    };
    // A time limit may end one engine's run and not the other's.
    if (!limited(r) && !limited(j)) {
      bool same = r.ok() == j.ok() && r.log == j.log && r.diagnostics.size() == j.diagnostics.size();
      for (size_t k = 0; same && k < r.diagnostics.size(); ++k) {
        same = r.diagnostics[k].message == j.diagnostics[k].message;
      }
      same = same && std::equal(r.mesh.positions.begin(), r.mesh.positions.end(), j.mesh.positions.begin(),
                                j.mesh.positions.end()) &&
             std::equal(r.mesh.indices.begin(), r.mesh.indices.end(), j.mesh.indices.begin(), j.mesh.indices.end()) &&
             r.mesh.groups.size() == j.mesh.groups.size();
      if (!same) __builtin_trap();
    }
  }
  if (r.ok()) {
    std::string path = "/tmp/fuzz_derive_" + std::to_string(::getpid()) + ".glb";
    std::string error;
    sg::WriteMesh(r.mesh, path, sg::MeshFormat::Glb, error);
    ::unlink(path.c_str());
  }
  return 0;
}
