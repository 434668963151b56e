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
#include <thread>
#include <unistd.h>

#include "compiler/check/check.h"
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

// One part with geometry, as the extraction works on it.
struct Unit {
  const city::CityObject* object = nullptr;
  std::string building;
  std::vector<double> triangles;  // nine coordinates each
  geo::Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  // Roof measurements: the lowest and highest roof point, the area-weighted
  // mean roof height and slope (degrees, of the pitched triangles).
  double roof_low = INFINITY, roof_high = -INFINITY, roof_mean = 0, pitch = 0;
  std::vector<geo::Vec2> outline;  // east, north; counter-clockwise
  // The outline of its floor surfaces where it has them (walls stand on it;
  // the roof may reach past it), else empty.
  std::vector<geo::Vec2> ground_outline;
  // Each roof surface: its outer ring, whether it is level, and its outline
  // seen from above (east, north; counter-clockwise).
  struct Roof {
    std::vector<geo::Vec3> ring;
    bool level = false;
    std::vector<geo::Vec2> outline;
  };
  std::vector<Roof> roofs;
};

double SignedArea(const std::vector<geo::Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return a / 2;
}

geo::Vec3 Corner(const std::vector<double>& t, size_t i) { return {t[3 * i], t[3 * i + 1], t[3 * i + 2]}; }
geo::Vec3 VMin(const geo::Vec3& a, const geo::Vec3& b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
geo::Vec3 VMax(const geo::Vec3& a, const geo::Vec3& b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }

// Triangles, box and roof measurements of one object.
Unit MakeUnit(const city::CityObject& o) {
  Unit u;
  u.object = &o;
  u.building = o.parents.empty() ? o.id : o.parents[0];
  std::vector<geo::Vec3> tris;
  double roof_area = 0, pitched_area = 0, slope_sum = 0, height_sum = 0;
  std::vector<std::vector<geo::Vec2>> shadows, floors;
  for (const city::Surface& s : o.surfaces) {
    size_t first = tris.size();
    city::TriangulateSurface(s, tris);
    geo::Vec3 n = geo::PolygonNormal(s.rings[0].data(), static_cast<uint32_t>(s.rings[0].size()));
    double len = geo::Length(n);
    if (len < 1e-12) continue;
    n = n * (1.0 / len);
    bool roof = s.role == city::SurfaceRole::Roof || (s.role == city::SurfaceRole::Unknown && n.y > 0.1);
    // The footprint is the union of what the roofs and floors cover.
    if (std::fabs(n.y) > 0.05) {
      std::vector<geo::Vec2> shadow;
      for (const geo::Vec3& p : s.rings[0]) shadow.push_back({p.x, -p.z});
      if (s.role == city::SurfaceRole::Ground || (s.role == city::SurfaceRole::Unknown && n.y < -0.9)) floors.push_back(shadow);
      shadows.push_back(std::move(shadow));
    }
    if (!roof) continue;
    Unit::Roof r;
    r.ring = s.rings[0];
    r.level = n.y > 0.9995;
    for (const geo::Vec3& p : s.rings[0]) r.outline.push_back({p.x, -p.z});
    if (SignedArea(r.outline) < 0) std::reverse(r.outline.begin(), r.outline.end());
    u.roofs.push_back(std::move(r));
    for (size_t t = first; t + 2 < tris.size(); t += 3) {
      geo::Vec3 c = geo::Cross(tris[t + 1] - tris[t], tris[t + 2] - tris[t]);
      double area = 0.5 * geo::Length(c);
      if (area < 1e-9) continue;
      double slope = std::acos(std::clamp(std::fabs(c.y) / (2 * area), 0.0, 1.0)) * 180 / M_PI;
      roof_area += area;
      height_sum += area * (tris[t].y + tris[t + 1].y + tris[t + 2].y) / 3;
      if (slope > 5 && slope < 80) {
        pitched_area += area;
        slope_sum += area * slope;
      }
      for (int k = 0; k < 3; ++k) {
        u.roof_low = std::min(u.roof_low, tris[t + k].y);
        u.roof_high = std::max(u.roof_high, tris[t + k].y);
      }
    }
  }
  for (const geo::Vec3& p : tris) {
    u.triangles.insert(u.triangles.end(), {p.x, p.y, p.z});
    u.lo = VMin(u.lo, p);
    u.hi = VMax(u.hi, p);
  }
  u.roof_mean = roof_area > 0 ? height_sum / roof_area : u.hi.y;
  u.pitch = pitched_area > 0 ? slope_sum / pitched_area : 0;
  if (!std::isfinite(u.roof_low)) u.roof_low = u.roof_high = u.hi.y;
  std::vector<std::vector<geo::Vec2>> holes;
  size_t pieces = 0;
  std::string why;
  if (geo::UnionOutline(shadows, 0.01, 0.25, u.outline, holes, pieces, why) && (!holes.empty() || pieces != 1)) {
    // A courtyard or separate pieces: not one extrusion of one footprint.
    u.outline.clear();
  }
  if (!floors.empty() && (!geo::UnionOutline(floors, 0.01, 0.25, u.ground_outline, holes, pieces, why) ||
                          !holes.empty() || pieces != 1)) {
    u.ground_outline.clear();
  }
  return u;
}

double PointSegment(const geo::Vec2& p, const geo::Vec2& a, const geo::Vec2& b) {
  double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

// Drops outline points that lie within `tol` of the line through their
// neighbours (surveyed footprints carry many), nearest first.
void Simplify(std::vector<geo::Vec2>& p, double tol) {
  while (p.size() > 3) {
    size_t best = SIZE_MAX;
    double best_d = tol;
    for (size_t i = 0; i < p.size(); ++i) {
      double d = PointSegment(p[i], p[(i + p.size() - 1) % p.size()], p[(i + 1) % p.size()]);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    if (best == SIZE_MAX) return;
    p.erase(p.begin() + static_cast<std::ptrdiff_t>(best));
  }
}

// The footprint as a lot, starting at its longest edge (CGA's street side).
std::vector<geo::Vec3> FootprintOf(const std::vector<geo::Vec2>& outline, double ground) {
  size_t start = 0;
  double longest = -1;
  for (size_t i = 0; i < outline.size(); ++i) {
    const geo::Vec2 &a = outline[i], &b = outline[(i + 1) % outline.size()];
    double l = std::hypot(b.x - a.x, b.y - a.y);
    if (l > longest + 1e-9) {
      longest = l;
      start = i;
    }
  }
  std::vector<geo::Vec3> out;
  for (size_t k = 0; k < outline.size(); ++k) {
    const geo::Vec2& q = outline[(start + k) % outline.size()];
    out.push_back({q.x, ground, -q.y});
  }
  return out;
}

std::vector<double> TrianglesOf(const Mesh& m) {
  std::vector<double> out;
  out.reserve(m.indices.size() * 3);
  const float* p = m.positions.data();
  for (size_t i = 0; i < m.indices.size(); ++i) {
    uint32_t v = m.indices[i];
    out.insert(out.end(), {p[3 * v], p[3 * v + 1], p[3 * v + 2]});
  }
  return out;
}

// A triangle list as a Mesh with one terminal, for comparing and writing.
Mesh MeshOf(const std::vector<double>& tris, const std::string& name) {
  Mesh m;
  m.symbols.push_back({name, name, "", 0});
  m.materials.push_back(MeshMaterial());
  m.groups.push_back({0, 0});
  m.symbol_instances.push_back(1);
  m.instance_starts.push_back(0);
  for (size_t t = 0; t + 8 < tris.size(); t += 9) {
    geo::Vec3 a = Corner(tris, t / 3), b = Corner(tris, t / 3 + 1), c = Corner(tris, t / 3 + 2);
    geo::Vec3 n = geo::Cross(b - a, c - a);
    double l = geo::Length(n);
    if (l < 1e-12) continue;
    n = n * (1.0 / l);
    uint32_t base = static_cast<uint32_t>(m.positions.size() / 3);
    for (const geo::Vec3& p : {a, b, c}) {
      m.positions.insert(m.positions.end(), {float(p.x), float(p.y), float(p.z)});
      m.normals.insert(m.normals.end(), {float(n.x), float(n.y), float(n.z)});
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
    m.triangle_group.push_back(0);
  }
  return m;
}

// One candidate massing for a unit and how far its derivation lies from it.
struct Candidate {
  CityType type = CityType::Flat;
  double eave = 0, pitch = 30;
  int ridge = -1, shed = 0;
  std::string wall_base, roof_sides;
  // Whether the lot has a floor (the input has one at the lot's height).
  bool ground = false;
  // How far the roof reaches past the walls, on its plane (gable, hip).
  double overhang = 0;
  double score = INFINITY;
};

// Whether the input has a floor at the footprint's height: most of the
// centroid and the points halfway from it to each corner lie within reach.
bool GroundOn(const std::vector<geo::Vec3>& f, const SurfaceDistance& input) {
  geo::Vec3 c;
  for (const geo::Vec3& p : f) c = c + p * (1.0 / static_cast<double>(f.size()));
  int near = input.To(c.x, c.y, c.z) < 0.15, tried = 1;
  for (const geo::Vec3& p : f) {
    geo::Vec3 q = (c + p) * 0.5;
    near += input.To(q.x, q.y, q.z) < 0.15;
    ++tried;
  }
  return 2 * near > tried;
}

// Where the input has a wall along each footprint edge: the lowest height
// above the ground (from 0.3 m, below the eaves) at which most of three
// points along the edge lie within reach of the input's surfaces, found in
// steps of 0.25 m and then by bisection; a wall's foot is that height plus
// the reach. As city.sg's `wall_base` list: `-` where there is no wall;
// empty when every wall starts at the ground.
std::string WallBase(const std::vector<geo::Vec3>& f, double eave, const SurfaceDistance& input) {
  constexpr double kOn = 0.15, kStep = 0.25;
  std::string out;
  bool all_ground = true;
  for (size_t i = 0; i < f.size(); ++i) {
    const geo::Vec3 &a = f[i], &b = f[(i + 1) % f.size()];
    auto on = [&](double h) {
      int near = 0;
      for (double t : {0.25, 0.5, 0.75}) {
        geo::Vec3 p = a + (b - a) * t;
        if (input.To(p.x, p.y + h, p.z) < kOn) ++near;
      }
      return near >= 2;
    };
    std::string item = "-";
    // From 0.3 m up: below it the ground surface lies within reach.
    for (double h = 0.3; h < eave - 0.3; h += kStep) {
      if (!on(h)) continue;
      double lo = std::max(0.3, h - kStep), hi = h;
      while (hi - lo > 0.005) {
        double mid = (lo + hi) / 2;
        (on(mid) ? hi : lo) = mid;
      }
      item = hi <= 0.3 + 1e-9 ? "0" : fmt::format("{:.2f}", hi + kOn);
      break;
    }
    if (eave <= 0.35) item = "0";
    if (item != "0") all_ground = false;
    out += item + ";";
  }
  return all_ground ? std::string() : out;
}

class Fitter {
 public:
  Fitter(const std::vector<std::unique_ptr<ir::Program>>& programs) : programs_(programs) {}

  // The start shape a candidate derives from (what lots.geojson will say).
  static StartShape Start(const std::vector<geo::Vec3>& footprint, const Candidate& c) {
    StartShape s;
    s.footprint = footprint;
    s.attrs = {{"eave_height", ir::Value::Float(c.eave)}, {"roof_pitch", ir::Value::Float(c.pitch)},
               {"ridge_edge", ir::Value::Float(c.ridge)}, {"shed_edge", ir::Value::Float(c.shed)},
               {"ground", ir::Value::Bool(c.ground)}, {"wall_base", ir::Value::String(c.wall_base)},
               {"roof_sides", ir::Value::String(c.roof_sides)}, {"overhang", ir::Value::Float(c.overhang)}};
    return s;
  }

  // What the type grammar derives for a candidate (empty if it fails).
  bool DeriveMesh(const Unit& u, const std::vector<geo::Vec3>& footprint, const Candidate& c, Mesh& out) const {
    DeriveOptions o;
    o.threads = 1;
    o.limits.max_seconds = 10;
    DeriveResult r = Derive(*programs_[static_cast<size_t>(c.type)], {Start(footprint, c)}, o);
    if (!r.ok()) return false;
    out = std::move(r.mesh);
    return true;
  }

  std::vector<double> Triangles(const Unit& u, const std::vector<geo::Vec3>& footprint, const Candidate& c) const {
    Mesh m;
    if (!DeriveMesh(u, footprint, c, m)) return {};
    return TrianglesOf(m);
  }

  // Which upright roof faces the input has (`roof_sides`): each GableWall
  // instance, in derivation order (its comp.index), kept when its corners,
  // edge midpoints and centroids all lie within reach of the input.
  std::string RoofSides(const Unit& u, const std::vector<geo::Vec3>& footprint, Candidate c,
                        const SurfaceDistance& input) const {
    if (c.type == CityType::Flat || c.type == CityType::Dormer) return "";
    c.roof_sides.clear();
    Mesh m;
    if (!DeriveMesh(u, footprint, c, m)) return "";
    std::string out;
    bool all = true;
    size_t t = 0;
    for (size_t i = 0; i < m.instance_starts.size(); ++i) {
      uint32_t end = i + 1 < m.instance_starts.size() ? m.instance_starts[i + 1] : static_cast<uint32_t>(m.vertex_count());
      std::vector<double> tris;
      bool gable = false;
      for (; t < m.triangle_count() && m.indices[3 * t] < end; ++t) {
        gable = m.symbols[m.groups[m.triangle_group[t]].symbol].name == "GableWall";
        for (int k = 0; k < 3; ++k) {
          uint32_t v = m.indices[3 * t + k];
          tris.insert(tris.end(), {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
        }
      }
      if (!gable) continue;
      bool on = input.FarthestOf(tris) < 0.15;
      all &= on;
      out += on ? "0;" : "-;";
    }
    return all ? std::string() : out;
  }

  void Score(const Unit& u, const std::vector<geo::Vec3>& footprint, const SurfaceDistance& input, Candidate& c) const {
    std::vector<double> tris = Triangles(u, footprint, c);
    c.score = INFINITY;
    if (tris.empty()) return;
    SurfaceDistance derived(tris);
    c.score = std::max(input.FarthestOf(tris), derived.FarthestOf(u.triangles));
  }

  // Pattern search over pitch and eave height from a start.
  // Pattern search over pitch, eave height and (gable, hip) overhang.
  Candidate Refine(const Unit& u, const std::vector<geo::Vec3>& footprint, const SurfaceDistance& input, Candidate best) const {
    bool overhangs = best.type == CityType::Gable || best.type == CityType::Hip;
    double dp = best.type == CityType::Flat ? 0 : 4, de = 0.5, dov = overhangs ? 0.2 : 0;
    struct Step {
      int p, e, o;
    };
    for (int iter = 0; iter < 80 && de >= 0.02; ++iter) {
      bool improved = false;
      for (Step st : {Step{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}) {
        if ((st.p != 0 && dp == 0) || (st.o != 0 && dov == 0)) continue;
        Candidate c = best;
        c.pitch = std::clamp(best.pitch + st.p * dp, 1.0, 85.0);
        c.eave = std::max(0.2, best.eave + st.e * de);
        c.overhang = std::max(0.0, best.overhang + st.o * dov);
        Score(u, footprint, input, c);
        if (c.score < best.score - 1e-6) {
          best = c;
          improved = true;
        }
      }
      if (!improved) {
        dp /= 2;
        de /= 2;
        dov /= 2;
      }
    }
    return best;
  }

  // The best candidate on this footprint; `reach` is how far (horizontally)
  // the roof's outline lies past it on average (overhangs).
  Candidate Fit(const Unit& u, const std::vector<geo::Vec3>& footprint, double reach) const {
    SurfaceDistance input(u.triangles);
    double ground = footprint[0].y;
    std::vector<Candidate> starts;
    Candidate flat;
    flat.type = CityType::Flat;
    flat.eave = u.roof_mean - ground;
    starts.push_back(flat);
    double pitch = u.pitch > 0 ? u.pitch : 30;
    double slope = std::tan(pitch * M_PI / 180);
    double eave = std::max(0.2, u.roof_low - ground);
    // With overhangs the roof's lowest points lie past the walls, below the eaves.
    double eave_over = std::max(0.2, u.roof_low - ground + reach * slope);
    double overhang = reach / std::cos(pitch * M_PI / 180);
    if (u.roof_high - u.roof_low > 0.3) {
      for (CityType t : {CityType::Gable, CityType::Hip, CityType::Pyramid}) {
        Candidate c;
        c.type = t;
        c.eave = eave;
        c.pitch = pitch;
        starts.push_back(c);
        if (t != CityType::Pyramid && reach > 0.05) {
          c.eave = eave_over;
          c.overhang = overhang;
          starts.push_back(c);
        }
      }
      if (footprint.size() == 4) {
        for (int r : {0, 1}) {
          Candidate c;
          c.type = CityType::Gable;
          c.eave = reach > 0.05 ? eave_over : eave;
          c.overhang = reach > 0.05 ? overhang : 0;
          c.pitch = pitch;
          c.ridge = r;
          starts.push_back(c);
        }
      }
      for (int e = 0; e < static_cast<int>(footprint.size()) && e < 24; ++e) {
        Candidate c;
        c.type = CityType::Shed;
        c.eave = eave;
        c.pitch = pitch;
        c.shed = e;
        starts.push_back(c);
      }
    }
    // Walls as the input has them, for the height the roof starts at.
    std::string walls = WallBase(footprint, eave, input);
    std::string flat_walls = WallBase(footprint, starts[0].eave, input);
    // A dormer: the top lies depth * tan(pitch) above the front wall's foot.
    for (int e = 0; e < static_cast<int>(footprint.size()) && e < 24 && u.hi.y - u.lo.y > 0.2; ++e) {
      const geo::Vec3 &a = footprint[static_cast<size_t>(e)], &b = footprint[(static_cast<size_t>(e) + 1) % footprint.size()];
      geo::Vec3 along = geo::Normalized(b - a);
      double depth = 0;
      for (const geo::Vec3& p : footprint) depth = std::max(depth, geo::Length(geo::Cross(p - a, along)));
      if (depth < 0.1) continue;
      Candidate c;
      c.type = CityType::Dormer;
      c.eave = u.hi.y - u.lo.y;
      c.shed = e;
      c.pitch = std::clamp(std::atan((u.hi.y - u.lo.y) / depth) * 180 / M_PI, 1.0, 85.0);
      starts.push_back(c);
    }
    bool floor = GroundOn(footprint, input);
    for (Candidate& c : starts) {
      c.wall_base = c.type == CityType::Flat ? flat_walls : walls;
      c.ground = floor;
      Score(u, footprint, input, c);
    }
    std::sort(starts.begin(), starts.end(), [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
    // Refine the two best starts, with the roof's upright faces the input
    // has; keep the better.
    Candidate best = starts[0];
    for (size_t k = 0; k < starts.size() && k < 2; ++k) {
      if (!std::isfinite(starts[k].score)) continue;
      Candidate c = starts[k];
      c.roof_sides = RoofSides(u, footprint, c, input);
      Score(u, footprint, input, c);
      Candidate r = Refine(u, footprint, input, c.score < starts[k].score ? c : starts[k]);
      if (r.score < best.score) best = r;
    }
    return best;
  }

 private:
  const std::vector<std::unique_ptr<ir::Program>>& programs_;
};

// Where a corner of one ring lies on an edge of another (a T-junction of
// two roofs side by side), that edge is split there, so that every edge is
// either shared along its whole length or not at all.
void SplitAtJunctions(std::vector<std::vector<geo::Vec2>>& rings, double tol) {
  for (size_t k = 0; k < rings.size(); ++k) {
    std::vector<geo::Vec2> out;
    const std::vector<geo::Vec2>& r = rings[k];
    for (size_t i = 0; i < r.size(); ++i) {
      const geo::Vec2 &a = r[i], &b = r[(i + 1) % r.size()];
      out.push_back(a);
      double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      if (l2 < tol * tol) continue;
      std::vector<std::pair<double, geo::Vec2>> on;
      for (size_t j = 0; j < rings.size(); ++j) {
        if (j == k) continue;
        for (const geo::Vec2& q : rings[j]) {
          double t = ((q.x - a.x) * dx + (q.y - a.y) * dy) / l2;
          if (t * std::sqrt(l2) < tol || (1 - t) * std::sqrt(l2) < tol) continue;
          if (PointSegment(q, a, b) < tol) on.push_back({t, q});
        }
      }
      std::sort(on.begin(), on.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      for (const auto& [t, q] : on) {
        if (std::hypot(q.x - out.back().x, q.y - out.back().y) > tol) out.push_back(q);
      }
    }
    rings[k] = std::move(out);
  }
}

double Perimeter(const std::vector<geo::Vec2>& p) {
  double l = 0;
  for (size_t i = 0; i < p.size(); ++i) l += std::hypot(p[(i + 1) % p.size()].x - p[i].x, p[(i + 1) % p.size()].y - p[i].y);
  return l;
}

// The one lot of a part's massing: its footprint (the floor's outline where
// it has one, the walls standing on it and the roof reaching past; else what
// the roofs cover) and the best candidate on it.
std::vector<CityLot> SingleLot(const Unit& u, const Fitter& fitter, const CityLot& base) {
  CityLot l = base;
  Candidate c;
  for (const std::vector<geo::Vec2>* o : {&u.ground_outline, &u.outline}) {
    std::vector<geo::Vec2> outline = *o;
    Simplify(outline, 0.05);
    if (outline.size() < 3) continue;
    double reach = o == &u.ground_outline && !u.outline.empty()
                       ? std::max(0.0, (std::fabs(SignedArea(u.outline)) - std::fabs(SignedArea(outline))) / Perimeter(outline))
                       : 0.0;
    std::vector<geo::Vec3> footprint = FootprintOf(outline, u.lo.y);
    Candidate t = fitter.Fit(u, footprint, reach);
    if (t.score < c.score) {
      c = t;
      l.footprint = footprint;
    }
  }
  if (l.footprint.empty()) return {};
  l.type = c.type;
  l.eave_height = c.eave;
  l.roof_pitch = c.pitch;
  l.ridge_edge = c.ridge;
  l.shed_edge = c.shed;
  l.wall_base = c.wall_base;
  l.ground = c.ground;
  l.roof_sides = c.roof_sides;
  l.overhang = c.overhang;
  l.fit_distance = c.score;
  return {l};
}

// One roof plane over its own outline: flat when level, else a shed from
// whichever edge makes the derived plane lie on the input's (every edge is
// tried); walls and upright roof faces where the input has them.
Candidate PlanePiece(const Unit& u, const Unit::Roof& roof, const std::vector<geo::Vec3>& footprint,
                     const Fitter& fitter, const SurfaceDistance& input) {
  Candidate c;
  double low = INFINITY;
  for (const geo::Vec3& p : roof.ring) low = std::min(low, p.y);
  c.eave = std::max(0.05, low - u.lo.y);
  c.type = roof.level ? CityType::Flat : CityType::Shed;
  c.wall_base = WallBase(footprint, c.eave, input);
  c.ground = GroundOn(footprint, input);
  if (roof.level) return c;
  geo::Vec3 n = geo::Normalized(geo::PolygonNormal(roof.ring.data(), static_cast<uint32_t>(roof.ring.size())));
  c.pitch = std::clamp(std::acos(std::clamp(std::fabs(n.y), 0.0, 1.0)) * 180 / M_PI, 1.0, 85.0);
  city::Surface surface;
  surface.rings = {roof.ring};
  std::vector<geo::Vec3> corners;
  city::TriangulateSurface(surface, corners);
  std::vector<double> plane;
  for (const geo::Vec3& p : corners) plane.insert(plane.end(), {p.x, p.y, p.z});
  SurfaceDistance target(plane);
  Candidate best = c;
  best.score = INFINITY;
  for (int e = 0; e < static_cast<int>(footprint.size()) && e < 32; ++e) {
    Candidate t = c;
    t.shed = e;
    Mesh m;
    if (!fitter.DeriveMesh(u, footprint, t, m)) continue;
    std::vector<double> roof_tris;
    for (size_t k = 0; k < m.triangle_count(); ++k) {
      if (m.symbols[m.groups[m.triangle_group[k]].symbol].name != "Roof") continue;
      for (int j = 0; j < 3; ++j) {
        uint32_t v = m.indices[3 * k + j];
        roof_tris.insert(roof_tris.end(), {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
      }
    }
    if (roof_tris.empty()) continue;
    t.score = target.FarthestOf(roof_tris);
    if (t.score < best.score) best = t;
  }
  best.roof_sides = fitter.RoofSides(u, footprint, best, input);
  return best;
}

// The part as one lot per roof surface, side by side: level roofs at several
// heights (a stepped block), or roof planes no single roof operation gives.
// Edges where two outlines meet are split first, so that each wall is wholly
// inside or outside.
std::vector<CityLot> PlaneLots(const Unit& u, const Fitter& fitter, const CityLot& base) {
  if (u.roofs.size() < 2) return {};
  std::vector<CityLot> pieces;
  std::vector<double> derived;
  SurfaceDistance input(u.triangles);
  std::vector<std::vector<geo::Vec2>> rings;
  for (const Unit::Roof& r : u.roofs) {
    rings.push_back(r.outline);
    Simplify(rings.back(), 0.05);
  }
  SplitAtJunctions(rings, 0.01);
  for (size_t k = 0; k < u.roofs.size(); ++k) {
    if (rings[k].size() < 3 || std::fabs(SignedArea(rings[k])) < 0.05) continue;
    std::vector<geo::Vec3> footprint = FootprintOf(rings[k], u.lo.y);
    Candidate c = PlanePiece(u, u.roofs[k], footprint, fitter, input);
    std::vector<double> tris = fitter.Triangles(u, footprint, c);
    derived.insert(derived.end(), tris.begin(), tris.end());
    CityLot piece = base;
    piece.id = fmt::format("{}-{}", base.id, k);
    piece.type = c.type;
    piece.footprint = footprint;
    piece.eave_height = c.eave;
    piece.roof_pitch = c.pitch;
    piece.shed_edge = c.shed;
    piece.wall_base = c.wall_base;
    piece.ground = c.ground;
    piece.roof_sides = c.roof_sides;
    piece.input_polygons = pieces.empty() ? base.input_polygons : 0;
    if (!pieces.empty()) piece.attributes = "{}";  // the part's attributes once
    pieces.push_back(piece);
  }
  if (derived.empty()) return {};
  SurfaceDistance d(derived);
  double score = std::max(input.FarthestOf(derived), d.FarthestOf(u.triangles));
  for (CityLot& p : pieces) p.fit_distance = score;
  return pieces;
}

// A part's lots: the better of its massing and its roof planes when it lies
// within `limit`, else one asset lot (placed when the assets are written).
std::vector<CityLot> LotsOfUnit(const Unit& u, const Fitter& fitter, double limit) {
  CityLot base;
  base.id = u.object->id;
  base.building = u.building;
  base.attributes = u.object->attributes;
  base.input_polygons = u.object->surfaces.size();
  base.limit = limit;
  std::vector<CityLot> best = SingleLot(u, fitter, base);
  std::vector<CityLot> planes = PlaneLots(u, fitter, base);
  base.massing_distance = best.empty() ? INFINITY : best[0].fit_distance;
  base.planes_distance = planes.empty() ? INFINITY : planes[0].fit_distance;
  if (!planes.empty() && (best.empty() || planes[0].fit_distance < best[0].fit_distance)) best = std::move(planes);
  for (CityLot& l : best) {
    l.massing_distance = base.massing_distance;
    l.planes_distance = base.planes_distance;
  }
  if (!best.empty() && best[0].fit_distance <= limit) return best;
  base.type = CityType::Asset;
  base.fit_distance = std::min(base.massing_distance, base.planes_distance);
  return {base};
}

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
  size_t inst = 0;
  const float* p = m.positions.data();
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    uint32_t v0 = m.indices[3 * t];
    while (inst + 1 < m.instance_starts.size() && m.instance_starts[inst + 1] <= v0) ++inst;
    uint32_t lot = m.instance_lots[inst];
    for (int k = 0; k < 3; ++k) {
      uint32_t v = m.indices[3 * t + k];
      per_lot[lot].insert(per_lot[lot].end(), {p[3 * v], p[3 * v + 1], p[3 * v + 2]});
    }
  }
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

bool ExtractCity(const std::string& path, const std::string& out_dir, const CityOptions& options, CityExtraction& e,
                 std::string& error) {
  auto t0 = std::chrono::steady_clock::now();
  if (!city::ReadCityJson(path, e.city, error, options.limits)) return false;
  std::vector<Unit> units;
  for (const city::CityObject& o : e.city.objects) {
    if (!o.surfaces.empty()) units.push_back(MakeUnit(o));
  }
  if (units.empty()) {
    error = fmt::format("{}: no CityObject has surfaces", path);
    return false;
  }
  // Buildings, in the order their first part appears; their boxes.
  std::map<std::string, size_t> building_of;
  std::vector<std::pair<geo::Vec3, geo::Vec3>> boxes;
  for (size_t i = 0; i < units.size(); ++i) {
    auto [it, fresh] = building_of.emplace(units[i].building, e.buildings.size());
    if (fresh) {
      CityBuilding b;
      b.id = units[i].building;
      e.buildings.push_back(b);
      boxes.push_back({units[i].lo, units[i].hi});
    }
    e.buildings[it->second].parts.push_back(i);
    boxes[it->second].first = VMin(boxes[it->second].first, units[i].lo);
    boxes[it->second].second = VMax(boxes[it->second].second, units[i].hi);
  }
  // Each building's footprint: the union of its parts that stand on the ground.
  for (const CityBuilding& b : e.buildings) {
    double ground = INFINITY;
    for (size_t i : b.parts) ground = std::min(ground, units[i].lo.y);
    std::vector<std::vector<geo::Vec2>> outlines;
    for (size_t i : b.parts) {
      if (units[i].lo.y <= ground + 0.5 && units[i].outline.size() >= 3) outlines.push_back(units[i].outline);
    }
    std::vector<geo::Vec2> outer;
    std::vector<std::vector<geo::Vec2>> holes;
    size_t pieces = 0;
    std::string why;
    if (outlines.empty() || !geo::UnionOutline(outlines, 0.01, 0.25, outer, holes, pieces, why)) continue;
    Simplify(outer, 0.05);
    if (outer.size() >= 3) e.footprints.push_back({b.id, FootprintOf(outer, ground)});
  }
  // The type grammars, compiled once for fitting.
  std::vector<std::unique_ptr<ir::Program>> programs(std::size(kProcedural));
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
  Fitter fitter(programs);
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::vector<CityLot>> unit_lots(units.size());
  ParallelFor(units.size(), threads, [&](size_t i) {
    const auto& box = boxes[building_of[units[i].building]];
    unit_lots[i] = LotsOfUnit(units[i], fitter, options.max_hausdorff * geo::Length(box.second - box.first));
  });
  // The lots in the units' order; each building's parts and lots; which lots
  // stand on their building's ground.
  std::vector<size_t> unit_of_lot;
  for (size_t i = 0; i < units.size(); ++i) {
    const auto& box = boxes[building_of[units[i].building]];
    for (CityLot& l : unit_lots[i]) {
      e.buildings[building_of[units[i].building]].lots.push_back(e.lots.size());
      unit_of_lot.push_back(i);
      l.on_ground = units[i].lo.y <= box.first.y + 0.5;
      e.lots.push_back(std::move(l));
    }
  }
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
  const std::string dir = stage.string();
  std::string lots_text;
  // Write, derive again and compare; a building whose derivation lies beyond
  // the gate keeps its parts as assets, and the library is written again.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < e.lots.size(); ++i) {
      CityLot& l = e.lots[i];
      if (l.type != CityType::Asset || !l.asset.empty()) continue;
      const Unit& u = units[unit_of_lot[i]];
      l.footprint = {{u.lo.x, u.lo.y, u.hi.z}, {u.hi.x, u.lo.y, u.hi.z}, {u.hi.x, u.lo.y, u.lo.z}, {u.lo.x, u.lo.y, u.lo.z}};
      l.asset_height = u.hi.y - u.lo.y;
      l.asset = "assets/city/" + SafeName(l.id) + ".glb";
      std::string why;
      if (!WriteMesh(MeshOf(u.triangles, "Asset"), (stage / l.asset).string(), MeshFormat::Glb, why)) {
        error = why;
        return false;
      }
    }
    for (const auto& entry : fs::directory_iterator(stage, ec)) {
      if (entry.path().extension() == ".sg") fs::remove(entry.path(), ec);
    }
    if (!WriteCityLibrary(dir, path, e, error)) return false;
    lots_text = LotsGeoJson(e);
    if (!WriteFileAtomic((stage / "lots.geojson").string(), lots_text, error)) return false;
    if (!Verify(dir, units, options, e, error)) return false;
    auto fails = [&](const CityBuilding& b) { return !(b.diagonal > 0 && b.hausdorff <= options.max_hausdorff * b.diagonal); };
    bool again = false;
    for (const CityBuilding& b : e.buildings) {
      for (size_t l : b.lots) again |= fails(b) && e.lots[l].type != CityType::Asset;
    }
    if (!again || pass == 1) break;
    // Back to one asset lot per part for those buildings.
    std::vector<CityLot> lots;
    std::vector<size_t> units_of;
    std::vector<bool> seen(units.size(), false);
    for (size_t i = 0; i < e.lots.size(); ++i) {
      if (!fails(e.buildings[building_of[e.lots[i].building]])) {
        lots.push_back(e.lots[i]);
        units_of.push_back(unit_of_lot[i]);
        continue;
      }
      if (seen[unit_of_lot[i]]) continue;
      seen[unit_of_lot[i]] = true;
      CityLot a = e.lots[i];
      a.id = units[unit_of_lot[i]].object->id;
      a.type = CityType::Asset;
      a.asset.clear();
      a.input_polygons = units[unit_of_lot[i]].object->surfaces.size();
      lots.push_back(a);
      units_of.push_back(unit_of_lot[i]);
    }
    e.lots = std::move(lots);
    unit_of_lot = std::move(units_of);
    for (CityBuilding& b : e.buildings) b.lots.clear();
    for (size_t i = 0; i < e.lots.size(); ++i) e.buildings[building_of[e.lots[i].building]].lots.push_back(i);
  }
  // The report.
  CityReport& r = e.report;
  r = CityReport();
  r.buildings = e.buildings.size();
  r.parts = units.size();
  r.lots = e.lots.size();
  std::map<std::string, size_t> types;
  for (const CityLot& l : e.lots) {
    ++types[CityTypeName(l.type)];
    if (l.type == CityType::Asset) ++r.asset_parts;
    r.input_polygons += l.input_polygons;
    r.output_polygons += l.type == CityType::Asset ? l.input_polygons : 1;
  }
  r.procedural_parts = r.parts - r.asset_parts;
  r.types.assign(types.begin(), types.end());
  r.input_bytes = e.city.file_bytes;
  r.texture_bytes = e.city.texture_bytes;
  std::vector<fs::path> written;
  for (const auto& entry : fs::directory_iterator(stage, ec)) {
    if (entry.path().extension() == ".sg") {
      r.grammar_bytes += FileBytes(entry.path());
      written.push_back(entry.path().filename());
    }
  }
  r.lots_bytes = lots_text.size();
  for (const CityLot& l : e.lots) {
    if (l.type == CityType::Asset) r.asset_bytes += FileBytes(stage / l.asset);
  }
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
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WriteFileAtomic((stage / "report.json").string(), CityReportJson(e), error)) return false;
  std::string footprints = FootprintsGeoJson(e);
  if (!WriteFileAtomic((stage / "footprints.geojson").string(), footprints, error)) return false;
  // Publish: the files, then the assets folder (an earlier city's is replaced).
  written.push_back("footprints.geojson");
  written.push_back("lots.geojson");
  written.push_back("report.json");
  for (const fs::path& f : written) {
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
  for (size_t i = 0; i < m.instance_starts.size(); ++i) {
    uint32_t end = i + 1 < m.instance_starts.size() ? m.instance_starts[i + 1] : static_cast<uint32_t>(m.vertex_count());
    uint32_t lot = m.instance_lots[i];
    for (uint32_t v = m.instance_starts[i]; v < end; ++v) {
      out.outside[lot] = std::max(out.outside[lot], OutsideDistance(starts[lot].footprint, p[3 * v], p[3 * v + 2]));
    }
  }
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
