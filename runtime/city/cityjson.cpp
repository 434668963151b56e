#include "runtime/city/cityjson.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "compiler/check/check.h"
#include "runtime/export/export.h"
#include "runtime/geometry/polygons.h"

namespace sg::city {

using nlohmann::json;

SurfaceRole RoleOf(const std::string& t) {
  if (t.empty()) return SurfaceRole::Unknown;
  if (t == "RoofSurface") return SurfaceRole::Roof;
  if (t == "WallSurface") return SurfaceRole::Wall;
  if (t == "GroundSurface") return SurfaceRole::Ground;
  return SurfaceRole::Other;
}

const char* SemanticName(SurfaceRole role) {
  switch (role) {
    case SurfaceRole::Roof: return "RoofSurface";
    case SurfaceRole::Wall: return "WallSurface";
    case SurfaceRole::Ground: return "GroundSurface";
    default: return "";
  }
}

size_t City::polygon_count() const {
  size_t n = 0;
  for (const CityObject& o : objects) n += o.surfaces.size();
  return n;
}

const CityObject* City::Find(const std::string& id) const {
  for (const CityObject& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

bool LooksLikeCityJson(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".json" || ext == ".cityjson";
}

namespace {

// Line and column (1-based) of a byte offset.
std::pair<size_t, size_t> LineColumn(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

// CityJSON nests arrays at most six deep (MultiSolid boundaries in an
// object); a hostile file nested far deeper is refused before parsing.
bool CheckNesting(const std::string& text, const std::string& name, std::string& error) {
  constexpr int kMaxDepth = 64;
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) {
        auto [l, col] = LineColumn(text, i);
        error = fmt::format("{}:{}:{}: nesting deeper than {} levels", name, l, col, kMaxDepth);
        return false;
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

// One surface of a geometry with the entries of the parallel arrays that
// belong to it (semantic index, material index, texture rings), or null.
struct FlatSurface {
  const json* rings;
  const json* semantic;
  const json* material;
  const json* texture;
};

const json* Child(const json* a, size_t i) {
  if (a == nullptr || !a->is_array() || i >= a->size()) return nullptr;
  return &(*a)[i];
}

// boundaries nest `depth` arrays above the surfaces (MultiSurface 0, Solid 1,
// MultiSolid 2); the semantic, material and texture values nest alike.
void Flatten(const json& b, const json* sem, const json* mat, const json* tex, int depth, std::vector<FlatSurface>& out) {
  if (!b.is_array()) return;
  for (size_t i = 0; i < b.size(); ++i) {
    if (depth == 0) {
      out.push_back({&b[i], Child(sem, i), Child(mat, i), Child(tex, i)});
    } else {
      Flatten(b[i], Child(sem, i), Child(mat, i), Child(tex, i), depth - 1, out);
    }
  }
}

double LodValue(const json& g) {
  if (!g.contains("lod")) return 0;
  const json& l = g["lod"];
  if (l.is_number()) return l.get<double>();
  if (l.is_string()) return std::strtod(l.get<std::string>().c_str(), nullptr);
  return 0;
}

std::string LodText(const json& g) {
  if (!g.contains("lod")) return "";
  const json& l = g["lod"];
  if (l.is_string()) return l.get<std::string>();
  if (l.is_number()) return fmt::format("{}", l.get<double>());
  return "";
}

// The first theme's value array (or single value) of a material or texture
// object.
void Theme(const json& g, const char* key, const json*& values, const json*& single) {
  values = nullptr;
  single = nullptr;
  if (!g.contains(key) || !g[key].is_object() || g[key].empty()) return;
  const json& theme = g[key].begin().value();
  if (!theme.is_object()) return;
  if (theme.contains("values")) values = &theme["values"];
  if (theme.contains("value")) single = &theme["value"];
}

class Reader {
 public:
  Reader(const std::string& name, const std::string& dir, City& out, std::string& error, const ReadLimits& limits)
      : name_(name), dir_(dir), out_(out), error_(error), limits_(limits) {}

  bool Read(const json& doc) {
    if (!doc.is_object() || doc.value("type", "") != "CityJSON") {
      return Fail("it is not a CityJSON file (no `\"type\": \"CityJSON\"`)");
    }
    std::string v = doc.contains("version") && doc["version"].is_string() ? doc["version"].get<std::string>() : "";
    if (v.rfind("1.0", 0) != 0 && v.rfind("1.1", 0) != 0 && v.rfind("2.0", 0) != 0) {
      return Fail(fmt::format("CityJSON version `{}` is not one of 1.0, 1.1 and 2.0", v));
    }
    out_.version = v;
    if (doc.contains("metadata") && doc["metadata"].is_object()) {
      const json& m = doc["metadata"];
      if (m.contains("referenceSystem") && m["referenceSystem"].is_string()) {
        out_.reference_system = m["referenceSystem"].get<std::string>();
      }
    }
    if (!Vertices(doc)) return false;
    Appearance(doc);
    if (!doc.contains("CityObjects") || !doc["CityObjects"].is_object()) return Fail("it has no `CityObjects` object");
    for (const auto& [id, o] : doc["CityObjects"].items()) {
      if (!Object(id, o)) return false;
    }
    return true;
  }

 private:
  bool Fail(const std::string& why) {
    error_ = fmt::format("{}: {}", name_, why);
    return false;
  }

  bool Vertices(const json& doc) {
    if (!doc.contains("vertices") || !doc["vertices"].is_array()) return Fail("it has no `vertices` array");
    const json& vs = doc["vertices"];
    if (vs.size() > limits_.max_vertices) {
      return Fail(fmt::format("it has {} vertices, more than the limit of {} (raise it with `--max-mesh-vertices`)",
                              vs.size(), limits_.max_vertices));
    }
    std::array<double, 3> scale{1, 1, 1}, translate{0, 0, 0};
    bool transformed = false;
    if (doc.contains("transform") && doc["transform"].is_object()) {
      const json& t = doc["transform"];
      for (int k = 0; k < 3; ++k) {
        if (!t.contains("scale") || !t["scale"].is_array() || t["scale"].size() != 3 || !t["scale"][k].is_number() ||
            !t.contains("translate") || !t["translate"].is_array() || t["translate"].size() != 3 ||
            !t["translate"][k].is_number()) {
          return Fail("`transform` needs `scale` and `translate`, three numbers each");
        }
        scale[k] = t["scale"][k].get<double>();
        translate[k] = t["translate"][k].get<double>();
      }
      transformed = true;
    }
    raw_.reserve(vs.size());
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY};
    for (size_t i = 0; i < vs.size(); ++i) {
      const json& v = vs[i];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        return Fail(fmt::format("vertex {} is not three numbers", i));
      }
      std::array<double, 3> p;
      for (int k = 0; k < 3; ++k) {
        p[k] = v[k].get<double>() * scale[k] + translate[k];
        if (!std::isfinite(p[k])) return Fail(fmt::format("vertex {} has a coordinate that is not a finite number", i));
        lo[k] = std::min(lo[k], p[k]);
      }
      raw_.push_back(p);
    }
    // The origin: the transform's translation, else the lowest corner (to
    // whole metres), so local coordinates stay small enough for floats.
    if (transformed) {
      out_.origin = translate;
    } else if (!raw_.empty()) {
      out_.origin = {std::floor(lo[0]), std::floor(lo[1]), std::floor(lo[2])};
    }
    local_.reserve(raw_.size());
    for (const auto& p : raw_) {
      local_.push_back({p[0] - out_.origin[0], p[2] - out_.origin[2], -(p[1] - out_.origin[1])});
    }
    return true;
  }

  void Appearance(const json& doc) {
    if (!doc.contains("appearance") || !doc["appearance"].is_object()) return;
    const json& a = doc["appearance"];
    if (a.contains("materials") && a["materials"].is_array()) {
      for (const json& m : a["materials"]) {
        CityMaterial cm;
        if (m.is_object()) {
          cm.name = m.contains("name") && m["name"].is_string() ? m["name"].get<std::string>() : "";
          if (m.contains("diffuseColor") && m["diffuseColor"].is_array() && m["diffuseColor"].size() == 3) {
            for (int k = 0; k < 3; ++k) {
              if (m["diffuseColor"][k].is_number()) {
                cm.diffuse[k] = static_cast<float>(std::clamp(m["diffuseColor"][k].get<double>(), 0.0, 1.0));
              }
            }
          }
        }
        out_.materials.push_back(cm);
      }
    }
    if (a.contains("textures") && a["textures"].is_array()) {
      for (const json& t : a["textures"]) {
        ++out_.textures;
        if (!t.is_object() || !t.contains("image") || !t["image"].is_string()) continue;
        std::filesystem::path p = std::filesystem::path(dir_) / t["image"].get<std::string>();
        std::error_code ec;
        if (std::filesystem::is_regular_file(p, ec)) {
          ++out_.textures_found;
          out_.texture_bytes += std::filesystem::file_size(p, ec);
        }
      }
    }
  }

  bool Object(const std::string& id, const json& o) {
    if (!o.is_object()) return Fail(fmt::format("CityObject `{}` is not an object", id));
    CityObject co;
    co.id = id;
    co.type = o.contains("type") && o["type"].is_string() ? o["type"].get<std::string>() : "";
    for (const char* key : {"parents", "children"}) {
      if (!o.contains(key) || !o[key].is_array()) continue;
      for (const json& p : o[key]) {
        if (p.is_string()) (key[0] == 'p' ? co.parents : co.children).push_back(p.get<std::string>());
      }
    }
    if (o.contains("attributes") && o["attributes"].is_object()) co.attributes = o["attributes"].dump();
    if (o.contains("geometry") && o["geometry"].is_array()) {
      double best = -1;
      for (const json& g : o["geometry"]) {
        if (g.is_object() && g.value("type", "") != "GeometryInstance") best = std::max(best, LodValue(g));
      }
      for (const json& g : o["geometry"]) {
        if (g.is_object() && g.value("type", "") == "GeometryInstance") {
          out_.warnings.push_back(fmt::format("CityObject `{}`: a GeometryInstance (template) is not read", co.id));
          continue;
        }
        if (!g.is_object() || LodValue(g) != best) continue;
        if (!Geometry(co, g)) return false;
        co.lod = LodText(g);
      }
    }
    out_.objects.push_back(std::move(co));
    return true;
  }

  bool Geometry(CityObject& co, const json& g) {
    std::string type = g.value("type", "");
    int depth = type == "MultiSurface" || type == "CompositeSurface" ? 0
                : type == "Solid"                                      ? 1
                : type == "MultiSolid" || type == "CompositeSolid"     ? 2
                                                                       : -1;
    if (depth < 0) {
      out_.warnings.push_back(fmt::format("CityObject `{}`: {} geometry skipped", co.id, type.empty() ? "untyped" : type));
      return true;
    }
    if (!g.contains("boundaries") || !g["boundaries"].is_array()) {
      return Fail(fmt::format("CityObject `{}`: a {} has no `boundaries` array", co.id, type));
    }
    const json* sem_values = nullptr;
    const json* sem_surfaces = nullptr;
    if (g.contains("semantics") && g["semantics"].is_object()) {
      const json& s = g["semantics"];
      if (s.contains("values")) sem_values = &s["values"];
      if (s.contains("surfaces") && s["surfaces"].is_array()) sem_surfaces = &s["surfaces"];
    }
    const json *mat_values, *mat_single, *tex_values, *tex_single;
    Theme(g, "material", mat_values, mat_single);
    Theme(g, "texture", tex_values, tex_single);
    std::vector<FlatSurface> flat;
    Flatten(g["boundaries"], sem_values, mat_values, tex_values, depth, flat);
    for (const FlatSurface& f : flat) {
      Surface s;
      if (!f.rings->is_array()) return Fail(fmt::format("CityObject `{}`: a surface is not an array of rings", co.id));
      for (const json& ring : *f.rings) {
        if (!ring.is_array()) return Fail(fmt::format("CityObject `{}`: a ring is not an array of vertex indices", co.id));
        std::vector<geo::Vec3> pts;
        for (const json& idx : ring) {
          if (!idx.is_number_integer() && !idx.is_number_unsigned()) {
            return Fail(fmt::format("CityObject `{}`: a vertex index is not an integer", co.id));
          }
          int64_t k = idx.get<int64_t>();
          if (k < 0 || static_cast<uint64_t>(k) >= local_.size()) {
            return Fail(fmt::format("CityObject `{}`: vertex index {} is out of range ({} vertices)", co.id, k,
                                    local_.size()));
          }
          pts.push_back(local_[static_cast<size_t>(k)]);
        }
        // CityJSON rings are not closed, but some writers repeat the first point.
        if (pts.size() > 1 && geo::Length(pts.front() - pts.back()) < 1e-9) pts.pop_back();
        s.rings.push_back(std::move(pts));
      }
      if (s.rings.empty() || s.rings[0].size() < 3) {
        ++degenerate_;
        if (degenerate_ == 1) out_.warnings.push_back(fmt::format("CityObject `{}`: a surface with fewer than 3 points skipped", co.id));
        continue;
      }
      if (f.semantic != nullptr && f.semantic->is_number_integer() && sem_surfaces != nullptr) {
        int64_t k = f.semantic->get<int64_t>();
        if (k >= 0 && static_cast<size_t>(k) < sem_surfaces->size() && (*sem_surfaces)[static_cast<size_t>(k)].is_object()) {
          s.semantic = (*sem_surfaces)[static_cast<size_t>(k)].value("type", "");
        }
      }
      s.role = RoleOf(s.semantic);
      const json* m = f.material != nullptr ? f.material : mat_single;
      if (m != nullptr && m->is_number_integer()) {
        int64_t k = m->get<int64_t>();
        if (k >= 0 && static_cast<size_t>(k) < out_.materials.size()) s.material = static_cast<int>(k);
      }
      const json* t = f.texture;
      s.textured = (t != nullptr && t->is_array() && !t->empty() && (*t)[0].is_array() && !(*t)[0].empty() &&
                    !(*t)[0][0].is_null()) ||
                   (tex_single != nullptr && tex_single->is_number());
      co.surfaces.push_back(std::move(s));
    }
    return true;
  }

  const std::string& name_;
  std::string dir_;
  City& out_;
  std::string& error_;
  const ReadLimits& limits_;
  std::vector<std::array<double, 3>> raw_;
  std::vector<geo::Vec3> local_;
  size_t degenerate_ = 0;
};

}  // namespace

bool ParseCityJson(const std::string& text, const std::string& name, const std::string& dir, City& out,
                   std::string& error, const ReadLimits& limits) {
  out = City();
  out.file_bytes = text.size();
  if (!CheckNesting(text, name, error)) return false;
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    auto [l, c] = LineColumn(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    size_t colon = what.rfind(": ");
    error = fmt::format("{}:{}:{}: not valid JSON ({})", name, l, c, colon == std::string::npos ? what : what.substr(colon + 2));
    return false;
  } catch (const json::exception& e) {
    // A number beyond a double's range, for one (out_of_range, without a position).
    error = fmt::format("{}: not valid JSON ({})", name, e.what());
    return false;
  }
  try {
    return Reader(name, dir, out, error, limits).Read(doc);
  } catch (const json::exception& e) {
    // A value of an unexpected type somewhere the checks above did not look.
    error = fmt::format("{}: {}", name, e.what());
    return false;
  }
}

bool ReadCityJson(const std::string& path, City& out, std::string& error, const ReadLimits& limits) {
  std::string text, why;
  if (!ReadFile(path, text, why, limits.max_bytes)) {
    error = fmt::format("cannot read `{}`: {}", path, why);
    return false;
  }
  return ParseCityJson(text, path, std::filesystem::path(path).parent_path().string(), out, error, limits);
}

void TriangulateSurface(const Surface& s, std::vector<geo::Vec3>& tris) {
  const std::vector<geo::Vec3>& outer = s.rings[0];
  geo::Vec3 n = geo::PolygonNormal(outer.data(), static_cast<uint32_t>(outer.size()));
  if (geo::Length(n) < 1e-12) return;
  n = geo::Normalized(n);
  geo::Vec3 u = std::fabs(n.x) < 0.9 ? geo::Vec3{1, 0, 0} : geo::Vec3{0, 1, 0};
  u = geo::Normalized(u - n * geo::Dot(u, n));
  geo::Vec3 v = geo::Cross(n, u);
  auto flat = [&](const std::vector<geo::Vec3>& ring) {
    std::vector<geo::Vec2> out;
    for (const geo::Vec3& p : ring) out.push_back({geo::Dot(p, u), geo::Dot(p, v)});
    return out;
  };
  std::vector<std::vector<geo::Vec2>> holes;
  for (size_t k = 1; k < s.rings.size(); ++k) {
    if (s.rings[k].size() >= 3) holes.push_back(flat(s.rings[k]));
  }
  std::vector<geo::Vec2> points;
  std::vector<uint32_t> idx;
  if (outer.size() == 3 && holes.empty()) {
    tris.insert(tris.end(), outer.begin(), outer.end());
    return;
  }
  if (geo::TriangulatePolygonWithHoles(flat(outer), holes, points, idx)) {
    // points are outer's followed by each hole's (holes of fewer than three
    // points were left out), as `order` is.
    std::vector<geo::Vec3> order(outer.begin(), outer.end());
    for (size_t k = 1; k < s.rings.size(); ++k) {
      if (s.rings[k].size() >= 3) order.insert(order.end(), s.rings[k].begin(), s.rings[k].end());
    }
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      if (idx[t] >= order.size() || idx[t + 1] >= order.size() || idx[t + 2] >= order.size()) continue;
      geo::Vec3 a = order[idx[t]], b = order[idx[t + 1]], c = order[idx[t + 2]];
      // Keep the surface's orientation.
      if (geo::Dot(geo::Cross(b - a, c - a), n) < 0) std::swap(b, c);
      tris.push_back(a);
      tris.push_back(b);
      tris.push_back(c);
    }
    return;
  }
  for (size_t k = 1; k + 1 < outer.size(); ++k) {
    tris.push_back(outer[0]);
    tris.push_back(outer[k]);
    tris.push_back(outer[k + 1]);
  }
}

void ToIndexedMesh(const City& city, IndexedMesh& out) {
  out = IndexedMesh();
  for (const CityMaterial& m : city.materials) {
    MeshMaterial mm;
    mm.color = m.diffuse;
    mm.name = m.name;
    out.materials.push_back(mm);
  }
  std::vector<geo::Vec3> tris;
  for (const CityObject& o : city.objects) {
    if (o.surfaces.empty()) continue;
    uint32_t part = static_cast<uint32_t>(out.part_names.size());
    out.part_names.push_back(o.parents.empty() ? o.type + "/" + o.id : o.parents[0] + "/" + o.id);
    for (const Surface& s : o.surfaces) {
      tris.clear();
      TriangulateSurface(s, tris);
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        out.face_first.push_back(static_cast<uint32_t>(out.face_indices.size()));
        for (int k = 0; k < 3; ++k) {
          out.face_indices.push_back(static_cast<uint32_t>(out.positions.size()));
          out.positions.push_back(tris[t + k]);
        }
        out.face_part.push_back(part);
        out.face_material.push_back(s.material >= 0 ? static_cast<uint32_t>(s.material) : IndexedMesh::kNoMaterial);
      }
    }
  }
}

bool WriteCityJson(const std::string& path, const std::vector<OutBuilding>& buildings,
                   const std::array<double, 3>& origin, const std::string& reference_system, std::string& error) {
  constexpr double kScale = 0.001;
  json vertices = json::array();
  std::map<std::array<int64_t, 3>, size_t> index;
  auto vertex = [&](const geo::Vec3& p) {
    std::array<int64_t, 3> q{std::llround(p.x / kScale), std::llround(-p.z / kScale), std::llround(p.y / kScale)};
    auto [it, fresh] = index.emplace(q, index.size());
    if (fresh) vertices.push_back({q[0], q[1], q[2]});
    return it->second;
  };
  json objects = json::object();
  for (const OutBuilding& b : buildings) {
    json o;
    o["type"] = b.type;
    json attrs = json::parse(b.attributes, nullptr, false);
    if (attrs.is_object() && !attrs.empty()) o["attributes"] = attrs;
    json boundaries = json::array();
    json values = json::array();
    json sem_surfaces = json::array();
    std::map<SurfaceRole, size_t> sem_index;
    for (const Surface& s : b.surfaces) {
      json surface = json::array();
      for (const auto& ring : s.rings) {
        json r = json::array();
        size_t prev = SIZE_MAX;
        for (const geo::Vec3& p : ring) {
          size_t k = vertex(p);
          if (k != prev) r.push_back(k);
          prev = k;
        }
        if (r.size() > 1 && r.front() == r.back()) r.erase(r.size() - 1);
        if (r.size() >= 3) surface.push_back(r);
      }
      if (surface.empty()) continue;
      boundaries.push_back(surface);
      const char* name = SemanticName(s.role);
      if (*name == '\0') {
        values.push_back(nullptr);
        continue;
      }
      auto [it, fresh] = sem_index.emplace(s.role, sem_surfaces.size());
      if (fresh) sem_surfaces.push_back({{"type", name}});
      values.push_back(it->second);
    }
    json geometry = {{"type", "MultiSurface"}, {"lod", "2"}, {"boundaries", boundaries}};
    if (!sem_surfaces.empty()) geometry["semantics"] = {{"surfaces", sem_surfaces}, {"values", values}};
    o["geometry"] = json::array({geometry});
    objects[b.id] = o;
  }
  json doc;
  doc["type"] = "CityJSON";
  doc["version"] = "2.0";
  doc["transform"] = {{"scale", {kScale, kScale, kScale}}, {"translate", {origin[0], origin[1], origin[2]}}};
  if (!reference_system.empty()) doc["metadata"] = {{"referenceSystem", reference_system}};
  doc["CityObjects"] = objects;
  doc["vertices"] = vertices;
  return WriteFileAtomic(path, doc.dump() + "\n", error);
}

}  // namespace sg::city
