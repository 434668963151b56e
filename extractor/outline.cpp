#include "extractor/outline.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "runtime/geometry/polygons.h"

namespace sg::extract {

using geo::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
// More wall lines than this along one axis is not a building's plan.
constexpr size_t kMaxLines = 48;
// The share of a stretch (its length times its height) its triangles cover.
constexpr double kMinCover = 0.3;

// A stretch of wall in one plane: the plane faces +x, -x, +z or -z (side 0 to
// 3) at `offset` along that axis, and runs from lo to hi along the other.
struct Stretch {
  int side = 0;
  double offset = 0, lo = 0, hi = 0, area = 0, bottom = 1e300, top = -1e300;
};

struct Sample {
  double offset, area, lo, hi, bottom, top;
};

// The upright triangles facing each way (within about 10 degrees), in planes
// within `flat` of each other, each plane cut where its triangles leave a gap
// longer than `gap`.
std::vector<Stretch> Stretches(const Model& m, const Frame& f, double flat, double gap) {
  std::vector<Sample> side[4];
  for (const auto& tri : m.triangles) {
    const Vec3 p[3] = {f.ToLocal(m.positions[tri[0]]), f.ToLocal(m.positions[tri[1]]), f.ToLocal(m.positions[tri[2]])};
    const Vec3 n = geo::Cross(p[1] - p[0], p[2] - p[0]);
    const double twice = geo::Length(n);
    if (twice <= 0) continue;
    const double nx = n.x / twice, nz = n.z / twice;
    const int s = WallSide(nx, nz);
    if (s < 0) continue;
    Sample a{0, 0.5 * twice, 1e300, -1e300, 1e300, -1e300};
    for (const Vec3& q : p) {
      const double along = s < 2 ? q.z : q.x;
      a.offset += (s < 2 ? q.x : q.z) / 3;
      a.lo = std::min(a.lo, along);
      a.hi = std::max(a.hi, along);
      a.bottom = std::min(a.bottom, q.y);
      a.top = std::max(a.top, q.y);
    }
    side[s].push_back(a);
  }
  std::vector<Stretch> out;
  for (int s = 0; s < 4; ++s) {
    auto& v = side[s];
    std::sort(v.begin(), v.end(), [](const Sample& a, const Sample& b) { return a.offset < b.offset; });
    for (size_t i = 0; i < v.size();) {
      size_t j = i;
      double area = 0, moment = 0;
      while (j < v.size() && v[j].offset - v[i].offset <= flat) {
        area += v[j].area;
        moment += v[j].area * v[j].offset;
        ++j;
      }
      std::vector<Sample> plane(v.begin() + static_cast<std::ptrdiff_t>(i), v.begin() + static_cast<std::ptrdiff_t>(j));
      std::sort(plane.begin(), plane.end(), [](const Sample& a, const Sample& b) { return a.lo < b.lo; });
      Stretch cur;
      for (size_t k = 0; k < plane.size(); ++k) {
        const Sample& a = plane[k];
        if (k > 0 && a.lo > cur.hi + gap) {
          out.push_back(cur);
          cur = Stretch();
        }
        if (cur.area == 0) {
          cur.side = s;
          cur.offset = moment / area;
          cur.lo = a.lo;
          cur.hi = a.hi;
        }
        cur.hi = std::max(cur.hi, a.hi);
        cur.area += a.area;
        cur.bottom = std::min(cur.bottom, a.bottom);
        cur.top = std::max(cur.top, a.top);
      }
      if (cur.area > 0) out.push_back(cur);
      i = j;
    }
  }
  return out;
}

// Sorted line positions, those within `flat` of each other as one.
std::vector<double> Lines(const std::vector<Stretch>& walls, bool along_x, double flat) {
  std::vector<double> v;
  for (const Stretch& w : walls) {
    if ((w.side < 2) == along_x) v.push_back(w.offset);
  }
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v) {
    if (out.empty() || x - out.back() > flat) out.push_back(x);
  }
  return out;
}

// The stretches set back (by up to `depth`) behind a wall facing the same
// way whose span covers theirs: a door or a window recessed in that wall,
// not a wall of the plan.
void DropRecesses(double depth, double eps, std::vector<Stretch>& walls) {
  std::vector<Stretch> kept;
  for (const Stretch& s : walls) {
    bool recessed = false;
    for (const Stretch& w : walls) {
      // Out of the building is +offset for sides 0 and 2, -offset for 1 and 3.
      const double ahead = (w.offset - s.offset) * (s.side % 2 == 0 ? 1 : -1);
      recessed = recessed || (w.side == s.side && ahead > eps && ahead <= depth && w.lo <= s.lo + eps &&
                              w.hi >= s.hi - eps && w.hi - w.lo > s.hi - s.lo);
    }
    if (!recessed) kept.push_back(s);
  }
  walls = std::move(kept);
}

// Whether a wall stretch ends on the line of a wall across it that reaches
// it: at its start (lo) or its end (hi).
bool EndsOn(const Stretch& s, bool at_hi, const std::vector<Stretch>& walls, double eps) {
  const double end = at_hi ? s.hi : s.lo;
  for (const Stretch& w : walls) {
    if ((w.side < 2) != (s.side < 2) && std::fabs(w.offset - end) <= eps && s.offset >= w.lo - eps &&
        s.offset <= w.hi + eps)
      return true;
  }
  return false;
}

// The short stretches that join two walls end to end (the returns of a
// recess or a jog in the plan, shorter than a wall on its own), added to the
// walls until no more join.
void AddJogs(std::vector<Stretch> short_walls, double eps, std::vector<Stretch>& walls) {
  for (bool added = true; added;) {
    added = false;
    for (auto it = short_walls.begin(); it != short_walls.end();) {
      if (EndsOn(*it, false, walls, eps) && EndsOn(*it, true, walls, eps)) {
        walls.push_back(*it);
        it = short_walls.erase(it);
        added = true;
      } else {
        ++it;
      }
    }
  }
}

// Whether the nearest wall from (x, z) along one way faces away from the
// point, as a wall of the building around it does (way: +x, -x, +z, -z).
bool FacesOut(const std::vector<Stretch>& walls, double x, double z, int way, double eps) {
  const bool along_x = way < 2;
  const double from = along_x ? x : z, across = along_x ? z : x, dir = way % 2 == 0 ? 1 : -1;
  double nearest = 1e300;
  int side = -1;
  for (const Stretch& w : walls) {
    if ((w.side < 2) != along_x || across < w.lo - eps || across > w.hi + eps) continue;
    const double d = (w.offset - from) * dir;
    if (d > 0 && d < nearest) {
      nearest = d;
      side = w.side;
    }
  }
  return side == way;
}

using Corner = std::pair<int, int>;  // grid indices (x line, z line)

// The boundary of the inside cells as one loop, clockwise in (x, z), from the
// +x edge farthest along z (then along -x); false when the cells make more
// than one loop or touch at a corner.
bool Trace(const std::vector<std::vector<char>>& in, std::vector<Corner>& loop, std::string& why) {
  const int nx = static_cast<int>(in.size()), nz = static_cast<int>(in[0].size());
  auto inside = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx && j < nz && in[static_cast<size_t>(i)][static_cast<size_t>(j)];
  };
  std::map<Corner, Corner> next;
  size_t edges = 0;
  bool pinched = false;
  auto add = [&](Corner a, Corner b) {
    pinched |= !next.emplace(a, b).second;
    ++edges;
  };
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < nz; ++j) {
      if (!inside(i, j)) continue;
      if (!inside(i, j + 1)) add({i, j + 1}, {i + 1, j + 1});
      if (!inside(i + 1, j)) add({i + 1, j + 1}, {i + 1, j});
      if (!inside(i, j - 1)) add({i + 1, j}, {i, j});
      if (!inside(i - 1, j)) add({i, j}, {i, j + 1});
    }
  }
  if (edges == 0) {
    why = "the walls enclose no cell";
    return false;
  }
  if (pinched) {
    why = "the footprint touches itself at a corner";
    return false;
  }
  Corner start{-1, -1};
  for (const auto& [a, b] : next) {
    const bool plus_x = b.first == a.first + 1 && b.second == a.second;
    if (plus_x && (start.first < 0 || a.second > start.second || (a.second == start.second && a.first < start.first)))
      start = a;
  }
  std::vector<Corner> path{start};
  for (Corner c = next.at(start); c != start; c = next.at(c)) {
    path.push_back(c);
    if (path.size() > edges) break;
  }
  if (path.size() != edges) {
    why = "the walls enclose more than one footprint, or one with a courtyard";
    return false;
  }
  // Corners only: drop the points where the way goes straight on.
  loop.clear();
  const size_t n = path.size();
  for (size_t k = 0; k < n; ++k) {
    const Corner& a = path[(k + n - 1) % n];
    const Corner& b = path[k];
    const Corner& c = path[(k + 1) % n];
    const bool straight = (a.first == b.first && b.first == c.first) || (a.second == b.second && b.second == c.second);
    if (!straight) loop.push_back(b);
  }
  return loop.size() >= 4;
}

}  // namespace

int WallSide(double nx, double nz) {
  static const double cos10 = std::cos(10 * kPi / 180);
  return nx > cos10 ? 0 : nx < -cos10 ? 1 : nz > cos10 ? 2 : nz < -cos10 ? 3 : -1;
}

bool FindWallOutline(const Model& m, const Frame& f, double eps, double flat, WallOutline& out) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300}, ground = 1e300;
  for (const Vec3& p : m.positions) {
    const Vec3 l = f.ToLocal(p);
    lo[0] = std::min(lo[0], l.x);
    hi[0] = std::max(hi[0], l.x);
    lo[1] = std::min(lo[1], l.z);
    hi[1] = std::max(hi[1], l.z);
    ground = std::min(ground, l.y);
  }
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  // A wall stands on the ground, is at least a twentieth of the plan long
  // (not a pilaster or a reveal) or joins two walls end to end (a recess's
  // return), is not set back behind a wall that covers it (a door's
  // recess), and its triangles cover its stretch.
  const double min_length = std::max(4 * eps, 0.05 * extent);
  std::vector<Stretch> walls, short_walls;
  for (const Stretch& s : Stretches(m, f, flat, std::max(eps, 0.02 * m.diagonal))) {
    const double length = s.hi - s.lo, height = s.top - ground;
    if (s.bottom <= ground + eps && height > eps && length > 2 * eps && s.area >= kMinCover * length * height) {
      (length >= min_length ? walls : short_walls).push_back(s);
    }
  }
  DropRecesses(0.1 * extent, eps, walls);
  AddJogs(short_walls, eps, walls);
  const std::vector<double> xs = Lines(walls, true, flat), zs = Lines(walls, false, flat);
  if (xs.size() < 2 || zs.size() < 2) {
    out.why = "no walls on two lines each way";
    return false;
  }
  if (xs.size() > kMaxLines || zs.size() > kMaxLines) {
    out.why = fmt::format("{} x {} wall lines: not a plan of walls", xs.size(), zs.size());
    return false;
  }
  // Each cell between the lines is inside when every way's nearest wall
  // faces out of it, outside when none does.
  std::vector<std::vector<char>> in(xs.size() - 1, std::vector<char>(zs.size() - 1, 0));
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    for (size_t j = 0; j + 1 < zs.size(); ++j) {
      const double x = 0.5 * (xs[i] + xs[i + 1]), z = 0.5 * (zs[j] + zs[j + 1]);
      int votes = 0;
      for (int way = 0; way < 4; ++way) votes += FacesOut(walls, x, z, way, eps) ? 1 : 0;
      // Three ways of four: a wing against a block whose wall runs on
      // through the junction (a wall inside the plan) sees that wall one way.
      if (votes == 2) {
        out.why = fmt::format("the walls do not close round the plan at ({:.4g}, {:.4g})", x, z);
        return false;
      }
      in[i][j] = votes >= 3;
    }
  }
  std::vector<Corner> loop;
  if (!Trace(in, loop, out.why)) return false;
  out.corners.clear();
  for (const Corner& c : loop)
    out.corners.push_back({xs[static_cast<size_t>(c.first)], zs[static_cast<size_t>(c.second)]});
  // The eave: the lowest top of the walls the edges stand on.
  out.ground = ground;
  out.eave = 1e300;
  const size_t n = out.corners.size();
  for (size_t k = 0; k < n; ++k) {
    const auto& a = out.corners[k];
    const auto& b = out.corners[(k + 1) % n];
    const double dx = b[0] - a[0], dz = b[1] - a[1];
    // The outward normal (-dz, dx): the side of the wall the edge is.
    const int side = -dz > 0 && dx == 0 ? 0 : dz > 0 && dx == 0 ? 1 : dx > 0 ? 2 : 3;
    const double line = side < 2 ? a[0] : a[1];
    const double from = side < 2 ? std::min(a[1], b[1]) : std::min(a[0], b[0]);
    const double to = side < 2 ? std::max(a[1], b[1]) : std::max(a[0], b[0]);
    double top = -1e300;
    for (const Stretch& w : walls) {
      if (w.side == side && std::fabs(w.offset - line) <= flat && w.lo < to - eps && w.hi > from + eps)
        top = std::max(top, w.top);
    }
    if (top <= ground) {
      out.why = fmt::format("no wall stands on the footprint's edge {}", k);
      return false;
    }
    out.eave = std::min(out.eave, top);
  }
  return true;
}

namespace {

// The corners of a hull (counter-clockwise in (x, z)) less those within
// `flat` of the line through their neighbours, until none is.
void DropStraightCorners(std::vector<geo::Vec2>& hull, double flat) {
  for (bool dropped = true; dropped && hull.size() > 3;) {
    dropped = false;
    for (size_t i = 0; i < hull.size() && hull.size() > 3; ++i) {
      const geo::Vec2& a = hull[(i + hull.size() - 1) % hull.size()];
      const geo::Vec2& b = hull[i];
      const geo::Vec2& c = hull[(i + 1) % hull.size()];
      const double len = std::hypot(c.x - a.x, c.y - a.y);
      const double off = len > 0 ? std::fabs((c.x - a.x) * (b.y - a.y) - (c.y - a.y) * (b.x - a.x)) / len : 0;
      if (off <= flat) {
        hull.erase(hull.begin() + static_cast<std::ptrdiff_t>(i));
        dropped = true;
      }
    }
  }
}

// Per edge of a closed outline in plan (x, z), the area of the upright
// triangles (index and area) that lie in its vertical plane (within `flat`) and over it
// (within `eps` of its ends), and the height they reach; each triangle goes
// to the first such edge.
void EdgeWalls(const Model& m, const std::vector<std::pair<uint32_t, double>>& upright,
               const std::vector<geo::Vec2>& hull, double eps, double flat, std::vector<double>& area,
               std::vector<double>& top) {
  const size_t n = hull.size();
  area.assign(n, 0);
  top.assign(n, -1e300);
  for (const auto& [t, triangle_area] : upright) {
    const auto& tri = m.triangles[t];
    for (size_t i = 0; i < n; ++i) {
      const geo::Vec2 &a = hull[i], &b = hull[(i + 1) % n];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      bool in = true;
      double hi = -1e300;
      for (int k = 0; k < 3 && in; ++k) {
        const Vec3& p = m.positions[tri[k]];
        const double along = ((p.x - a.x) * (b.x - a.x) + (p.z - a.y) * (b.y - a.y)) / len;
        const double off = ((b.x - a.x) * (p.z - a.y) - (b.y - a.y) * (p.x - a.x)) / len;
        in = std::fabs(off) <= flat && along >= -eps && along <= len + eps;
        hi = std::max(hi, p.y);
      }
      if (!in) continue;
      area[i] += triangle_area;
      top[i] = std::max(top[i], hi);
      break;
    }
  }
}

}  // namespace

bool FindConvexOutline(const Model& m, const Frame& heading, double eps, double flat, WallOutline& out, double& yaw) {
  // The upright triangles (normal within about 10 degrees of level).
  const double level = std::sin(10 * kPi / 180);
  std::vector<std::pair<uint32_t, double>> upright;
  std::vector<geo::Vec2> plan;
  double ground = 1e300;
  for (const Vec3& p : m.positions) ground = std::min(ground, p.y);
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 n = geo::Cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
    const double twice = geo::Length(n);
    if (twice <= 0 || std::fabs(n.y) > level * twice) continue;
    upright.push_back({t, 0.5 * twice});
    // Where the walls stand: a band or a sill proud of its wall higher up
    // is no corner of the footprint.
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.positions[tri[k]];
      if (p.y <= ground + eps) plan.push_back({p.x, p.z});
    }
  }
  std::vector<geo::Vec2> hull = geo::ConvexHull(plan);
  DropStraightCorners(hull, flat);
  if (hull.size() < 3) {
    out.why = "no upright walls round a plan";
    return false;
  }
  // Clockwise in (x, z), as the lot's corners run.
  std::reverse(hull.begin(), hull.end());
  const size_t n = hull.size();
  const Vec3 hx = heading.Axis(0), hz = heading.Axis(2);
  bool slanted = false;
  size_t first = 0;
  double facing = -2;
  for (size_t i = 0; i < n; ++i) {
    const geo::Vec2 &a = hull[i], &b = hull[(i + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    // The outward normal (-dz, dx) of a clockwise edge, against the heading.
    const double nx = -(b.y - a.y) / len, nz = (b.x - a.x) / len;
    const double along_x = nx * hx.x + nz * hx.z, along_z = nx * hz.x + nz * hz.z;
    slanted = slanted || std::min(std::fabs(along_x), std::fabs(along_z)) > std::sin(kPi / 180);
    if (along_z > facing) facing = along_z, first = i;
  }
  if (!slanted) {
    out.why = "its edges run along the walls' heading";
    return false;
  }
  std::rotate(hull.begin(), hull.begin() + static_cast<std::ptrdiff_t>(first), hull.end());
  std::vector<double> area, top;
  EdgeWalls(m, upright, hull, eps, flat, area, top);
  double eave = 1e300;
  for (size_t i = 0; i < n; ++i) eave = std::min(eave, top[i]);
  const double height = eave - ground;
  if (height <= eps) {
    out.why = "no wall stands on every edge of the hull";
    return false;
  }
  for (size_t i = 0; i < n; ++i) {
    const geo::Vec2 &a = hull[i], &b = hull[(i + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (area[i] < kMinCover * len * height) {
      out.why = fmt::format("the wall on edge {} of the {}-cornered hull covers {:.0f}% of it", i, n,
                            100 * area[i] / (len * height));
      return false;
    }
  }
  const geo::Vec2 &a = hull[0], &b = hull[1 % n];
  yaw = std::atan2(-(b.y - a.y), b.x - a.x) * 180 / kPi;
  Frame lot;
  lot.SetYaw(yaw);
  out.corners.clear();
  for (const geo::Vec2& p : hull) {
    const Vec3 l = lot.ToLocal({p.x, 0, p.y});
    out.corners.push_back({l.x, l.z});
  }
  out.ground = ground;
  out.eave = eave;
  return true;
}

}  // namespace sg::extract
