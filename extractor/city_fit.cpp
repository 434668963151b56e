#include "extractor/city_fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/compare/compare.h"
#include "runtime/interp/derive.h"

namespace sg::extract {

double SignedArea(const std::vector<geo::Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return a / 2;
}

geo::Vec3 VMin(const geo::Vec3& a, const geo::Vec3& b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
geo::Vec3 VMax(const geo::Vec3& a, const geo::Vec3& b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }


namespace {

geo::Vec3 Corner(const std::vector<double>& t, size_t i) { return {t[3 * i], t[3 * i + 1], t[3 * i + 2]}; }

// Area-weighted colour sums, one per role group.
struct ColorSum {
  double r = 0, g = 0, b = 0, area = 0;
  void Add(const std::array<float, 3>& c, double a) {
    r += c[0] * a;
    g += c[1] * a;
    b += c[2] * a;
    area += a;
  }
  std::string Hex() const {
    if (area <= 0) return "";
    auto q = [&](double v) { return static_cast<int>(std::lround(std::clamp(v / area, 0.0, 1.0) * 255)); };
    return fmt::format("#{:02x}{:02x}{:02x}", q(r), q(g), q(b));
  }
};

}  // namespace

Unit MakeUnit(const city::CityObject& o, const std::vector<city::CityMaterial>& materials) {
  Unit u;
  u.object = &o;
  u.building = o.parents.empty() ? o.id : o.parents[0];
  std::vector<geo::Vec3> tris;
  double roof_area = 0, pitched_area = 0, slope_sum = 0, height_sum = 0;
  std::vector<std::vector<geo::Vec2>> shadows, floors;
  ColorSum walls, roofs;
  for (const city::Surface& s : o.surfaces) {
    size_t first = tris.size();
    city::TriangulateSurface(s, tris);
    u.triangle_material.resize(tris.size() / 3, s.material);
    geo::Vec3 n = geo::PolygonNormal(s.rings[0].data(), static_cast<uint32_t>(s.rings[0].size()));
    double len = geo::Length(n);
    if (len < 1e-12) continue;
    n = n * (1.0 / len);
    bool roof = s.role == city::SurfaceRole::Roof || (s.role == city::SurfaceRole::Unknown && n.y > 0.1);
    if (s.material >= 0 && static_cast<size_t>(s.material) < materials.size()) {
      double area = 0;
      for (size_t t = first; t + 2 < tris.size(); t += 3) {
        area += 0.5 * geo::Length(geo::Cross(tris[t + 1] - tris[t], tris[t + 2] - tris[t]));
      }
      (roof ? roofs : walls).Add(materials[static_cast<size_t>(s.material)].diffuse, area);
    }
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
  u.wall_color = walls.Hex();
  u.roof_color = roofs.Hex();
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

Mesh MeshOf(const std::vector<double>& tris, const std::string& name, const std::vector<int>* material,
            const std::vector<city::CityMaterial>* materials) {
  Mesh m;
  m.symbols.push_back({name, name, "", 0});
  m.materials.push_back(MeshMaterial());
  m.groups.push_back({0, 0});
  m.symbol_instances.push_back(1);
  m.instance_starts.push_back(0);
  // Group k + 1 shows materials[k].
  if (material != nullptr && materials != nullptr) {
    for (const city::CityMaterial& cm : *materials) {
      MeshMaterial mm;
      mm.color = cm.diffuse;
      mm.name = cm.name;
      m.materials.push_back(mm);
      m.groups.push_back({0, static_cast<uint32_t>(m.materials.size() - 1)});
    }
  }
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
    int k = material != nullptr && t / 9 < material->size() ? (*material)[t / 9] : -1;
    m.triangle_group.push_back(k >= 0 && static_cast<size_t>(k) + 1 < m.groups.size() ? static_cast<uint32_t>(k) + 1 : 0);
  }
  return m;
}


namespace {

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
  explicit Fitter(const std::vector<std::unique_ptr<ir::Program>>& programs) : programs_(programs) {}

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
    ForEachInstance(m, [&](const InstanceRange& in) {
      std::vector<double> tris;
      bool gable = false;
      for (size_t t = in.triangle_begin; t < in.triangle_end; ++t) {
        gable = m.symbols[m.groups[m.triangle_group[t]].symbol].name == "GableWall";
        for (int k = 0; k < 3; ++k) {
          uint32_t v = m.indices[3 * t + k];
          tris.insert(tris.end(), {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
        }
      }
      if (!gable) return;
      bool on = input.FarthestOf(tris) < 0.15;
      all &= on;
      out += on ? "0;" : "-;";
    });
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
  base.wall_color = u.wall_color;
  base.roof_color = u.roof_color;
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

}  // namespace

PartFitter::PartFitter(std::vector<std::unique_ptr<ir::Program>> programs) : programs_(std::move(programs)) {}
PartFitter::~PartFitter() = default;

std::vector<CityLot> PartFitter::LotsOf(const Unit& u, double limit) const {
  return LotsOfUnit(u, Fitter(programs_), limit);
}

}  // namespace sg::extract
