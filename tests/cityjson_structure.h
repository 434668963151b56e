// Structural checks of a CityJSON 2.0 file, written from the specification
// (https://www.cityjson.org/specs/2.0.1/), for the files splitgram writes:
// Debian has no package with the official schema or a validator (cjval), so
// the tests check what the schema requires of what we write. Independent of
// runtime/city: it reads the file with nlohmann::json only.
#pragma once

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace sg::test {

// Every problem found, one line each (empty: the file passes).
inline std::vector<std::string> CityJsonProblems(const std::string& text) {
  using nlohmann::json;
  std::vector<std::string> out;
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return {"not a JSON object"};
  if (doc.value("type", "") != "CityJSON") out.push_back("`type` is not \"CityJSON\"");
  if (doc.value("version", "") != "2.0") out.push_back("`version` is not \"2.0\"");
  const std::set<std::string> root_keys = {"type", "version", "transform", "CityObjects", "vertices", "metadata",
                                           "appearance", "geometry-templates", "extensions"};
  for (auto& [k, v] : doc.items()) {
    if (!root_keys.count(k) && k.rfind("+", 0) != 0) out.push_back(fmt::format("unknown root member `{}`", k));
  }
  // 2.0 requires a transform with three scale and three translate numbers.
  if (!doc.contains("transform") || !doc["transform"].is_object()) {
    out.push_back("no `transform`");
  } else {
    for (const char* k : {"scale", "translate"}) {
      const json& a = doc["transform"].value(k, json());
      if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number()) {
        out.push_back(fmt::format("`transform.{}` is not three numbers", k));
      }
    }
  }
  if (!doc.contains("vertices") || !doc["vertices"].is_array()) return out.push_back("no `vertices` array"), out;
  const json& vs = doc["vertices"];
  for (size_t i = 0; i < vs.size(); ++i) {
    if (!vs[i].is_array() || vs[i].size() != 3 || !vs[i][0].is_number_integer() || !vs[i][1].is_number_integer() ||
        !vs[i][2].is_number_integer()) {
      out.push_back(fmt::format("vertex {} is not three integers", i));
    }
  }
  std::set<std::vector<int64_t>> unique;
  for (const json& v : vs) {
    if (v.is_array() && v.size() == 3) unique.insert({v[0].get<int64_t>(), v[1].get<int64_t>(), v[2].get<int64_t>()});
  }
  if (unique.size() != vs.size()) out.push_back("duplicate vertices");
  if (!doc.contains("CityObjects") || !doc["CityObjects"].is_object()) return out.push_back("no `CityObjects`"), out;
  const std::set<std::string> types = {"Building", "BuildingPart", "BuildingInstallation"};
  const std::set<std::string> semantics = {"RoofSurface", "GroundSurface", "WallSurface", "ClosureSurface",
                                           "OuterCeilingSurface", "OuterFloorSurface", "Window", "Door"};
  for (auto& [id, o] : doc["CityObjects"].items()) {
    if (!o.is_object() || !types.count(o.value("type", ""))) {
      out.push_back(fmt::format("`{}`: not a building object", id));
      continue;
    }
    if (o.contains("attributes") && !o["attributes"].is_object()) out.push_back(fmt::format("`{}`: attributes", id));
    if (!o.contains("geometry") || !o["geometry"].is_array()) {
      out.push_back(fmt::format("`{}`: no geometry array", id));
      continue;
    }
    for (const json& g : o["geometry"]) {
      if (g.value("type", "") != "MultiSurface") out.push_back(fmt::format("`{}`: geometry is not a MultiSurface", id));
      if (!g.contains("lod") || !g["lod"].is_string()) out.push_back(fmt::format("`{}`: lod is not a string", id));
      const json& b = g.value("boundaries", json());
      if (!b.is_array() || b.empty()) {
        out.push_back(fmt::format("`{}`: no boundaries", id));
        continue;
      }
      for (const json& surface : b) {
        if (!surface.is_array() || surface.empty()) out.push_back(fmt::format("`{}`: a surface has no ring", id));
        for (const json& ring : surface) {
          std::set<int64_t> distinct;
          for (const json& k : ring) {
            if (!k.is_number_integer() || k.get<int64_t>() < 0 || k.get<size_t>() >= vs.size()) {
              out.push_back(fmt::format("`{}`: a vertex index out of range", id));
            } else {
              distinct.insert(k.get<int64_t>());
            }
          }
          if (distinct.size() < 3) out.push_back(fmt::format("`{}`: a ring with fewer than 3 vertices", id));
          if (ring.size() > 1 && ring.front() == ring.back()) out.push_back(fmt::format("`{}`: a closed ring", id));
        }
      }
      if (g.contains("semantics")) {
        const json& s = g["semantics"];
        const json& surfaces = s.value("surfaces", json());
        const json& values = s.value("values", json());
        if (!surfaces.is_array() || !values.is_array() || values.size() != b.size()) {
          out.push_back(fmt::format("`{}`: semantics values do not match the boundaries", id));
          continue;
        }
        for (const json& sf : surfaces) {
          if (!semantics.count(sf.value("type", ""))) out.push_back(fmt::format("`{}`: semantic type", id));
        }
        for (const json& v : values) {
          if (!v.is_null() && (!v.is_number_integer() || v.get<size_t>() >= surfaces.size())) {
            out.push_back(fmt::format("`{}`: a semantic value out of range", id));
          }
        }
      }
    }
  }
  return out;
}

}  // namespace sg::test
