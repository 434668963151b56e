#include "runtime/interp/lots_geojson.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "compiler/check/check.h"

namespace sg {

namespace {

// The origin lots are derived around (LotsFrame::origin).
std::array<double, 3> LotsOrigin(const nlohmann::json& doc, const std::vector<nlohmann::json>& features) {
  const char* key = "splitgram:origin";
  if (doc.contains(key) && doc[key].is_array() && doc[key].size() == 3 && doc[key][0].is_number() &&
      doc[key][1].is_number() && doc[key][2].is_number()) {
    return {doc[key][0].get<double>(), doc[key][1].get<double>(), doc[key][2].get<double>()};
  }
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY};
  double largest = 0;
  auto visit = [&](const nlohmann::json& c) {
    if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number()) return;
    for (size_t k = 0; k < 3 && k < c.size(); ++k) {
      if (!c[k].is_number()) continue;
      double v = c[k].get<double>();
      if (!std::isfinite(v)) continue;
      lo[k] = std::min(lo[k], v);
      largest = std::max(largest, std::fabs(v));
    }
  };
  for (const auto& f : features) {
    if (!f.contains("geometry") || !f["geometry"].is_object() || !f["geometry"].contains("coordinates")) continue;
    const auto& g = f["geometry"]["coordinates"];
    bool multi = f["geometry"].value("type", "") == "MultiPolygon";
    if (!g.is_array()) continue;
    for (const auto& a : g) {
      if (!a.is_array()) continue;
      for (const auto& b : a) {
        if (!multi) {
          visit(b);
          continue;
        }
        if (!b.is_array()) continue;
        for (const auto& c : b) visit(c);
      }
    }
  }
  if (largest <= 1e5) return {0, 0, 0};
  return {std::floor(lo[0]), std::floor(lo[1]), std::isfinite(lo[2]) ? std::floor(lo[2]) : 0.0};
}

}  // namespace

bool LoadGeoJsonLots(const std::string& path, const ir::Program& program, std::vector<StartShape>& out,
                     std::string& error, LotsFrame* frame) {
  std::string text;
  if (!ReadFile(path, text, error, 512ull << 20)) {
    error = fmt::format("cannot read `{}`: {}", path, error);
    return false;
  }
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) {
    error = fmt::format("`{}` is not valid JSON", path);
    return false;
  }
  std::vector<nlohmann::json> features;
  if (doc.value("type", "") == "FeatureCollection" && doc.contains("features") && doc["features"].is_array()) {
    features = doc["features"].get<std::vector<nlohmann::json>>();
  } else if (doc.value("type", "") == "Feature") {
    features.push_back(doc);
  } else {
    error = fmt::format("`{}` is not a GeoJSON FeatureCollection or Feature", path);
    return false;
  }
  const std::array<double, 3> origin = LotsOrigin(doc, features);
  if (frame != nullptr) {
    frame->origin = origin;
    if (doc.contains("splitgram:referenceSystem") && doc["splitgram:referenceSystem"].is_string()) {
      frame->reference_system = doc["splitgram:referenceSystem"].get<std::string>();
    }
  }
  for (size_t fi = 0; fi < features.size(); ++fi) {
    const nlohmann::json& f = features[fi];
    if (!f.contains("geometry") || !f["geometry"].is_object()) continue;
    const nlohmann::json& g = f["geometry"];
    std::string type = g.value("type", "");
    std::vector<nlohmann::json> polygons;
    if (type == "Polygon") {
      polygons.push_back(g["coordinates"]);
    } else if (type == "MultiPolygon") {
      for (const auto& p : g["coordinates"]) polygons.push_back(p);
    } else {
      continue;
    }
    StartShape base;
    if (f.contains("properties") && f["properties"].is_object()) {
      for (auto& [key, val] : f["properties"].items()) {
        int a = program.FindAttr(key);
        if (a < 0 || program.attrs[a].is_const) continue;
        ir::Value v;
        if (val.is_number()) {
          v = ir::Value::Float(val.get<double>());
        } else if (val.is_boolean()) {
          v = ir::Value::Bool(val.get<bool>());
        } else if (val.is_string()) {
          std::string why;
          if (!ParseAttrValue(program.attrs[a], val.get<std::string>(), v, why)) {
            error = fmt::format("`{}` feature {}: {}", path, fi, why);
            return false;
          }
        } else {
          continue;
        }
        base.attrs.emplace_back(key, v);
      }
    }
    for (const auto& poly : polygons) {
      if (!poly.is_array() || poly.empty() || !poly[0].is_array()) {
        error = fmt::format("`{}` feature {}: a polygon has no outer ring", path, fi);
        return false;
      }
      StartShape lot = base;
      double ground = INFINITY;
      for (const auto& c : poly[0]) {
        if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number()) {
          error = fmt::format("`{}` feature {}: a coordinate is not [x, y]", path, fi);
          return false;
        }
        if (c.size() > 2 && c[2].is_number()) ground = std::min(ground, c[2].get<double>() - origin[2]);
        lot.footprint.push_back({c[0].get<double>() - origin[0], 0.0, -(c[1].get<double>() - origin[1])});
      }
      if (std::isfinite(ground)) {
        for (geo::Vec3& p : lot.footprint) p.y = ground;
      }
      if (lot.footprint.size() > 1) {
        const geo::Vec3& a = lot.footprint.front();
        const geo::Vec3& b = lot.footprint.back();
        if (a.x == b.x && a.z == b.z) lot.footprint.pop_back();
      }
      if (lot.footprint.size() < 3) {
        error = fmt::format("`{}` feature {}: a polygon needs at least 3 distinct points", path, fi);
        return false;
      }
      out.push_back(std::move(lot));
      if (frame != nullptr) {
        std::string id = f.contains("id") && (f["id"].is_string() || f["id"].is_number())
                             ? (f["id"].is_string() ? f["id"].get<std::string>() : f["id"].dump())
                             : "";
        if (id.empty() && f.contains("properties") && f["properties"].is_object() && f["properties"].contains("id") &&
            f["properties"]["id"].is_string()) {
          id = f["properties"]["id"].get<std::string>();
        }
        if (id.empty()) id = fmt::format("lot{}", fi);
        if (polygons.size() > 1) id += fmt::format("-{}", &poly - &polygons[0]);
        frame->ids.push_back(id);
        frame->properties.push_back(f.contains("properties") && f["properties"].is_object() ? f["properties"].dump()
                                                                                            : "{}");
      }
    }
  }
  if (out.empty()) {
    error = fmt::format("`{}` has no Polygon or MultiPolygon features", path);
    return false;
  }
  return true;
}

}  // namespace sg
