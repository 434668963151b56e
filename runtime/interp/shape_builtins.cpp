#include "runtime/interp/shape_builtins.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "compiler/base/project.h"
#include "compiler/ir/eval.h"
#include "runtime/geometry/primitives.h"
#include "runtime/geometry/scope_ops.h"
#include "runtime/interp/derive.h"
#include "runtime/interp/tables.h"
#include "runtime/mesh/texture.h"

namespace sg {

namespace {

using geo::Vec3;
using ir::Value;
namespace fs = std::filesystem;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string Text(const Value& v) { return v.type == ir::Type::String ? v.text() : v.ToString(); }

// Corners of the shape in world coordinates, face by face.
std::vector<std::vector<Vec3>> WorldFaces(const ShapeBuiltinCtx& c) {
  std::vector<std::vector<Vec3>> faces;
  for (const geo::Face& f : c.geom->faces) {
    const Vec3* p = c.geom->FaceVerts(f);
    std::vector<Vec3> w;
    for (uint32_t i = 0; i < f.count; ++i) w.push_back(c.scope->ToWorld(p[i]));
    faces.push_back(std::move(w));
  }
  return faces;
}

// Vertices welded within a tolerance of the shape's size, and edges between them.
struct Welded {
  std::vector<std::vector<int>> faces;
  size_t vertices = 0;
  std::map<std::pair<int, int>, int> edge_uses;
  // Every edge bounds exactly two faces.
  bool Closed() const {
    return !edge_uses.empty() && std::all_of(edge_uses.begin(), edge_uses.end(), [](auto& e) { return e.second == 2; });
  }
};

Welded Weld(const std::vector<std::vector<Vec3>>& faces, double tol) {
  Welded w;
  std::map<std::array<long long, 3>, int> ids;
  auto key = [&](const Vec3& p) {
    return std::array<long long, 3>{std::llround(p.x / tol), std::llround(p.y / tol), std::llround(p.z / tol)};
  };
  for (const auto& f : faces) {
    std::vector<int> idx;
    for (const Vec3& p : f) {
      auto [it, fresh] = ids.emplace(key(p), static_cast<int>(ids.size()));
      idx.push_back(it->second);
    }
    for (size_t i = 0; i < idx.size(); ++i) {
      int a = idx[i], b = idx[(i + 1) % idx.size()];
      if (a != b) ++w.edge_uses[{std::min(a, b), std::max(a, b)}];
    }
    w.faces.push_back(std::move(idx));
  }
  w.vertices = ids.size();
  return w;
}

double Tolerance(const ShapeBuiltinCtx& c) {
  double s = std::max({c.scope->size.x, c.scope->size.y, c.scope->size.z, 1e-9});
  return 1e-6 * s;
}

// Matches a path against a pattern with `*` (no `/`) and `?`.
bool Glob(const char* p, const char* s) {
  for (; *p; ++p, ++s) {
    if (*p == '*') {
      for (const char* t = s;; ++t) {
        if (Glob(p + 1, t)) return true;
        if (*t == '\0' || *t == '/') return false;
      }
    }
    if (*s == '\0' || (*p != '?' && *p != *s) || (*p == '?' && *s == '/')) return false;
  }
  return *s == '\0';
}

// fileSearch: the project's files matching `pattern` (relative to the root; a
// leading `/Project/` workspace prefix is dropped), sorted, as a string list.
std::string Search(const ShapeBuiltinCtx& c, std::string pattern) {
  const std::string& root = c.program->project_root;
  std::string name = fs::path(root).filename().string();
  if (pattern.rfind("/" + name + "/", 0) == 0) pattern = pattern.substr(name.size() + 2);
  std::vector<std::string> found;
  std::error_code ec;
  fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
  size_t seen = 0;
  for (; !ec && it != end && seen < 100000; it.increment(ec), ++seen) {
    if (!it->is_regular_file(ec)) continue;
    std::string rel = fs::path(it->path()).lexically_relative(root).generic_string();
    if (Glob(pattern.c_str(), rel.c_str()) || Glob(pattern.c_str(), ("assets/" + rel).c_str()) ||
        (rel.rfind("assets/", 0) == 0 && Glob(pattern.c_str(), rel.substr(7).c_str()))) {
      found.push_back(rel);
    }
  }
  std::sort(found.begin(), found.end());
  std::string list;
  for (const std::string& f : found) list += f + ";";
  return list;
}

// The candidates of assetBestSize and its kin: a string list as it is, else
// the files a fileSearch pattern finds.
std::vector<std::string> Candidates(const ShapeBuiltinCtx& c, const std::string& query) {
  std::string list = query.find(';') != std::string::npos || c.program->project_root.empty() ? query : Search(c, query);
  std::vector<std::string> out;
  size_t start = 0;
  while (start < list.size()) {
    size_t end = list.find(';', start);
    if (end == std::string::npos) end = list.size();
    if (end > start) out.push_back(list.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// The scope axes an axes selector names ("xz": 0 and 2), or false.
bool AxesOf(const std::string& text, std::vector<int>& axes) {
  axes.clear();
  for (char ch : text) {
    if (ch < 'x' || ch > 'z' || std::find(axes.begin(), axes.end(), ch - 'x') != axes.end()) return false;
    axes.push_back(ch - 'x');
  }
  return !axes.empty();
}

// How far `size` is from the scope's on `axes`: the sum of |log(size /
// scope)|, or with `ratio` the same after the best uniform scaling (the
// proportions only). Axes where either is flat do not count.
double Misfit(const Vec3& size, const Vec3& scope, const std::vector<int>& axes, bool ratio) {
  std::vector<double> logs;
  for (int k : axes) {
    if (size[k] > 1e-12 && scope[k] > 1e-12) logs.push_back(std::log(size[k] / scope[k]));
  }
  double shift = 0;
  if (ratio && !logs.empty()) {
    // The median minimises the sum of absolute deviations.
    std::vector<double> sorted = logs;
    std::sort(sorted.begin(), sorted.end());
    shift = sorted[sorted.size() / 2];
  }
  double sum = 0;
  for (double l : logs) sum += std::fabs(l - shift);
  return sum;
}

// The candidates ranked best first (ties in list order); those that cannot
// be read are left out.
bool RankCandidates(ir::BuiltinKind b, const Value* a, const ShapeBuiltinCtx& c, std::vector<std::string>& ranked,
                    std::string& error) {
  using B = ir::BuiltinKind;
  const bool images = b == B::ImageBestRatio || b == B::ImageApproxRatio || b == B::ImagesSortRatio;
  const bool ratio = images || b == B::AssetBestRatio || b == B::AssetApproxRatio || b == B::AssetsSortRatio;
  std::vector<int> axes;
  if (!AxesOf(Text(a[1]), axes) || (images && axes.size() != 2)) {
    error = fmt::format("`{}` takes the axes {}, not `{}`", ir::InfoOf(b).name,
                        images ? "xy, xz or yz" : "xy, xz, yz or xyz", Text(a[1]));
    return false;
  }
  std::vector<std::pair<double, size_t>> fits;
  const std::vector<std::string> names = Candidates(c, Text(a[0]));
  for (size_t i = 0; i < names.size(); ++i) {
    Project::Resolved where = ResolveAsset(*c.program, c.file, names[i]);
    if (!where.ok()) continue;
    Vec3 size;
    std::string why;
    if (images) {
      int w = 0, h = 0;
      if (!ImageFileSize(where.path, w, h, why)) continue;
      size[axes[0]] = w;
      size[axes[1]] = h;
    } else {
      std::shared_ptr<const Asset> asset = c.assets ? c.assets->Get(where.path, why) : nullptr;
      if (!asset) continue;
      size = asset->size;
    }
    fits.push_back({Misfit(size, c.scope->size, axes, ratio), i});
  }
  std::stable_sort(fits.begin(), fits.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  ranked.clear();
  for (const auto& f : fits) ranked.push_back(names[f.second]);
  return true;
}

}  // namespace

bool ApplyShapeBuiltin(ir::BuiltinKind b, const Value* a, size_t n, const ShapeBuiltinCtx& c, Value& out,
                       std::string& error) {
  using B = ir::BuiltinKind;
  switch (b) {
    case B::PrintValue:
      if (c.log) c.log->push_back(Text(a[0]));
      out = a[0];
      return true;
    case B::GeometryNFaces:
      out = Value::Float(static_cast<double>(c.geom->faces.size()));
      return true;
    case B::GeometryNVertices:
    case B::GeometryNEdges:
    case B::GeometryBoundaryLength:
    case B::GeometryIsClosedSurface: {
      auto faces = WorldFaces(c);
      Welded w = Weld(faces, Tolerance(c));
      if (b == B::GeometryNVertices) {
        out = Value::Float(static_cast<double>(w.vertices));
      } else if (b == B::GeometryNEdges) {
        out = Value::Float(static_cast<double>(w.edge_uses.size()));
      } else if (b == B::GeometryIsClosedSurface) {
        out = Value::Bool(w.Closed());
      } else {
        double length = 0;
        for (size_t f = 0; f < faces.size(); ++f) {
          const auto& idx = w.faces[f];
          for (size_t i = 0; i < idx.size(); ++i) {
            int p = idx[i], q = idx[(i + 1) % idx.size()];
            if (p != q && w.edge_uses[{std::min(p, q), std::max(p, q)}] == 1) {
              length += geo::Length(faces[f][(i + 1) % idx.size()] - faces[f][i]);
            }
          }
        }
        out = Value::Float(length);
      }
      return true;
    }
    case B::GeometryHeight: {
      auto [low, high] = geo::WorldHeightRange(*c.scope, *c.geom);
      out = Value::Float(high - low);
      return true;
    }
    case B::GeometryVolume: {
      // Divergence theorem over fan triangles; a surface that does not close
      // has no volume.
      auto faces = WorldFaces(c);
      bool closed = Weld(faces, Tolerance(c)).Closed();
      double v = 0;
      for (const auto& f : faces) {
        for (size_t i = 1; i + 1 < f.size(); ++i) v += geo::Dot(f[0], geo::Cross(f[i], f[i + 1])) / 6.0;
      }
      out = Value::Float(closed ? std::fabs(v) : 0.0);
      return true;
    }
    case B::GeometryIsPlanar: {
      double tol = std::cos(std::max(0.0, a[0].num) * kDeg);
      auto faces = WorldFaces(c);
      bool planar = true;
      Vec3 first{};
      for (const auto& f : faces) {
        Vec3 nrm = geo::PolygonNormal(f.data(), static_cast<uint32_t>(f.size()));
        if (geo::Length(nrm) < 0.5) continue;
        if (geo::Length(first) < 0.5) first = nrm;
        planar &= geo::Dot(first, nrm) >= tol - 1e-12;
      }
      out = Value::Bool(planar);
      return true;
    }
    case B::GeometryIsRectangular: {
      double tol = std::max(0.0, a[0].num);
      bool rect = c.geom->faces.size() == 1 && c.geom->faces[0].count == 4;
      if (rect) {
        const Vec3* p = c.geom->FaceVerts(c.geom->faces[0]);
        for (int i = 0; i < 4 && rect; ++i) {
          Vec3 u = geo::Normalized(p[(i + 3) % 4] - p[i]), v = geo::Normalized(p[(i + 1) % 4] - p[i]);
          double angle = std::acos(std::clamp(geo::Dot(u, v), -1.0, 1.0)) / kDeg;
          rect = std::fabs(angle - 90) <= tol + 1e-9;
        }
      }
      out = Value::Bool(rect);
      return true;
    }
    case B::GeometryIsConcave: {
      const geo::Geometry& g = *c.geom;
      out = Value::Bool(std::any_of(g.faces.begin(), g.faces.end(),
                                    [&](const geo::Face& f) { return geo::IsConcave(g.FaceVerts(f), f.count); }));
      return true;
    }
    case B::GeometryAngle: {
      std::string what = Text(a[0]);
      auto faces = WorldFaces(c);
      if (what == "maxSlope") {
        double slope = 0;
        for (const auto& f : faces) {
          Vec3 nrm = geo::PolygonNormal(f.data(), static_cast<uint32_t>(f.size()));
          if (geo::Length(nrm) > 0.5) slope = std::max(slope, std::acos(std::clamp(std::fabs(nrm.y), 0.0, 1.0)) / kDeg);
        }
        out = Value::Float(slope);
        return true;
      }
      if (what == "azimuth" || what == "zenith") {
        Vec3 nrm =
            faces.empty() ? Vec3{0, 1, 0} : geo::PolygonNormal(faces[0].data(), static_cast<uint32_t>(faces[0].size()));
        // North is -z, east +x (CityEngine's world frame).
        double v = what == "zenith" ? std::acos(std::clamp(nrm.y, -1.0, 1.0)) / kDeg
                                    : std::fmod(std::atan2(nrm.x, -nrm.z) / kDeg + 360.0, 360.0);
        out = Value::Float(v);
        return true;
      }
      error = fmt::format("geometry.angle takes maxSlope, azimuth or zenith, not `{}`", what);
      return false;
    }
    case B::GeometryDu:
    case B::GeometryDv: {
      std::string space = Text(a[1]);
      if (space != "unitSpace" && space != "uvSpace") {
        error = fmt::format("{} takes unitSpace or uvSpace, not `{}`",
                            b == B::GeometryDu ? "geometry.du" : "geometry.dv", space);
        return false;
      }
      const Vec3& s = c.scope->size;
      double second = s.y > 1e-9 ? s.y : s.z;
      out = Value::Float(space == "uvSpace" ? 1.0 : b == B::GeometryDu ? s.x : second);
      return true;
    }
    case B::GeometryUMin:
    case B::GeometryVMin:
      out = Value::Float(0);
      return true;
    case B::GeometryUMax:
    case B::GeometryVMax:
      out = Value::Float(1);
      return true;
    case B::FileExists:
      out = Value::Bool(ResolveAsset(*c.program, c.file, Text(a[0])).ok());
      return true;
    case B::ReadStringTable:
    case B::ReadFloatTable: {
      const bool numbers = b == B::ReadFloatTable;
      Project::Resolved where = ResolveAsset(*c.program, c.file, Text(a[0]));
      std::string why;
      std::shared_ptr<const ir::Array> table = where.ok() ? ReadTable(where.path, numbers, why) : nullptr;
      if (!table) {
        error = fmt::format("{}: cannot read `{}`: {}", ir::InfoOf(b).name, Text(a[0]), where.ok() ? why : where.error);
        return false;
      }
      out = Value{numbers ? ir::Type::FloatArray : ir::Type::StringArray, 0, nullptr, std::move(table)};
      return true;
    }
    case B::FileSearch:
    case B::FileRandom: {
      std::string list = c.program->project_root.empty() ? std::string() : Search(c, Text(a[0]));
      if (b == B::FileSearch) {
        out = Value::String(list);
      } else {
        out = Value::String(ir::ListPick(list, c.draw ? c.draw(c.draw_state) : 0.0));
      }
      return true;
    }
    case B::AssetInfo: {
      std::string what = Text(a[1]);
      Project::Resolved where = ResolveAsset(*c.program, c.file, Text(a[0]));
      std::string why;
      std::shared_ptr<const Asset> asset = where.ok() && c.assets ? c.assets->Get(where.path, why) : nullptr;
      if (!asset) {
        std::string message =
            fmt::format("assetInfo: cannot read `{}`: {}", Text(a[0]), where.ok() ? why : where.error);
        if (c.missing_assets_warn && c.warning) {
          *c.warning = message + "; it gives 0 (--missing-assets warn)";
          out = Value::Float(0);
          return true;
        }
        error = message;
        return false;
      }
      if (what == "sx" || what == "sy" || what == "sz") {
        out = Value::Float(asset->size[what[1] - 'x']);
      } else if (what == "tx" || what == "ty" || what == "tz") {
        out = Value::Float(0);
      } else {
        error = fmt::format("assetInfo takes sx, sy, sz, tx, ty or tz, not `{}`", what);
        return false;
      }
      return true;
    }
    case B::AssetBestSize:
    case B::AssetBestRatio:
    case B::AssetApproxSize:
    case B::AssetApproxRatio:
    case B::AssetsSortSize:
    case B::AssetsSortRatio:
    case B::ImageBestRatio:
    case B::ImageApproxRatio:
    case B::ImagesSortRatio: {
      std::vector<std::string> ranked;
      if (!RankCandidates(b, a, c, ranked, error)) return false;
      if (b == B::AssetsSortSize || b == B::AssetsSortRatio || b == B::ImagesSortRatio) {
        std::string list;
        for (const std::string& r : ranked) list += r + ";";
        out = Value::String(list);
        return true;
      }
      size_t pick = 0;
      if (b == B::AssetApproxSize || b == B::AssetApproxRatio || b == B::ImageApproxRatio) {
        // One of the n best: n below 1 counts as 1.
        const double n_best = std::isfinite(a[2].num) ? std::floor(a[2].num) : 1.0;
        const double best = std::clamp(n_best, 1.0, static_cast<double>(std::max<size_t>(ranked.size(), 1)));
        const double draw = c.draw ? c.draw(c.draw_state) : 0.0;
        pick = std::min(static_cast<size_t>(draw * best), static_cast<size_t>(best) - 1);
      }
      out = Value::String(pick < ranked.size() ? ranked[pick] : std::string());
      return true;
    }
    case B::Inside:
    case B::Overlaps:
    case B::Touches:
      out = Value::Bool(false);
      return true;
    case B::MinimumDistance:
      out = Value::Float(1e9);
      return true;
    default:
      error = "unknown built-in";
      return false;
  }
  (void)n;
}

}  // namespace sg
