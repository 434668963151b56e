#include "extractor/emit.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>

#include <fmt/format.h>

#include "compiler/ast/ast_print.h"
#include "extractor/emit_builder.h"
#include "runtime/export/export.h"

namespace sg::extract {

namespace fs = std::filesystem;
using geo::Vec3;

using detail::Builder;


double NumberQuantum(double diagonal) {
  double q = diagonal > 0 ? diagonal * 1e-6 : 1e-6;
  int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(q))), 0, 12);
  return std::pow(10.0, -decimals);
}

bool TilesFit(double length, int count, double step, double ins, double quantum) {
  return length - count * step >= -std::max(quantum, ins * step);
}

EmitResult Emit(const Model& model, const Segmentation& seg, const Discovery& d, const Params& params,
                const std::string& stem) {
  return Builder(model, seg, d, params, stem).Run();
}

bool WriteGrammar(const EmitResult& e, const std::string& dir, const std::string& stem, std::string& error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    error = fmt::format("cannot create `{}`: {}", dir, ec.message());
    return false;
  }
  fs::path staging = fs::path(dir) / fmt::format(".{}.partial-{}", stem, ::getpid());
  fs::remove_all(staging, ec);
  auto fail = [&](const std::string& why) {
    error = why;
    std::error_code ignore;
    fs::remove_all(staging, ignore);
    return false;
  };
  fs::create_directories(staging / "assets" / stem, ec);
  if (ec) return fail(fmt::format("cannot create `{}`: {}", (staging / "assets" / stem).string(), ec.message()));
  for (const AssetOut& a : e.assets) {
    std::string why;
    if (!WriteMesh(a.mesh, (staging / a.path).string(), MeshFormat::Glb, why)) return fail(why);
  }
  std::string why;
  if (!WriteFileAtomic((staging / (stem + ".sg")).string(), e.text, why)) return fail(why);
  // Move into place: the assets folder of this model, then the grammar.
  fs::path assets = fs::path(dir) / "assets" / stem;
  fs::create_directories(fs::path(dir) / "assets", ec);
  fs::remove_all(assets, ec);
  fs::rename(staging / "assets" / stem, assets, ec);
  if (ec) return fail(fmt::format("cannot move the assets into `{}`: {}", assets.string(), ec.message()));
  fs::rename(staging / (stem + ".sg"), fs::path(dir) / (stem + ".sg"), ec);
  if (ec) return fail(fmt::format("cannot write `{}`: {}", (fs::path(dir) / (stem + ".sg")).string(), ec.message()));
  fs::remove_all(staging, ec);
  return true;
}

}  // namespace sg::extract
