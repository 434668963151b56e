// A derived mesh back into buildings with LoD2 semantics (cityjson.h).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "runtime/city/cityjson.h"

namespace sg::city {

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The role a terminal's name gives, or Unknown.
SurfaceRole RoleOfName(const std::string& name) {
  std::string n = Lower(name);
  if (n.find("roof") != std::string::npos) return SurfaceRole::Roof;
  if (n.find("wall") != std::string::npos || n.find("facade") != std::string::npos) return SurfaceRole::Wall;
  if (n.find("ground") != std::string::npos || n.find("floor") != std::string::npos) return SurfaceRole::Ground;
  return SurfaceRole::Unknown;
}

SurfaceRole RoleOfNormal(const geo::Vec3& n) {
  if (n.y < -0.7) return SurfaceRole::Ground;
  if (std::fabs(n.y) < 0.3) return SurfaceRole::Wall;
  return SurfaceRole::Roof;
}

using Key = std::array<int64_t, 3>;
Key KeyOf(const geo::Vec3& p) {
  return {std::llround(p.x * 1e4), std::llround(p.y * 1e4), std::llround(p.z * 1e4)};
}

// Triangles of one plane as polygons: the boundary edges (those not shared
// with a neighbour running the other way) chained into rings. One ring is
// one polygon; anything else (holes, pinches) stays triangles.
void Polygons(const std::vector<std::array<geo::Vec3, 3>>& tris, SurfaceRole role, std::vector<Surface>& out) {
  std::map<std::pair<Key, Key>, int> count;
  std::map<Key, geo::Vec3> at;
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) {
      Key a = KeyOf(t[k]), b = KeyOf(t[(k + 1) % 3]);
      at[a] = t[k];
      auto back = count.find({b, a});
      if (back != count.end()) {
        if (--back->second == 0) count.erase(back);
      } else {
        ++count[{a, b}];
      }
    }
  }
  std::map<Key, Key> next;
  bool simple = true;
  for (const auto& [e, c] : count) {
    if (c != 1 || !next.emplace(e.first, e.second).second) simple = false;
  }
  if (simple && !next.empty()) {
    std::vector<geo::Vec3> ring;
    Key start = next.begin()->first, k = start;
    do {
      ring.push_back(at[k]);
      auto it = next.find(k);
      if (it == next.end()) break;
      k = it->second;
    } while (k != start && ring.size() <= next.size());
    if (k == start && ring.size() == next.size()) {
      Surface s;
      s.rings.push_back(std::move(ring));
      s.role = role;
      out.push_back(std::move(s));
      return;
    }
  }
  for (const auto& t : tris) {
    Surface s;
    s.rings.push_back({t[0], t[1], t[2]});
    s.role = role;
    out.push_back(std::move(s));
  }
}

}  // namespace

std::vector<OutBuilding> BuildingsFromMesh(const Mesh& mesh, size_t lots, const std::vector<std::string>& ids,
                                           const std::vector<std::string>& attributes) {
  // Lots that share an id are one building (the pieces of a stepped block).
  std::vector<OutBuilding> out;
  std::vector<size_t> building_of(lots);
  std::map<std::string, size_t> by_id;
  for (size_t l = 0; l < lots; ++l) {
    std::string id = l < ids.size() ? ids[l] : fmt::format("lot{}", l);
    auto [it, fresh] = by_id.emplace(id, out.size());
    if (fresh) {
      out.emplace_back();
      out.back().id = id;
      if (l < attributes.size()) out.back().attributes = attributes[l];
    }
    building_of[l] = it->second;
  }
  const float* pos = mesh.positions.data();
  auto vert = [&](uint32_t v) { return geo::Vec3{pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]}; };
  ForEachInstance(mesh, [&](const InstanceRange& in) {
    if (in.instance >= mesh.instance_lots.size()) return;
    uint32_t lot = mesh.instance_lots[in.instance];
    // Triangles of this instance, grouped by role and plane.
    std::map<std::tuple<int, Key, int64_t>, std::vector<std::array<geo::Vec3, 3>>> planes;
    for (size_t t = in.triangle_begin; t < in.triangle_end; ++t) {
      std::array<geo::Vec3, 3> tri{vert(mesh.indices[3 * t]), vert(mesh.indices[3 * t + 1]), vert(mesh.indices[3 * t + 2])};
      geo::Vec3 n = geo::Cross(tri[1] - tri[0], tri[2] - tri[0]);
      if (geo::Length(n) < 1e-12) continue;
      n = geo::Normalized(n);
      const MeshGroup& g = mesh.groups[mesh.triangle_group[t]];
      SurfaceRole role = RoleOfName(mesh.symbols[g.symbol].name);
      if (role == SurfaceRole::Unknown) role = RoleOfNormal(n);
      Key nk{std::llround(n.x * 1e3), std::llround(n.y * 1e3), std::llround(n.z * 1e3)};
      int64_t d = std::llround(geo::Dot(n, tri[0]) * 1e3);
      planes[{static_cast<int>(role), nk, d}].push_back(tri);
    }
    if (lot >= lots) return;
    for (const auto& [key, tris] : planes) {
      Polygons(tris, static_cast<SurfaceRole>(std::get<0>(key)), out[building_of[lot]].surfaces);
    }
  });
  return out;
}

}  // namespace sg::city
