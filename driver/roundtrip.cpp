#include "driver/roundtrip.h"

#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "compiler/check/check.h"
#include "extractor/city.h"
#include "runtime/city/cityjson.h"
#include "runtime/compare/cloud_compare.h"
#include "runtime/export/export.h"
#include "runtime/geometry/union_find.h"
#include "runtime/interp/assets.h"
#include "runtime/render/render.h"

namespace sg {

namespace fs = std::filesystem;

namespace {

constexpr int kExitOk = 0, kExitFailed = 1, kExitUsage = 2;

// A flag's value: a number, or with `%` a fraction of the diagonal (or, for
// the F-score, of 1).
struct Amount {
  bool given = false;
  double value = 0;
  bool relative = false;
  std::string text;
  double Of(double whole) const { return relative ? value * whole : value; }
};

bool ParseAmount(const std::string& flag, const std::string& text, Amount& out, std::string& error) {
  out = Amount();
  if (text.empty()) return true;
  std::string t = text;
  out.relative = t.back() == '%';
  if (out.relative) t.pop_back();
  char* end = nullptr;
  double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || !std::isfinite(v) || v < 0) {
    error = fmt::format("{} `{}` is not a number or a percentage of the diagonal", flag, text);
    return false;
  }
  out.given = true;
  out.value = out.relative ? v / 100.0 : v;
  out.text = text;
  return true;
}

// --tau into CompareOptions: a percentage is resolved against A's diagonal
// inside CompareMeshes, which takes it as a negative fraction.
bool ApplyTau(const std::string& text, CompareOptions& o, std::string& error) {
  Amount tau;
  if (!ParseAmount("--tau", text, tau, error)) return false;
  if (tau.given) o.tau = tau.relative ? -tau.value : tau.value;
  return true;
}

std::string Pct(double v, double diag) { return diag > 0 ? fmt::format("{:.4f}%", 100.0 * v / diag) : "-"; }

// Which of the meshes are not closed, for the IoU line.
std::string ClosedNote(const Comparison& c) {
  std::string s;
  if (!c.closed_a.closed) s += fmt::format("A is not closed ({} open edges)", c.closed_a.open_edges);
  if (!c.closed_b.closed) s += fmt::format("{}B is not closed ({} open edges)", s.empty() ? "" : ", ", c.closed_b.open_edges);
  return s;
}

std::string Table(const Comparison& c) {
  std::string s;
  s += fmt::format("{:<22} {:>12} {:>12} {:>12} {:>12}\n", "", "A to B", "B to A", "both", "of diagonal");
  s += fmt::format("{:<22} {:>12.6g} {:>12.6g} {:>12.6g} {:>12}\n", "mean (Chamfer)", c.a_to_b.mean, c.b_to_a.mean, c.chamfer,
                   Pct(c.chamfer, c.diagonal));
  s += fmt::format("{:<22} {:>12.6g} {:>12.6g} {:>12.6g} {:>12}\n", "max (Hausdorff)", c.a_to_b.max, c.b_to_a.max, c.hausdorff,
                   Pct(c.hausdorff, c.diagonal));
  s += fmt::format("{:<22} {:>12.6g} {:>12.6g} {:>12.6g} {:>12}\n", "95th percentile", c.a_to_b.p95, c.b_to_a.p95, c.p95,
                   Pct(c.p95, c.diagonal));
  s += fmt::format("{:<22} {:>12.6g} {:>12.6g} {:>12.6g} {:>12}\n", "99th percentile", c.a_to_b.p99, c.b_to_a.p99, c.p99,
                   Pct(c.p99, c.diagonal));
  s += fmt::format("{:<22} {:>12.4f} {:>12.4f} {:>12.4f}   (recall, precision, F at tau = {:.6g} = {})\n",
                   "within tau", c.recall, c.precision, c.fscore, c.tau, Pct(c.tau, c.diagonal));
  s += fmt::format("{:<22} {:>12.4f} {:>12.4f} {:>12.4f}\n", "normal consistency", c.a_to_b.normal, c.b_to_a.normal,
                   c.normal_consistency);
  if (c.has_iou) {
    s += fmt::format("{:<22} {:>12.6g} {:>12.6g} {:>12.4f}   (volumes; IoU ± {:.4f}, {} points{})\n", "volume IoU",
                     c.volume_a, c.volume_b, c.iou, c.iou_error, c.volume_samples,
                     c.closed_a.closed && c.closed_b.closed ? "" : "; approximate: a mesh is not closed");
  } else if (c.closed_a.open_edges + c.closed_b.open_edges > 0) {
    s += fmt::format("{:<22} not computed: {} (--iou always computes it anyway)\n", "volume IoU", ClosedNote(c));
  }
  if (c.has_color) {
    s += fmt::format("{:<22} {:>12} {:>12.4f} {:>12}   (B's samples with A's colour at the nearest point, ΔE <= {:g}; "
                     "mean ΔE {:.3g}, 95th percentile {:.3g}; {:.4f} of them by a coincident surface of A)\n",
                     "colour", "", c.color_within, "", c.color_max_delta_e, c.color_mean_delta_e, c.color_p95_delta_e,
                     c.color_coincident);
  }
  s += fmt::format("diagonal of A {:.6g}; {} samples per mesh; {} and {} triangles\n", c.diagonal, c.samples, c.triangles_a,
                   c.triangles_b);
  return s;
}

nlohmann::ordered_json WorstPartsJson(const std::vector<PartDeviation>& parts) {
  nlohmann::ordered_json j = nlohmann::json::array();
  for (const PartDeviation& p : parts) {
    j.push_back({{"name", p.name}, {"distance", p.distance}, {"where", p.where}, {"center", p.center}, {"triangles", p.triangles}});
  }
  return j;
}

nlohmann::ordered_json Json(const Comparison& c) {
  auto side = [](const OneSided& o) {
    nlohmann::ordered_json j;
    j["mean"] = o.mean;
    j["max"] = o.max;
    j["p95"] = o.p95;
    j["p99"] = o.p99;
    j["within_tau"] = o.within;
    j["normal_consistency"] = o.normal;
    return j;
  };
  nlohmann::ordered_json j;
  j["diagonal"] = c.diagonal;
  j["samples"] = c.samples;
  j["tau"] = c.tau;
  j["chamfer"] = c.chamfer;
  j["hausdorff"] = c.hausdorff;
  j["p95"] = c.p95;
  j["p99"] = c.p99;
  j["precision"] = c.precision;
  j["recall"] = c.recall;
  j["fscore"] = c.fscore;
  j["normal_consistency"] = c.normal_consistency;
  double d = c.diagonal > 0 ? c.diagonal : 1;
  j["relative"] = {{"chamfer", c.chamfer / d}, {"hausdorff", c.hausdorff / d}, {"p95", c.p95 / d},
                   {"p99", c.p99 / d},         {"tau", c.tau / d}};
  j["a_to_b"] = side(c.a_to_b);
  j["b_to_a"] = side(c.b_to_a);
  j["triangles_a"] = c.triangles_a;
  j["triangles_b"] = c.triangles_b;
  if (c.has_color) {
    j["color"] = {{"within", c.color_within},
                  {"max_delta_e", c.color_max_delta_e},
                  {"mean_delta_e", c.color_mean_delta_e},
                  {"p95_delta_e", c.color_p95_delta_e},
                  {"coincident", c.color_coincident}};
  }
  j["closed_a"] = c.closed_a.closed;
  j["closed_b"] = c.closed_b.closed;
  j["worst_parts_a"] = WorstPartsJson(c.worst_a);
  j["worst_parts_b"] = WorstPartsJson(c.worst_b);
  if (c.has_color) {
    nlohmann::ordered_json parts = nlohmann::json::array();
    for (const Comparison::ColorPart& p : c.worst_color_b) {
      parts.push_back({{"name", p.name}, {"off", p.off}, {"mean_delta_e", p.mean_delta_e}, {"samples", p.samples}});
    }
    j["worst_color_parts_b"] = parts;
  }
  if (c.has_iou) {
    j["iou"] = c.iou;
    j["iou_error"] = c.iou_error;
    j["volume_a"] = c.volume_a;
    j["volume_b"] = c.volume_b;
    j["volume_samples"] = c.volume_samples;
  }
  return j;
}

constexpr int kHeatBins = 8;

// Bin b of the heat scale: blue (0) through green to red (kHeatBins - 1).
std::array<float, 3> HeatColor(int b) {
  float t = static_cast<float>(b) / (kHeatBins - 1);
  return {t, 0.25f * (1 - std::fabs(2 * t - 1)) + 0.15f, 1 - t};
}

// `a`'s triangles coloured by their distance to the other mesh: kHeatBins
// bins from blue (0) to red (at or beyond `scale`), as materials named
// `<prefix>distance_<bin>`, so both the renderer and the mesh writers show
// it; moved by `shift` along x.
void AddHeat(const Mesh& a, const std::vector<double>& dist, double scale, const std::string& prefix, double shift, Mesh& m) {
  const uint32_t first = static_cast<uint32_t>(m.groups.size());
  for (int b = 0; b < kHeatBins; ++b) {
    MeshMaterial mat;
    mat.color = HeatColor(b);
    mat.name = fmt::format("{}distance_{}", prefix, b);
    m.materials.push_back(mat);
    m.symbols.push_back(MeshSymbol{mat.name, "", "", 0});
    m.symbol_instances.push_back(0);
    m.groups.push_back(MeshGroup{first + static_cast<uint32_t>(b), first + static_cast<uint32_t>(b)});
  }
  for (size_t t = 0; t < a.triangle_count(); ++t) {
    int bin = scale > 0 ? std::min(kHeatBins - 1, static_cast<int>(dist[t] / scale * (kHeatBins - 1) + 0.5)) : 0;
    uint32_t base = static_cast<uint32_t>(m.vertex_count());
    float p[3][3];
    for (int k = 0; k < 3; ++k) {
      uint32_t v = a.indices[3 * t + k];
      for (int j = 0; j < 3; ++j) p[k][j] = a.positions[3 * v + j];
      p[k][0] += static_cast<float>(shift);
    }
    float e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    float e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k) {
      m.positions.insert(m.positions.end(), {p[k][0], p[k][1], p[k][2]});
      m.normals.insert(m.normals.end(), {l > 0 ? n[0] / l : 0, l > 0 ? n[1] / l : 1, l > 0 ? n[2] / l : 0});
      m.indices.push_back(base + static_cast<uint32_t>(k));
    }
    m.triangle_group.push_back(first + static_cast<uint32_t>(bin));
    ++m.symbol_instances[first + static_cast<size_t>(bin)];
  }
}

// Min x, y, z, max x, y, z of the vertices of both meshes.
std::array<double, 6> JointBox(const Mesh& a, const Mesh& b) {
  std::array<double, 6> box{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
  for (const Mesh* m : {&a, &b}) {
    for (size_t i = 0; i < m->positions.size(); ++i) {
      box[i % 3] = std::min<double>(box[i % 3], m->positions[i]);
      box[3 + i % 3] = std::max<double>(box[3 + i % 3], m->positions[i]);
    }
  }
  return box;
}

// The two pictures side by side over a colour bar of the scale's bins
// (blue 0 to red `scale` and beyond), divided by a grey column.
Image SideBySide(const Image& left, const Image& right) {
  constexpr int kGap = 6, kBar = 14;
  Image out;
  out.width = left.width + kGap + right.width;
  out.height = std::max(left.height, right.height) + kBar;
  out.rgb.assign(static_cast<size_t>(out.width) * out.height * 3, 255);
  auto put = [&](int x, int y, const uint8_t* c) { std::copy(c, c + 3, &out.rgb[(static_cast<size_t>(y) * out.width + x) * 3]); };
  const uint8_t grey[3] = {160, 160, 160};
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < left.width && y < left.height; ++x) put(x, y, &left.rgb[(static_cast<size_t>(y) * left.width + x) * 3]);
    for (int x = 0; x < kGap; ++x) put(left.width + x, y, grey);
    for (int x = 0; x < right.width && y < right.height; ++x) {
      put(left.width + kGap + x, y, &right.rgb[(static_cast<size_t>(y) * right.width + x) * 3]);
    }
  }
  for (int x = 0; x < out.width; ++x) {
    std::array<float, 3> c = HeatColor(std::min(kHeatBins - 1, x * kHeatBins / out.width));
    const uint8_t rgb[3] = {static_cast<uint8_t>(255 * c[0]), static_cast<uint8_t>(255 * c[1]), static_cast<uint8_t>(255 * c[2])};
    for (int y = out.height - kBar + 2; y < out.height; ++y) put(x, y, rgb);
  }
  return out;
}

double HeatScale(const Comparison& c) { return std::max({c.a_to_b.p99, c.b_to_a.p99, c.tau}); }

bool WriteHeatmap(const Mesh& a, const Mesh& b, const Comparison& c, const std::string& path, std::string& error) {
  // Both directions on one scale: A's triangles by their distance to B
  // (parts of the input the derived model misses) and B's by their distance
  // to A (parts it adds or misplaces).
  const double scale = HeatScale(c);
  std::vector<double> ab = TriangleDistances(a, b), ba = TriangleDistances(b, a);
  const std::array<double, 6> box = JointBox(a, b);
  if (fs::path(path).extension() == ".png") {
    Mesh heat_a, heat_b;
    AddHeat(a, ab, scale, "", 0, heat_a);
    AddHeat(b, ba, scale, "", 0, heat_b);
    RenderOptions ro;
    ro.view = View::Iso;
    ro.color_by = ColorBy::Material;
    ro.frame = box;
    Image ia, ib;
    if (!Render(heat_a, ro, ia, error) || !Render(heat_b, ro, ib, error)) return false;
    return WritePng(SideBySide(ia, ib), path, error);
  }
  std::optional<MeshFormat> format = FormatFromPath(path);
  if (!format) {
    error = fmt::format("cannot tell the format of `{}`; use .png, .glb, .gltf, .obj or .ply", path);
    return false;
  }
  // One file: A's map where A is, B's beside it along x (materials a_... and b_...).
  Mesh heat;
  AddHeat(a, ab, scale, "a_", 0, heat);
  AddHeat(b, ba, scale, "b_", 1.1 * (box[3] - box[0]) + 1e-3, heat);
  return WriteMesh(heat, path, *format, error);
}

// "; worst parts: Window#3 (derived) 0.52 at (x, y, z), ..." for failure
// messages: up to three parts of each mesh that lie beyond tau.
std::string WorstPartsNote(const Comparison& c) {
  std::string s;
  for (const auto& [parts, side] : {std::pair{&c.worst_a, "model"}, std::pair{&c.worst_b, "derived"}}) {
    for (size_t i = 0; i < std::min<size_t>(parts->size(), 3); ++i) {
      const PartDeviation& p = (*parts)[i];
      if (p.distance <= c.tau) break;
      s += fmt::format("{}{} ({}) {:.4g} at ({:.4g}, {:.4g}, {:.4g})", s.empty() ? "; worst parts: " : ", ", p.name, side,
                       p.distance, p.where[0], p.where[1], p.where[2]);
    }
  }
  return s;
}

std::string FormatWorstParts(const Comparison& c) {
  std::string s;
  auto list = [&](const std::vector<PartDeviation>& parts, const char* title) {
    if (parts.empty()) return;
    s += fmt::format("{}\n", title);
    for (const PartDeviation& p : parts) {
      s += fmt::format("  {:<28} {:>12.6g} {:>10}  at ({:.4g}, {:.4g}, {:.4g}), part centre ({:.4g}, {:.4g}, {:.4g}), {} triangles\n",
                       p.name, p.distance, Pct(p.distance, c.diagonal), p.where[0], p.where[1], p.where[2], p.center[0],
                       p.center[1], p.center[2], p.triangles);
    }
  };
  list(c.worst_a, "parts of A farthest from B (distance, of diagonal, where):");
  list(c.worst_b, "parts of B farthest from A (distance, of diagonal, where):");
  if (!c.worst_color_b.empty()) {
    s += fmt::format("parts of B most off A's colour (share of their samples beyond ΔE {:g}, mean ΔE):\n", c.color_max_delta_e);
    for (const Comparison::ColorPart& p : c.worst_color_b) {
      s += fmt::format("  {:<28} {:>9.1f}% {:>10.3g}  of {} samples\n", p.name, 100 * p.off, p.mean_delta_e, p.samples);
    }
  }
  return s;
}

struct Footprint {
  uint64_t bytes = 0;
  uint64_t triangles = 0;
  size_t files = 0;
};

// Bytes of a grammar and the assets it inserts, and the triangles stored in them.
bool GrammarFootprint(const std::string& grammar, Footprint& f, std::string& error) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(grammar, diags);
  if (c.program == nullptr || diags.has_errors()) {
    error = fmt::format("`{}` does not compile", grammar);
    return false;
  }
  std::error_code ec;
  f.bytes = fs::file_size(grammar, ec);
  f.files = 1;
  std::vector<std::string> paths = ConstantAssetPaths(*c.program);
  std::vector<IndexedMesh> meshes;
  std::vector<std::string> errors;
  std::vector<bool> ok = LoadIndexedMeshes(paths, meshes, errors);
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!ok[i]) continue;
    f.bytes += fs::file_size(paths[i], ec);
    fs::path mtl = fs::path(paths[i]).replace_extension(".mtl");
    if (fs::exists(mtl)) f.bytes += fs::file_size(mtl, ec);
    ++f.files;
    for (size_t k = 0; k < meshes[i].face_first.size(); ++k) f.triangles += meshes[i].FaceSize(k) - 2;
  }
  return true;
}

}  // namespace

std::string EscapeMarkup(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += ch;
    }
  }
  return o;
}

namespace {

struct Check {
  std::string metric;
  double value = 0, limit = 0;
  bool at_most = true;  // value <= limit passes; else value >= limit
  std::string shown_limit;
  bool pass() const { return at_most ? value <= limit : value >= limit; }
};

// Patterns of a discovery as (label name, dims, counts), for idempotence.
// A grammar in the massing form has its repeats in its splits, which its
// values (repetitions, nonterminals) count: its signature is the form and
// the roof operation.
std::vector<std::string> PatternSignature(const extract::Extraction& e) {
  std::vector<std::string> out;
  if (e.massing_kept) {
    out.push_back(fmt::format("massing, {} roof", extract::RoofName(e.massing.roof)));
    return out;
  }
  for (int l : extract::ReachableLabels(e.discovery)) {
    for (const extract::Pattern& p : e.discovery.rules[static_cast<size_t>(l)].patterns) {
      out.push_back(fmt::format("{}x{}{}", p.count[0], p.count[1], p.yaw_step != 0 ? " turning" : ""));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

bool MeshFromFile(const std::string& path, const DeriveLimits& limits, Mesh& mesh, std::string& error) {
  IndexedMesh m;
  if (!LoadIndexedMesh(path, m, error, limits.mesh())) return false;
  // Parts: the faces of one node that share a vertex (equal by index or by
  // position), each a group named after the node's last path element, so
  // compare can say which part of the file lies away from the other mesh.
  UnionFind pieces(m.positions.size());
  std::map<std::array<double, 3>, uint32_t> at;
  for (uint32_t v = 0; v < m.positions.size(); ++v) {
    auto [it, fresh] = at.emplace(std::array<double, 3>{m.positions[v].x, m.positions[v].y, m.positions[v].z}, v);
    if (!fresh) pieces.Unite(it->second, v);
  }
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    for (uint32_t i = 1; i < m.FaceSize(f); ++i) pieces.Unite(m.face_indices[m.face_first[f]], m.face_indices[m.face_first[f] + i]);
  }
  // The file's materials, then the default one for faces the file gives none.
  mesh.materials = m.materials;
  const uint32_t no_material = static_cast<uint32_t>(mesh.materials.size());
  mesh.materials.push_back({});
  auto material_of = [&](size_t f) {
    uint32_t k = f < m.face_material.size() ? m.face_material[f] : IndexedMesh::kNoMaterial;
    return k < no_material ? k : no_material;
  };
  std::map<std::string, uint32_t> symbol_of;
  std::map<std::array<uint32_t, 3>, uint32_t> group_of;  // (node, piece, material) -> group
  auto group = [&](size_t f) {
    uint32_t node = m.face_part[f];
    uint32_t piece = pieces.Find(m.face_indices[m.face_first[f]]);
    auto [it, fresh] =
        group_of.emplace(std::array<uint32_t, 3>{node, piece, material_of(f)}, static_cast<uint32_t>(mesh.groups.size()));
    if (fresh) {
      std::string name = m.part_names[node];
      name = name.substr(name.find_last_of('/') == std::string::npos ? 0 : name.find_last_of('/') + 1);
      if (name.empty()) name = "mesh";
      auto [sym, new_symbol] = symbol_of.emplace(name, static_cast<uint32_t>(mesh.symbols.size()));
      if (new_symbol) {
        mesh.symbols.push_back({name, "", path, 0});
        mesh.symbol_instances.push_back(0);
      }
      ++mesh.symbol_instances[sym->second];
      mesh.groups.push_back({sym->second, material_of(f)});
    }
    return it->second;
  };
  std::vector<geo::Vec3> p;
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    uint32_t n = m.FaceSize(f);
    p.clear();
    for (uint32_t i = 0; i < n; ++i) p.push_back(m.positions[m.face_indices[m.face_first[f] + i]]);
    geo::Vec3 normal = geo::PolygonNormal(p.data(), n);
    uint32_t g = group(f);
    uint32_t base = static_cast<uint32_t>(mesh.vertex_count());
    for (uint32_t i = 0; i < n; ++i) {
      mesh.positions.insert(mesh.positions.end(), {static_cast<float>(p[i].x), static_cast<float>(p[i].y), static_cast<float>(p[i].z)});
      mesh.normals.insert(mesh.normals.end(), {static_cast<float>(normal.x), static_cast<float>(normal.y), static_cast<float>(normal.z)});
      if (!m.corner_uv.empty()) {
        mesh.uvs.insert(mesh.uvs.end(), {m.corner_uv[2 * (m.face_first[f] + i)], m.corner_uv[2 * (m.face_first[f] + i) + 1]});
      }
    }
    for (uint32_t i = 1; i + 1 < n; ++i) {
      mesh.indices.insert(mesh.indices.end(), {base, base + i, base + i + 1});
      mesh.triangle_group.push_back(g);
    }
  }
  if (mesh.groups.empty()) {  // no faces: still one group, as before
    mesh.symbols.push_back({"mesh", "", path, 0});
    mesh.symbol_instances.push_back(0);
    mesh.groups.push_back({0, no_material});
  }
  return true;
}

bool LoadComparable(const std::string& path, const DeriveLimits& limits, Mesh& mesh, std::string& error) {
  std::string ext = fs::path(path).extension().string();
  if (ext == ".sg" || ext == ".cga") {
    extract::GrammarValues g;
    DeriveResult r;
    if (!extract::EvaluateFile(path, g, error, &r)) return false;
    mesh = std::move(r.mesh);
    return true;
  }
  return MeshFromFile(path, limits, mesh, error);
}

int RunCompare(const CompareArgs& a, std::ostream& out, std::ostream& err) {
  Mesh ma, mb;
  std::string error;
  if (!a.heatmap.empty() && fs::path(a.heatmap).extension() != ".png" && !FormatFromPath(a.heatmap)) {
    err << fmt::format("splitgram compare: error: cannot tell the format of `{}`; use .png, .glb, .gltf, .obj or .ply\n",
                       a.heatmap);
    return kExitUsage;
  }
  // A grammar that does not check or derive is exit 1, as for derive; an unreadable file is 2.
  auto grammar = [](const std::string& p) {
    std::string ext = fs::path(p).extension().string();
    return (ext == ".sg" || ext == ".cga") && fs::exists(p);
  };
  // Point clouds (PLY without faces, PCD, XYZ, PTS) on either side.
  points::PointCloud ca, cb;
  bool cloud_a = fs::exists(a.a) && points::IsPointCloudFile(a.a), cloud_b = fs::exists(a.b) && points::IsPointCloudFile(a.b);
  for (const auto& [path, cloud, is] : {std::tuple<const std::string&, points::PointCloud&, bool>{a.a, ca, cloud_a},
                                        {a.b, cb, cloud_b}}) {
    if (is && !points::ReadPointCloud(path, cloud, error)) {
      err << fmt::format("splitgram compare: error: {}\n", error);
      return kExitUsage;
    }
  }
  for (const auto& [path, mesh, is] : {std::tuple<const std::string&, Mesh&, bool>{a.a, ma, cloud_a}, {a.b, mb, cloud_b}}) {
    if (is) continue;
    if (!LoadComparable(path, a.limits, mesh, error)) {
      err << fmt::format("splitgram compare: error: cannot read `{}`: {}{}", path, error,
                         !error.empty() && error.back() == '\n' ? "" : "\n");
      return grammar(path) ? kExitFailed : kExitUsage;
    }
  }
  CompareOptions o = a.options;
  if (!ApplyTau(a.tau, o, error)) {
    err << "splitgram compare: error: " << error << "\n";
    return kExitUsage;
  }
  Comparison c;
  if (cloud_a || cloud_b) {
    if (!a.heatmap.empty() || o.color || o.volume != CompareOptions::Volume::Off) {
      err << "splitgram compare: error: --heatmap, --color and --iou take two meshes, not a point cloud\n";
      return kExitUsage;
    }
    Comparable sa{cloud_a ? &ca : nullptr, cloud_a ? nullptr : &ma}, sb{cloud_b ? &cb : nullptr, cloud_b ? nullptr : &mb};
    if (!CompareClouds(sa, sb, o, c, error)) {
      err << "splitgram compare: error: " << error << "\n";
      return kExitUsage;
    }
  } else if (!CompareMeshes(ma, mb, o, c, error)) {
    err << "splitgram compare: error: " << error << "\n";
    return kExitUsage;
  }
  if (a.json) {
    out << Json(c).dump() << "\n";
  } else {
    out << fmt::format("A = {}\nB = {}\n", a.a, a.b) << Table(c) << FormatWorstParts(c);
  }
  if (!a.heatmap.empty()) {
    if (!WriteHeatmap(ma, mb, c, a.heatmap, error)) {
      err << "splitgram compare: error: " << error << "\n";
      return kExitUsage;
    }
    err << "wrote " << a.heatmap << " (left A coloured by its distance to B, right B by its distance to A; blue 0 to red "
        << HeatScale(c) << " and beyond)\n";
  }
  return kExitOk;
}

namespace {

// A temporary folder for a round trip's grammar when the user gave no `-o`,
// removed at the end.
struct ScratchDir {
  fs::path path;
  ScratchDir() = default;
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

// Where the grammar goes: `given`, else (when one is `needed`) a scratch folder.
std::string OutputDir(const std::string& given, bool needed, ScratchDir& scratch) {
  if (!given.empty() || !needed) return given;
  scratch.path = fs::temp_directory_path() / fmt::format("splitgram-roundtrip-{}", ::getpid());
  return scratch.path.string();
}

// The triangles a city library stores: its assets' and, for each procedural
// lot, its footprint's (a polygon of n corners is n - 2 triangles).
uint64_t StoredTriangles(const extract::CityExtraction& e, const std::string& dir) {
  uint64_t stored = 0;
  for (const extract::CityLot& l : e.lots) {
    stored += l.type == extract::CityType::Asset ? 0 : l.footprint.size() - 2;
  }
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(dir) / "assets" / "city", ec)) {
    IndexedMesh m;
    std::string error;
    if (entry.path().extension() != ".glb" || !LoadIndexedMesh(entry.path().string(), m, error)) continue;
    for (size_t f = 0; f < m.face_first.size(); ++f) stored += m.FaceSize(f) - 2;
  }
  return stored;
}

// `roundtrip CITY.city.json`: the city's library extracted (extractor/city.h),
// derived on its lots and compared with the city as a whole; the report adds
// each building's own Hausdorff and the city's compression in the keys a
// model's round trip uses (stored triangles: the assets' and the lots'
// footprints', as polygons of n corners are n - 2 triangles).
int RoundtripCity(const RoundtripArgs& a, std::ostream& out, std::ostream& err) {
  std::string error;
  auto fail = [&](const std::string& why) {
    err << "splitgram roundtrip: error: " << why << "\n";
    return kExitUsage;
  };
  Amount max_chamfer, max_hausdorff;
  if (!ParseAmount("--max-chamfer", a.max_chamfer, max_chamfer, error) ||
      !ParseAmount("--max-hausdorff", a.max_hausdorff, max_hausdorff, error)) {
    return fail(error);
  }
  ScratchDir scratch;
  std::string dir = OutputDir(a.out_dir, true, scratch);
  std::error_code ec;
  fs::create_directories(dir, ec);
  extract::CityExtraction e;
  extract::CityOptions o;
  o.limits = {a.limits.max_mesh_bytes, a.limits.max_mesh_vertices};
  if (!extract::ExtractCity(a.model, dir, o, e, error)) return fail(error);
  extract::CityDerivation d;
  if (!extract::DeriveCity((fs::path(dir) / "city.sg").string(), (fs::path(dir) / "lots.geojson").string(), 0, d, error)) {
    return fail(error);
  }
  Mesh input;
  if (!LoadComparable(a.model, a.limits, input, error)) return fail(fmt::format("cannot read `{}`: {}", a.model, error));
  Comparison c;
  if (!CompareMeshes(input, d.mesh, a.options, c, error)) return fail(error);
  const extract::CityReport& r = e.report;
  uint64_t stored = StoredTriangles(e, dir), out_bytes = r.grammar_bytes + r.lots_bytes + r.asset_bytes;
  std::vector<Check> checks;
  if (max_chamfer.given) checks.push_back({"chamfer", c.chamfer, max_chamfer.Of(c.diagonal), true, max_chamfer.text});
  if (max_hausdorff.given) checks.push_back({"hausdorff", c.hausdorff, max_hausdorff.Of(c.diagonal), true, max_hausdorff.text});
  // Every building within the extraction's limit of its own diagonal.
  checks.push_back({"buildings_within", static_cast<double>(r.buildings_within), static_cast<double>(r.buildings), false,
                    fmt::format("{} % of each building's diagonal", 100 * o.max_hausdorff)});
  bool pass = std::all_of(checks.begin(), checks.end(), [](const Check& ch) { return ch.pass(); });
  uint64_t in_bytes = r.input_bytes + r.texture_bytes;
  if (a.json) {
    nlohmann::ordered_json j;
    j["model"] = a.model;
    j["grammar"] = (fs::path(dir) / "city.sg").string();
    j["metrics"] = Json(c);
    j["compression"] = {{"input_bytes", in_bytes},
                        {"grammar_bytes", out_bytes},
                        {"bytes_ratio", in_bytes ? static_cast<double>(out_bytes) / static_cast<double>(in_bytes) : 0},
                        {"input_triangles", c.triangles_a},
                        {"stored_triangles", stored},
                        {"triangles_ratio", c.triangles_a ? static_cast<double>(stored) / static_cast<double>(c.triangles_a) : 0},
                        {"input_polygons", r.input_polygons},
                        {"stored_polygons", r.output_polygons},
                        {"polygons_ratio", r.input_polygons ? 1 - r.polygon_reduction() : 0}};
    j["city"] = nlohmann::json::parse(extract::CityReportJson(e));
    nlohmann::ordered_json th = nlohmann::json::array();
    for (const Check& ch : checks) {
      th.push_back({{"metric", ch.metric}, {"value", ch.value}, {"limit", ch.limit}, {"given", ch.shown_limit}, {"pass", ch.pass()}});
    }
    j["thresholds"] = th;
    j["pass"] = pass;
    out << j.dump() << "\n";
  } else {
    out << fmt::format("A = {} (the city)\nB = {} on its lots (derived)\n", a.model, (fs::path(dir) / "city.sg").string())
        << Table(c) << FormatWorstParts(c);
    out << fmt::format("buildings: {} of {} within {} % of their own diagonal (worst {:.3f} %, median {:.3f} %)\n",
                       r.buildings_within, r.buildings, 100 * o.max_hausdorff, 100 * r.worst_hausdorff_ratio,
                       100 * r.median_hausdorff_ratio);
    out << fmt::format("compression: {} polygons to {} ({:.1f} % fewer), {} bytes to {} ({:.1f} % fewer), stored triangles "
                       "{} against {}\n",
                       r.input_polygons, r.output_polygons, 100 * r.polygon_reduction(), in_bytes, out_bytes,
                       100 * r.byte_reduction(), stored, c.triangles_a);
    for (const Check& ch : checks) {
      out << fmt::format("{} {}: {:.6g} {} {:.6g} (given {})\n", ch.pass() ? "PASS" : "FAIL", ch.metric, ch.value,
                         ch.at_most ? (ch.pass() ? "<=" : ">") : (ch.pass() ? ">=" : "<"), ch.limit, ch.shown_limit);
    }
  }
  return pass ? kExitOk : kExitFailed;
}

}  // namespace

int RunRoundtrip(const RoundtripArgs& args, std::ostream& out, std::ostream& err) {
  std::error_code dir_ec;
  if (!args.manifest.empty() || args.models.size() != 1 || fs::is_directory(args.models[0], dir_ec) ||
      !args.summary_md.empty() || !args.artifacts.empty() || !args.baseline.empty()) {
    return RunRoundtripLibrary(args, out, err);
  }
  RoundtripArgs a = args;
  a.model = args.models[0];
  std::string error;
  auto fail = [&](const std::string& why) {
    err << "splitgram roundtrip: error: " << why << "\n";
    return kExitUsage;
  };
  if (!fs::exists(a.model)) return fail(fmt::format("cannot read `{}`: no such file", a.model));
  if (city::LooksLikeCityJson(a.model)) return RoundtripCity(a, out, err);
  if (!a.heatmap.empty() && fs::path(a.heatmap).extension() != ".png" && !FormatFromPath(a.heatmap)) {
    return fail(fmt::format("cannot tell the format of `{}`; use .png, .glb, .gltf, .obj or .ply", a.heatmap));
  }
  extract::ExtractOptions eo;
  eo.load.up = a.up;
  eo.load.limits = a.limits.mesh();
  for (const std::string& p : a.params) {
    if (!eo.params.Set(p, error)) return fail("--param " + error);
  }
  // Thresholds are parsed before any work, so a typo fails fast.
  Amount max_chamfer, max_hausdorff, min_fscore, min_iou, min_color;
  CompareOptions co = a.options;
  if (!ParseAmount("--min-color", a.min_color, min_color, error)) return fail(error);
  if (min_color.given) co.color = true;
  if (!ParseAmount("--max-chamfer", a.max_chamfer, max_chamfer, error) ||
      !ParseAmount("--max-hausdorff", a.max_hausdorff, max_hausdorff, error) ||
      !ParseAmount("--min-fscore", a.min_fscore, min_fscore, error) ||
      !ParseAmount("--min-iou", a.min_iou, min_iou, error) || !ApplyTau(a.tau, co, error)) {
    return fail(error);
  }
  // A gate on the IoU measures it whether or not the meshes are closed (the
  // table says when it is approximate).
  if (min_iou.given) co.volume = CompareOptions::Volume::Always;
  ScratchDir scratch;
  std::string out_dir = OutputDir(a.out_dir, a.grammar.empty(), scratch);
  std::string grammar = a.grammar;
  extract::Extraction first;
  if (grammar.empty()) {
    if (!extract::Extract(a.model, out_dir, eo, first, error)) return fail(error);
    for (const extract::StageTime& s : first.stages) err << fmt::format("{:<9} {:>7.3f} s  {}\n", s.stage, s.seconds, s.summary);
    grammar = (fs::path(out_dir) / (extract::GrammarStem(a.model) + ".sg")).string();
  } else if (!fs::exists(grammar)) {
    return fail(fmt::format("cannot read `{}`: no such file", grammar));
  }
  // Check and derive the grammar (as `splitgram check` and `derive` would).
  extract::GrammarValues values;
  DeriveResult derived;
  if (!extract::EvaluateFile(grammar, values, error, &derived)) {
    err << "splitgram roundtrip: error: the grammar does not check and derive:\n" << error;
    if (!error.empty() && error.back() != '\n') err << "\n";
    return kExitFailed;
  }
  Mesh input;
  if (!LoadComparable(a.model, a.limits, input, error)) return fail(fmt::format("cannot read `{}`: {}", a.model, error));
  Comparison c;
  if (!CompareMeshes(input, derived.mesh, co, c, error)) return fail(error);

  Footprint fp;
  if (!GrammarFootprint(grammar, fp, error)) return fail(error);
  std::error_code ec;
  uint64_t input_bytes = fs::file_size(a.model, ec);
  // Thresholds.
  std::vector<Check> checks;
  auto add = [&](const std::string& metric, const Amount& limit, double value, bool at_most, double whole) {
    if (limit.given) checks.push_back({metric, value, limit.Of(whole), at_most, limit.text});
  };
  add("chamfer", max_chamfer, c.chamfer, true, c.diagonal);
  add("hausdorff", max_hausdorff, c.hausdorff, true, c.diagonal);
  add("fscore", min_fscore, c.fscore, false, 1.0);
  add("iou", min_iou, c.iou, false, 1.0);
  add("color", min_color, c.color_within, false, 1.0);
  // Idempotence: extracting the derived mesh gives the same grammar values and patterns.
  std::string idempotence;
  bool idempotent = true;
  if (a.check_idempotent) {
    fs::path again_dir = fs::temp_directory_path() / fmt::format("splitgram-idempotent-{}", ::getpid());
    fs::create_directories(again_dir, ec);
    std::string again_mesh = (again_dir / "derived.glb").string();
    extract::Extraction second;
    // One node per terminal instance, as the original model kept its parts
    // apart: touching copies of a terminal must not weld into one part.
    ExportOptions instances;
    instances.instance_nodes = true;
    if (!WriteMesh(derived.mesh, again_mesh, MeshFormat::Glb, error, instances)) return fail(error);
    // The derived mesh is in the model's coordinates, so it is read with the
    // model's up axis (not the .glb's y-up default): a z-up OFF read y-up
    // would turn every part and change the instance tree.
    extract::ExtractOptions again = eo;
    // The same form as the first extraction: a model the massing did not
    // derive is checked in the placement form (its derivation, being the
    // placement form's, may well have a massing of its own).
    again.massing = eo.massing && first.massing_kept;
    // And over the same kind of footprint (a rectangle's derivation may have a polygon of its own).
    if (first.massing_kept) again.footprints = first.massing.footprint;
    extract::UpAxis up = extract::UpAxis::Y;
    if (!extract::ResolveUp(a.model, a.up, up, error)) return fail(error);
    again.load.up = up == extract::UpAxis::Z ? "z" : "y";
    if (!extract::Extract(again_mesh, (again_dir / "out").string(), again, second, error)) return fail(error);
    // Against the first extraction's values and patterns; for --grammar, against the grammar's values.
    const extract::GrammarValues& g1 = a.grammar.empty() ? first.values : values;
    const extract::GrammarValues& g2 = second.values;
    std::vector<std::string> p2 = PatternSignature(second);
    std::vector<std::string> p1 = a.grammar.empty() ? PatternSignature(first) : p2;
    idempotent = g1.alphabet == g2.alphabet && g1.nonterminals == g2.nonterminals && g1.components == g2.components &&
                 std::fabs(g1.repetitions - g2.repetitions) < 1e-9 && p1 == p2;
    idempotence = fmt::format("idempotence: first Γ ({}), again Γ ({}); {} and {} patterns: {}", extract::FormatValues(g1),
                              extract::FormatValues(g2), p1.size(), p2.size(), idempotent ? "same" : "DIFFERENT");
    fs::remove_all(again_dir, ec);
  }
  bool pass = idempotent;
  for (const Check& ch : checks) pass &= ch.pass();
  if (!a.heatmap.empty() && (!pass || !a.heatmap_if_failing) && !WriteHeatmap(input, derived.mesh, c, a.heatmap, error)) {
    return fail(error);
  }
  double diag = c.diagonal;
  if (a.json) {
    nlohmann::ordered_json j;
    j["model"] = a.model;
    j["grammar"] = grammar;
    j["metrics"] = Json(c);
    j["grammar_values"] = nlohmann::json::parse(extract::ValuesJson(values));
    j["compression"] = {{"input_bytes", input_bytes},
                        {"grammar_bytes", fp.bytes},
                        {"bytes_ratio", input_bytes ? static_cast<double>(fp.bytes) / static_cast<double>(input_bytes) : 0},
                        {"input_triangles", c.triangles_a},
                        {"stored_triangles", fp.triangles},
                        {"triangles_ratio", c.triangles_a ? static_cast<double>(fp.triangles) / static_cast<double>(c.triangles_a) : 0}};
    nlohmann::ordered_json th = nlohmann::json::array();
    for (const Check& ch : checks) {
      th.push_back({{"metric", ch.metric}, {"value", ch.value}, {"limit", ch.limit}, {"given", ch.shown_limit}, {"pass", ch.pass()}});
    }
    j["thresholds"] = th;
    if (a.check_idempotent) j["idempotent"] = idempotent;
    j["pass"] = pass;
    out << j.dump() << "\n";
  } else {
    out << fmt::format("A = {} (the model)\nB = {} (derived)\n", a.model, grammar) << Table(c) << FormatWorstParts(c);
    out << fmt::format("grammar values: {}\n", extract::FormatValues(values));
    out << fmt::format("compression: grammar and {} asset files {} bytes against {} bytes of input ({:.3f}); "
                       "stored triangles {} against {} ({:.3f})\n",
                       fp.files - 1, fp.bytes, input_bytes,
                       input_bytes ? static_cast<double>(fp.bytes) / static_cast<double>(input_bytes) : 0, fp.triangles,
                       c.triangles_a, c.triangles_a ? static_cast<double>(fp.triangles) / static_cast<double>(c.triangles_a) : 0);
    if (!idempotence.empty()) out << idempotence << "\n";
    for (const Check& ch : checks) {
      std::string rel = ch.metric == "fscore" || ch.metric == "iou" || ch.metric == "color" ? "" : fmt::format(" ({} of the diagonal)", Pct(ch.value, diag));
      out << fmt::format("{} {}: {:.6g}{} {} {:.6g} (given {})\n", ch.pass() ? "PASS" : "FAIL", ch.metric, ch.value, rel,
                         ch.at_most ? (ch.pass() ? "<=" : ">") : (ch.pass() ? ">=" : "<"), ch.limit, ch.shown_limit);
    }
  }
  for (const Check& ch : checks) {
    if (!ch.pass()) {
      err << fmt::format("splitgram roundtrip: {} {:.6g} {} the limit {:.6g} ({}){}\n", ch.metric, ch.value,
                         ch.at_most ? "is over" : "is under", ch.limit, ch.shown_limit, WorstPartsNote(c));
    }
  }
  if (!idempotent) err << "splitgram roundtrip: extracting the derived model does not give the same grammar values and patterns\n";
  if (!a.junit.empty()) {
    std::string name = fs::path(a.model).filename().string();
    size_t failures = 0;
    std::string cases;
    for (const Check& ch : checks) {
      cases += fmt::format("  <testcase classname=\"roundtrip.{}\" name=\"{}\" time=\"0\">", EscapeMarkup(name), ch.metric);
      if (!ch.pass()) {
        ++failures;
        cases += fmt::format("<failure message=\"{} {:.6g} against the limit {:.6g} ({}){}\"/>", ch.metric, ch.value, ch.limit,
                             EscapeMarkup(ch.shown_limit), EscapeMarkup(WorstPartsNote(c)));
      }
      cases += "</testcase>\n";
    }
    if (a.check_idempotent) {
      cases += fmt::format("  <testcase classname=\"roundtrip.{}\" name=\"idempotence\" time=\"0\">", EscapeMarkup(name));
      if (!idempotent) {
        ++failures;
        cases += fmt::format("<failure message=\"{}\"/>", EscapeMarkup(idempotence));
      }
      cases += "</testcase>\n";
    }
    size_t tests = checks.size() + (a.check_idempotent ? 1 : 0);
    std::string xml = fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"splitgram roundtrip {}\" tests=\"{}\" failures=\"{}\">\n"
        "  <properties><property name=\"chamfer\" value=\"{}\"/><property name=\"hausdorff\" value=\"{}\"/>"
        "<property name=\"fscore\" value=\"{}\"/><property name=\"diagonal\" value=\"{}\"/></properties>\n{}</testsuite>\n",
        EscapeMarkup(name), tests, failures, c.chamfer, c.hausdorff, c.fscore, c.diagonal, cases);
    if (!WriteFileAtomic(a.junit, xml, error)) return fail(error);
  }
  return pass ? kExitOk : kExitFailed;
}

}  // namespace sg
