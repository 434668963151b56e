#include "extractor/city.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <unistd.h>

#include "compiler/check/check.h"
#include "extractor/city_fit.h"
#include "extractor/city_grammar.h"
#include "runtime/compare/compare.h"
#include "runtime/export/export.h"
#include "runtime/geometry/polygons.h"
#include "runtime/interp/derive.h"
#include "runtime/interp/lots_geojson.h"

namespace sg::extract {

namespace fs = std::filesystem;
using nlohmann::json;

const char* CityTypeName(CityType t) {
  switch (t) {
    case CityType::Flat: return "flat";
    case CityType::Shed: return "shed";
    case CityType::Gable: return "gable";
    case CityType::Hip: return "hip";
    case CityType::Pyramid: return "pyramid";
    case CityType::Dormer: return "dormer";
    case CityType::Asset: return "asset";
  }
  return "asset";
}

namespace {

constexpr CityType kProcedural[] = {CityType::Flat, CityType::Shed,    CityType::Gable,
                                    CityType::Hip,  CityType::Pyramid, CityType::Dormer};

// Runs fn(i) for i in [0, n) on `threads` threads.
template <typename Fn>
void ParallelFor(size_t n, int threads, Fn fn) {
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

std::string SafeName(const std::string& id) {
  std::string s;
  for (char c : id) s += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return s.empty() ? std::string("part") : s;
}

// Rounded to a decimal step (0.001, 0.01): dividing by the whole inverse gives
// the double nearest the decimal, which JSON prints short.
double Round(double v, double step) { double k = std::round(1 / step); return std::round(v * k) / k; }

json Ring(const std::vector<geo::Vec3>& footprint, const std::array<double, 3>& o) {
  json ring = json::array();
  for (const geo::Vec3& p : footprint) {
    ring.push_back({Round(p.x + o[0], 0.001), Round(-p.z + o[1], 0.001), Round(p.y + o[2], 0.001)});
  }
  ring.push_back(ring[0]);
  return json::array({ring});
}

// A FeatureCollection in the city's real-world coordinates, one feature per
// line; the origin and reference system as foreign members, so that
// `derive --lots` works in the same local frame as the city was read in.
std::string FeatureCollection(const std::vector<json>& features, const city::City& c) {
  json head = {{"type", "FeatureCollection"}, {"splitgram:origin", {c.origin[0], c.origin[1], c.origin[2]}}};
  if (!c.reference_system.empty()) head["splitgram:referenceSystem"] = c.reference_system;
  std::string text = head.dump();
  text.pop_back();
  text += ",\"features\":[\n";
  for (size_t i = 0; i < features.size(); ++i) text += features[i].dump() + (i + 1 < features.size() ? ",\n" : "\n");
  return text + "]}\n";
}

json Feature(const std::string& id, json props, const std::vector<geo::Vec3>& footprint, const city::City& c) {
  return {{"type", "Feature"},
          {"id", id},
          {"properties", std::move(props)},
          {"geometry", {{"type", "Polygon"}, {"coordinates", Ring(footprint, c.origin)}}}};
}

// lots.geojson: one feature per lot, with the type and measurements city.sg
// reads as attrs.
std::string LotsGeoJson(const CityExtraction& e) {
  std::vector<json> features;
  for (const CityLot& l : e.lots) {
    json props = {{"id", l.id}, {"building", l.building}, {"type", CityTypeName(l.type)}, {"ground", l.ground}};
    if (!l.wall_color.empty()) props["wall_color"] = l.wall_color;
    if (!l.roof_color.empty()) props["roof_color"] = l.roof_color;
    if (l.type == CityType::Asset) {
      props["asset"] = l.asset;
      props["asset_height"] = Round(l.asset_height, 0.001);
    } else {
      props["eave_height"] = Round(l.eave_height, 0.001);
      if (l.type != CityType::Flat) props["roof_pitch"] = Round(l.roof_pitch, 0.01);
      if (l.type == CityType::Gable) props["ridge_edge"] = l.ridge_edge;
      if (l.type == CityType::Shed || l.type == CityType::Dormer) props["shed_edge"] = l.shed_edge;
      if (!l.wall_base.empty()) props["wall_base"] = l.wall_base;
      if (!l.roof_sides.empty()) props["roof_sides"] = l.roof_sides;
      if (l.overhang > 0) props["overhang"] = Round(l.overhang, 0.001);
    }
    json attrs = json::parse(l.attributes, nullptr, false);
    if (attrs.is_object() && !attrs.empty()) props["cityjson"] = attrs;
    features.push_back(Feature(l.id, std::move(props), l.footprint, e.city));
  }
  return FeatureCollection(features, e.city);
}

// footprints.geojson: each building's outline and nothing else, the form a
// district's footprints come in (a cadastre, OpenStreetMap); `derive
// city.sg --lots` on another city's gives that city built from this library.
std::string FootprintsGeoJson(const CityExtraction& e) {
  std::vector<json> features;
  for (const CityFootprint& f : e.footprints) features.push_back(Feature(f.id, {{"id", f.id}}, f.footprint, e.city));
  return FeatureCollection(features, e.city);
}

uint64_t FileBytes(const fs::path& p) {
  std::error_code ec;
  uint64_t n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

// Derives the written library on the written lots and compares each
// building with the input's.
bool Verify(const std::string& dir, const std::vector<Unit>& units, const CityOptions& options, CityExtraction& e,
            std::string& error) {
  DiagnosticEngine diags;
  Compilation c = CompileFile((fs::path(dir) / "city.sg").string(), diags);
  if (c.program == nullptr || diags.has_errors()) {
    error = fmt::format("the library `{}` does not compile", (fs::path(dir) / "city.sg").string());
    return false;
  }
  std::vector<StartShape> starts;
  LotsFrame frame;
  if (!LoadGeoJsonLots((fs::path(dir) / "lots.geojson").string(), *c.program, starts, error, &frame)) return false;
  DeriveOptions o;
  o.threads = options.threads;
  DeriveResult r = Derive(*c.program, starts, o);
  if (!r.ok()) {
    error = fmt::format("deriving the library on its lots failed: {}", r.diagnostics.empty() ? "" : r.diagnostics[0].message);
    return false;
  }
  // The derived triangles of each lot.
  std::vector<std::vector<double>> per_lot(starts.size());
  const Mesh& m = r.mesh;
  const float* p = m.positions.data();
  ForEachInstance(m, [&](const InstanceRange& in) {
    std::vector<double>& tris = per_lot[m.instance_lots[in.instance]];
    for (size_t i = 3 * in.triangle_begin; i < 3 * in.triangle_end; ++i) {
      uint32_t v = m.indices[i];
      tris.insert(tris.end(), {p[3 * v], p[3 * v + 1], p[3 * v + 2]});
    }
  });
  ParallelFor(e.buildings.size(), 1, [&](size_t b) {
    CityBuilding& cb = e.buildings[b];
    std::vector<double> in, out;
    for (size_t p : cb.parts) in.insert(in.end(), units[p].triangles.begin(), units[p].triangles.end());
    for (size_t l : cb.lots) out.insert(out.end(), per_lot[l].begin(), per_lot[l].end());
    Mesh a = MeshOf(in, "Input"), d = MeshOf(out, "Derived");
    CompareOptions co;
    co.samples = options.compare_samples;
    co.threads = options.threads;
    Comparison cmp;
    std::string why;
    if (!CompareMeshes(a, d, co, cmp, why)) {
      cb.hausdorff = cb.chamfer = INFINITY;
      return;
    }
    cb.diagonal = cmp.diagonal;
    cb.chamfer = cmp.chamfer;
    cb.hausdorff = cmp.hausdorff;
  });
  return true;
}

}  // namespace

namespace {

// What the stages of ExtractCity share besides the extraction itself.
struct CityWork {
  std::vector<Unit> units;
  // Each building (by id) in CityExtraction::buildings, and its box.
  std::map<std::string, size_t> building_of;
  std::vector<std::pair<geo::Vec3, geo::Vec3>> boxes;
  // The part each lot of CityExtraction::lots came from.
  std::vector<size_t> unit_of_lot;

  const std::pair<geo::Vec3, geo::Vec3>& BoxOf(const Unit& u) const { return boxes[building_of.at(u.building)]; }
};

// The parts (objects with surfaces) and the buildings they belong to, in the
// order their first part appears, with their boxes.
bool ReadParts(const std::string& path, const CityOptions& options, CityExtraction& e, CityWork& w, std::string& error) {
  if (!city::ReadCityJson(path, e.city, error, options.limits)) return false;
  for (const city::CityObject& o : e.city.objects) {
    if (!o.surfaces.empty()) w.units.push_back(MakeUnit(o, e.city.materials));
  }
  if (w.units.empty()) {
    error = fmt::format("{}: no CityObject has surfaces", path);
    return false;
  }
  for (size_t i = 0; i < w.units.size(); ++i) {
    const Unit& u = w.units[i];
    auto [it, fresh] = w.building_of.emplace(u.building, e.buildings.size());
    if (fresh) {
      CityBuilding b;
      b.id = u.building;
      e.buildings.push_back(b);
      w.boxes.push_back({u.lo, u.hi});
    }
    e.buildings[it->second].parts.push_back(i);
    w.boxes[it->second].first = VMin(w.boxes[it->second].first, u.lo);
    w.boxes[it->second].second = VMax(w.boxes[it->second].second, u.hi);
  }
  return true;
}

// Each building's footprint: the union of its parts that stand on the ground.
void BuildingFootprints(CityExtraction& e, const CityWork& w) {
  for (const CityBuilding& b : e.buildings) {
    double ground = INFINITY;
    for (size_t i : b.parts) ground = std::min(ground, w.units[i].lo.y);
    std::vector<std::vector<geo::Vec2>> outlines;
    for (size_t i : b.parts) {
      if (w.units[i].lo.y <= ground + 0.5 && w.units[i].outline.size() >= 3) outlines.push_back(w.units[i].outline);
    }
    std::vector<geo::Vec2> outer;
    std::vector<std::vector<geo::Vec2>> holes;
    size_t pieces = 0;
    std::string why;
    if (outlines.empty() || !geo::UnionOutline(outlines, 0.01, 0.25, outer, holes, pieces, why)) continue;
    Simplify(outer, 0.05);
    if (outer.size() >= 3) e.footprints.push_back({b.id, FootprintOf(outer, ground)});
  }
}

// The type grammars, compiled once for fitting.
bool CompileTypes(const std::string& out_dir, const std::string& path, std::vector<std::unique_ptr<ir::Program>>& programs,
                  std::string& error) {
  programs.resize(std::size(kProcedural));
  for (CityType t : kProcedural) {
    DiagnosticEngine diags;
    std::string name = std::string(CityTypeName(t)) + ".sg";
    Compilation c = CompileText((fs::path(out_dir) / name).string(), TypeGrammarText(t, TypeDefaults(), path, 0), diags);
    if (c.program == nullptr || diags.has_errors()) {
      error = fmt::format("internal error: the {} type grammar does not compile: {}", CityTypeName(t),
                          diags.diagnostics().empty() ? "" : diags.diagnostics()[0].message);
      return false;
    }
    programs[static_cast<size_t>(t)] = std::move(c.program);
  }
  return true;
}

// Every part's lots, fitted in parallel, in the parts' order; each
// building's lots; which lots stand on their building's ground.
void FitLots(const PartFitter& fitter, const CityOptions& options, CityExtraction& e, CityWork& w) {
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::vector<CityLot>> unit_lots(w.units.size());
  ParallelFor(w.units.size(), threads, [&](size_t i) {
    const auto& box = w.BoxOf(w.units[i]);
    unit_lots[i] = fitter.LotsOf(w.units[i], options.max_hausdorff * geo::Length(box.second - box.first));
  });
  for (size_t i = 0; i < w.units.size(); ++i) {
    for (CityLot& l : unit_lots[i]) {
      e.buildings[w.building_of.at(w.units[i].building)].lots.push_back(e.lots.size());
      w.unit_of_lot.push_back(i);
      l.on_ground = w.units[i].lo.y <= w.BoxOf(w.units[i]).first.y + 0.5;
      e.lots.push_back(std::move(l));
    }
  }
}

// The asset lots not written yet: each part's own mesh, with its materials,
// in its box (the lot is the box's footprint, from the south-west corner).
bool WriteAssets(const fs::path& stage, CityExtraction& e, const CityWork& w, std::string& error) {
  std::set<std::string> taken;
  for (const CityLot& l : e.lots) {
    if (!l.asset.empty()) taken.insert(l.asset);
  }
  for (size_t i = 0; i < e.lots.size(); ++i) {
    CityLot& l = e.lots[i];
    if (l.type != CityType::Asset || !l.asset.empty()) continue;
    const Unit& u = w.units[w.unit_of_lot[i]];
    l.footprint = {{u.lo.x, u.lo.y, u.hi.z}, {u.hi.x, u.lo.y, u.hi.z}, {u.hi.x, u.lo.y, u.lo.z}, {u.lo.x, u.lo.y, u.lo.z}};
    l.asset_height = u.hi.y - u.lo.y;
    // Ids that differ only in characters a file name cannot hold stay apart.
    std::string name = "assets/city/" + SafeName(l.id);
    l.asset = name + ".glb";
    for (int k = 2; !taken.insert(l.asset).second; ++k) l.asset = fmt::format("{}_{}.glb", name, k);
    if (!WriteMesh(MeshOf(u.triangles, "Asset", &u.triangle_material, &e.city.materials), (stage / l.asset).string(),
                   MeshFormat::Glb, error)) {
      return false;
    }
  }
  return true;
}

bool BuildingFails(const CityBuilding& b, const CityOptions& options) {
  return !(b.diagonal > 0 && b.hausdorff <= options.max_hausdorff * b.diagonal);
}

// The buildings the derivation puts beyond the gate go back to one asset lot
// per part; false when there are none to change.
bool AssetsForFailing(const CityOptions& options, CityExtraction& e, CityWork& w) {
  bool any = false;
  for (const CityBuilding& b : e.buildings) {
    for (size_t l : b.lots) any |= BuildingFails(b, options) && e.lots[l].type != CityType::Asset;
  }
  if (!any) return false;
  std::vector<CityLot> lots;
  std::vector<size_t> units_of;
  std::vector<bool> seen(w.units.size(), false);
  for (size_t i = 0; i < e.lots.size(); ++i) {
    size_t u = w.unit_of_lot[i];
    if (!BuildingFails(e.buildings[w.building_of.at(e.lots[i].building)], options)) {
      lots.push_back(e.lots[i]);
      units_of.push_back(u);
      continue;
    }
    if (seen[u]) continue;
    seen[u] = true;
    CityLot a = e.lots[i];
    a.id = w.units[u].object->id;
    a.type = CityType::Asset;
    a.asset.clear();
    a.input_polygons = w.units[u].object->surfaces.size();
    lots.push_back(a);
    units_of.push_back(u);
  }
  e.lots = std::move(lots);
  w.unit_of_lot = std::move(units_of);
  for (CityBuilding& b : e.buildings) b.lots.clear();
  for (size_t i = 0; i < e.lots.size(); ++i) e.buildings[w.building_of.at(e.lots[i].building)].lots.push_back(i);
  return true;
}

// Writes the library into the staging folder, derives it on its lots and
// compares each building; a building beyond the gate keeps its parts as
// assets and the library is written once more. The lots' text, for the
// report's bytes.
bool WriteAndVerify(const fs::path& stage, const std::string& path, const CityOptions& options, CityExtraction& e,
                    CityWork& w, std::string& lots_text, std::string& error) {
  std::error_code ec;
  for (int pass = 0; pass < 2; ++pass) {
    if (!WriteAssets(stage, e, w, error)) return false;
    for (const auto& entry : fs::directory_iterator(stage, ec)) {
      if (entry.path().extension() == ".sg") fs::remove(entry.path(), ec);
    }
    if (!WriteCityLibrary(stage.string(), path, e, error)) return false;
    lots_text = LotsGeoJson(e);
    if (!WriteFileAtomic((stage / "lots.geojson").string(), lots_text, error)) return false;
    if (!Verify(stage.string(), w.units, options, e, error)) return false;
    if (pass == 1 || !AssetsForFailing(options, e, w)) break;
  }
  return true;
}

// The compression and fidelity figures of the written library.
void FillReport(const fs::path& stage, const std::string& lots_text, const CityOptions& options, CityExtraction& e,
                const CityWork& w) {
  CityReport& r = e.report;
  r = CityReport();
  r.buildings = e.buildings.size();
  r.parts = w.units.size();
  r.lots = e.lots.size();
  std::map<std::string, size_t> types;
  for (const CityLot& l : e.lots) {
    ++types[CityTypeName(l.type)];
    if (l.type == CityType::Asset) ++r.asset_parts;
    r.input_polygons += l.input_polygons;
    r.output_polygons += l.type == CityType::Asset ? l.input_polygons : 1;
    if (l.type == CityType::Asset) r.asset_bytes += FileBytes(stage / l.asset);
  }
  r.procedural_parts = r.parts - r.asset_parts;
  r.types.assign(types.begin(), types.end());
  r.input_bytes = e.city.file_bytes;
  r.texture_bytes = e.city.texture_bytes;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(stage, ec)) {
    if (entry.path().extension() == ".sg") r.grammar_bytes += FileBytes(entry.path());
  }
  r.lots_bytes = lots_text.size();
  std::vector<double> ratios;
  for (CityBuilding& b : e.buildings) {
    b.procedural = std::all_of(b.lots.begin(), b.lots.end(), [&](size_t l) { return e.lots[l].type != CityType::Asset; });
    double ratio = b.diagonal > 0 ? b.hausdorff / b.diagonal : INFINITY;
    ratios.push_back(ratio);
    if (ratio <= options.max_hausdorff) ++r.buildings_within;
    r.max_chamfer_ratio = std::max(r.max_chamfer_ratio, b.diagonal > 0 ? b.chamfer / b.diagonal : INFINITY);
  }
  std::sort(ratios.begin(), ratios.end());
  r.worst_hausdorff_ratio = ratios.empty() ? 0 : ratios.back();
  r.median_hausdorff_ratio = ratios.empty() ? 0 : ratios[ratios.size() / 2];
}

// Moves the staged library into DIR: the files, then the assets folder (an
// earlier city's is replaced).
bool Publish(const fs::path& stage, const std::string& out_dir, std::string& error) {
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(stage, ec)) {
    if (entry.is_regular_file()) files.push_back(entry.path().filename());
  }
  for (const fs::path& f : files) {
    fs::rename(stage / f, fs::path(out_dir) / f, ec);
    if (ec) {
      error = fmt::format("cannot move `{}` into `{}`: {}", f.string(), out_dir, ec.message());
      return false;
    }
  }
  fs::remove_all(fs::path(out_dir) / "assets" / "city", ec);
  fs::create_directories(fs::path(out_dir) / "assets", ec);
  fs::rename(stage / "assets" / "city", fs::path(out_dir) / "assets" / "city", ec);
  if (ec) {
    error = fmt::format("cannot move the assets into `{}`: {}", out_dir, ec.message());
    return false;
  }
  return true;
}

}  // namespace

bool ExtractCity(const std::string& path, const std::string& out_dir, const CityOptions& options, CityExtraction& e,
                 std::string& error) {
  auto t0 = std::chrono::steady_clock::now();
  CityWork w;
  if (!ReadParts(path, options, e, w, error)) return false;
  BuildingFootprints(e, w);
  std::vector<std::unique_ptr<ir::Program>> programs;
  if (!CompileTypes(out_dir, path, programs, error)) return false;
  FitLots(PartFitter(std::move(programs)), options, e, w);
  // Everything is written into a staging folder inside DIR, checked there,
  // and moved into DIR only when complete; a DIR made here and not finished
  // is removed again.
  std::error_code ec;
  const bool made = !fs::exists(out_dir, ec);
  const fs::path stage = fs::path(out_dir) / fmt::format(".city.partial-{}", ::getpid());
  fs::remove_all(stage, ec);
  fs::create_directories(stage / "assets" / "city", ec);
  if (ec) {
    error = fmt::format("cannot create `{}`: {}", (stage / "assets" / "city").string(), ec.message());
    return false;
  }
  struct Cleanup {
    fs::path stage, dir;
    bool done = false;
    ~Cleanup() {
      std::error_code ignore;
      fs::remove_all(stage, ignore);
      if (!done && !dir.empty()) fs::remove_all(dir, ignore);
    }
  } cleanup{stage, made ? fs::path(out_dir) : fs::path()};
  std::string lots_text;
  if (!WriteAndVerify(stage, path, options, e, w, lots_text, error)) return false;
  FillReport(stage, lots_text, options, e, w);
  e.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WriteFileAtomic((stage / "report.json").string(), CityReportJson(e), error) ||
      !WriteFileAtomic((stage / "footprints.geojson").string(), FootprintsGeoJson(e), error) ||
      !Publish(stage, out_dir, error)) {
    return false;
  }
  cleanup.done = true;
  return true;
}

namespace {

// How far (x, z) lies outside a polygon in the x-z plane: 0 inside (even-odd).
double OutsideDistance(const std::vector<geo::Vec3>& poly, double x, double z) {
  bool inside = false;
  double best = INFINITY;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const geo::Vec3 &a = poly[i], &b = poly[j];
    if ((a.z > z) != (b.z > z) && x < (b.x - a.x) * (z - a.z) / (b.z - a.z) + a.x) inside = !inside;
    best = std::min(best, PointSegment({x, z}, {a.x, a.z}, {b.x, b.z}));
  }
  return inside ? 0 : best;
}

}  // namespace

bool DeriveCity(const std::string& library, const std::string& lots_geojson, int threads, CityDerivation& out,
                std::string& error) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(library, diags);
  if (c.program == nullptr || diags.has_errors()) {
    error = fmt::format("`{}` does not compile", library);
    return false;
  }
  std::vector<StartShape> starts;
  if (!LoadGeoJsonLots(lots_geojson, *c.program, starts, error)) return false;
  DeriveOptions o;
  o.threads = threads;
  auto t0 = std::chrono::steady_clock::now();
  DeriveResult r = Derive(*c.program, starts, o);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok()) {
    error = fmt::format("deriving `{}` on `{}` failed: {}", library, lots_geojson,
                        r.diagnostics.empty() ? "" : r.diagnostics[0].message);
    return false;
  }
  out.lots = starts.size();
  out.triangles = r.mesh.triangle_count();
  out.outside.assign(starts.size(), 0.0);
  const Mesh& m = r.mesh;
  const float* p = m.positions.data();
  ForEachInstance(m, [&](const InstanceRange& in) {
    uint32_t lot = m.instance_lots[in.instance];
    for (uint32_t v = in.vertex_begin; v < in.vertex_end; ++v) {
      out.outside[lot] = std::max(out.outside[lot], OutsideDistance(starts[lot].footprint, p[3 * v], p[3 * v + 2]));
    }
  });
  out.mesh = std::move(r.mesh);
  return true;
}

std::string CityReportJson(const CityExtraction& e) {
  const CityReport& r = e.report;
  json types = json::object();
  for (const auto& [n, k] : r.types) types[n] = k;
  json buildings = json::array();
  for (const CityBuilding& b : e.buildings) {
    buildings.push_back({{"id", b.id},
                         {"parts", b.parts.size()},
                         {"lots", b.lots.size()},
                         {"procedural", b.procedural},
                         {"diagonal", b.diagonal},
                         {"chamfer", b.chamfer},
                         {"hausdorff", b.hausdorff},
                         {"hausdorff_ratio", b.diagonal > 0 ? b.hausdorff / b.diagonal : 0.0}});
  }
  // Why each part became what it is: how near its best massing (one lot) and
  // its roof planes (one lot each) came, against the limit.
  json lots = json::array();
  auto finite = [](double v) { return std::isfinite(v) ? json(Round(v, 0.001)) : json(nullptr); };
  for (const CityLot& l : e.lots) {
    lots.push_back({{"id", l.id},
                    {"building", l.building},
                    {"type", CityTypeName(l.type)},
                    {"input_polygons", l.input_polygons},
                    {"massing_distance", finite(l.massing_distance)},
                    {"planes_distance", finite(l.planes_distance)},
                    {"limit", finite(l.limit)}});
  }
  json doc = {
      {"buildings", r.buildings},
      {"parts", r.parts},
      {"lots", r.lots},
      {"procedural_parts", r.procedural_parts},
      {"asset_parts", r.asset_parts},
      {"types", types},
      {"compression",
       {{"input_polygons", r.input_polygons},
        {"output_polygons", r.output_polygons},
        {"polygon_reduction", r.polygon_reduction()},
        {"input_bytes", r.input_bytes},
        {"texture_bytes", r.texture_bytes},
        {"grammar_bytes", r.grammar_bytes},
        {"lots_bytes", r.lots_bytes},
        {"asset_bytes", r.asset_bytes},
        {"byte_reduction", r.byte_reduction()}}},
      {"fidelity",
       {{"buildings_within", r.buildings_within},
        {"worst_hausdorff_ratio", r.worst_hausdorff_ratio},
        {"median_hausdorff_ratio", r.median_hausdorff_ratio},
        {"max_chamfer_ratio", r.max_chamfer_ratio}}},
      {"seconds", r.seconds},
      {"per_building", buildings},
      {"per_lot", lots}};
  return doc.dump(1) + "\n";
}

}  // namespace sg::extract
