// The interpreter: derives meshes from a checked ir::Program. Derivation runs
// from an explicit work stack (never C++ recursion) under limits on shapes,
// depth, triangles and time; independent subtrees run in parallel and their
// output is stitched in depth-first order, so any thread count gives the same
// bytes. Random streams hang off each shape's path in the derivation.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compiler/base/diagnostics.h"
#include "compiler/base/project.h"
#include "compiler/ir/ir.h"
#include "runtime/geometry/vec.h"
#include "runtime/interp/assets.h"
#include "runtime/mesh/mesh.h"

namespace sg {

// One initial shape: a footprint polygon in the x-z plane (a lot) or a box.
struct StartShape {
  // World-space footprint (y is up); used when not empty.
  std::vector<geo::Vec3> footprint;
  // Box start shape (`--scope WxHxD`) when footprint is empty. A zero height
  // gives a horizontal rectangle (a lot), a zero depth a vertical one (a facade).
  geo::Vec3 box{10, 10, 10};
  // Attribute values for this shape (from --attr or GeoJSON properties), by name.
  std::vector<std::pair<std::string, ir::Value>> attrs;
};

// The start shape a program records for itself: its `@StartLot`, else its
// `@StartScope` box, else CityEngine's default 10 x 10 lot.
StartShape RecordedStart(const ir::Program& program);
// `--scope WxHxD` for a program: a box, or for a program that records a lot,
// that lot stretched in its own frame (x along its first edge, z across it)
// to W x D (the height comes from the grammar's attrs).
StartShape ScopeStart(const ir::Program& program, const geo::Vec3& box);
// The size of the start a program records, as `--scope` takes it: its
// `@StartScope` box, or its lot's extent along its first edge and across it
// (any polygon; the height 1); nullopt when it records neither.
std::optional<geo::Vec3> RecordedScope(const ir::Program& program);

struct DeriveLimits {
  // Shapes created in all (each rule application and each split part is one).
  uint64_t max_shapes = 50'000'000;
  // Longest chain of shapes from a start shape to a terminal.
  uint32_t max_depth = 2'000;
  uint64_t max_triangles = 50'000'000;
  // Wall-clock seconds for the whole derivation; 0 means no limit. The default
  // keeps an unattended pipeline from hanging on a grammar being edited.
  double max_seconds = 1800;
  // Copies one repeat() may make.
  uint64_t max_repeat = 1'000'000;
  // Largest mesh file i() reads, and most vertices it may hold.
  uint64_t max_mesh_bytes = 1ull << 30;
  uint64_t max_mesh_vertices = 20'000'000;
  double max_mesh_seconds = 60;
  // The three mesh limits, as the mesh reader takes them.
  MeshLimits mesh() const { return MeshLimits{max_mesh_bytes, max_mesh_vertices, max_mesh_seconds}; }
};

// How expressions are evaluated (`derive --engine`): always by the
// interpreter; through native code from the JIT (runtime/jit/jit.h), compiled
// before derivation starts; or, by default, by the interpreter until the
// expressions native code would take have done enough work to pay for
// compiling them, then natively. All three give the same bytes.
enum class Engine : uint8_t { Interp, Jit, Auto };
const char* NameOf(Engine engine);

struct DeriveOptions {
  uint64_t seed = 0;
  Engine engine = Engine::Auto;
  // Worker threads; 0 uses every core.
  int threads = 0;
  DeriveLimits limits;
  // Shapes processed so far, for a progress display (may be null).
  std::atomic<uint64_t>* progress = nullptr;
  // `--missing-assets warn`: an asset that cannot be found or read warns
  // (W0605, once per operation) and the shape gets no geometry, as in
  // CityEngine; by default it is an error.
  bool missing_assets_warn = false;
};

// How often one repeat construct (a `{ ... }*` group or a repeat()) was
// applied and how many copies it made in all: the grammar's patterns, for
// the grammar values of `splitgram stats`.
struct PatternTally {
  Span span;
  uint64_t applications = 0;
  uint64_t copies = 0;
};

// What the JIT did in one derivation.
struct EngineReport {
  // Expressions (roots) and nodes native code took, and how long compiling
  // them took (0 when the code came from the cache).
  size_t native_roots = 0;
  uint64_t native_nodes = 0;
  double compile_seconds = 0;
  bool cached = false;
  // Whether native code ran at all, and how often it gave an expression back
  // to the interpreter (a string where a number was expected, a division by
  // zero, calls nested too deep).
  bool native = false;
  uint64_t deopts = 0;
  // Why the JIT was not used when it was asked for (not built, LLVM failed).
  std::string error;
};

struct DeriveResult {
  Mesh mesh;
  EngineReport engine;
  // Repeat constructs that were applied, in source order.
  std::vector<PatternTally> patterns;
  // Runtime errors and warnings, with the span of the operation that failed.
  std::vector<Diagnostic> diagnostics;
  // Lines written by print().
  std::vector<std::string> log;
  uint64_t shapes = 0;
  bool ok() const;
};

DeriveResult Derive(const ir::Program& program, const std::vector<StartShape>& starts, const DeriveOptions& options);

// The files i() inserts with constant paths, resolved against the grammar
// files' folders, sorted, without repeats.
std::vector<std::string> ConstantAssetPaths(const ir::Program& program);
// Where an asset path written in source file `file` resolves (the project's
// lookup order and fence, compiler/base/project.h).
Project::Resolved ResolveAsset(const ir::Program& program, uint32_t file, const std::string& text);

// Parses an attribute value given as text (`--attr name=value`) for an attr of
// the given type; false with a reason when it does not fit.
bool ParseAttrValue(const ir::Attr& attr, const std::string& text, ir::Value& out, std::string& error);

}  // namespace sg
