#include "extractor/verify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "runtime/compare/compare.h"
#include "runtime/geometry/geometry.h"

namespace sg::extract {

namespace {

using geo::Vec3;

// Members with at most this many triangles are measured by brute force (an
// AABB tree costs more than it saves on a box or a window pane).
constexpr size_t kSmall = 48;
// A member is checked against at most this many of its label's leaders
// before it leads a label of its own (a noisy model would otherwise try
// every leader for every member).
constexpr size_t kMaxLeaders = 4;
// The noise floor counts this many times the median out-of-plane residual:
// a copy's farthest probe lies about twice the largest displacement away,
// some 16 times the median residual of uniform noise.
constexpr double kNoiseMultiple = 24;

std::vector<uint32_t> VerticesOf(const Model& m, const Component& c) {
  std::vector<uint32_t> verts;
  for (uint32_t t : c.triangles) {
    for (uint32_t v : m.triangles[t]) verts.push_back(v);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  return verts;
}

// The squared distance from p to triangle abc.
double SquaredDistanceToTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 d = p - geo::ClosestOnTriangle(p, a, b, c);
  return geo::Dot(d, d);
}

Vec3 Corner(const std::vector<double>& t, size_t i) { return {t[3 * i], t[3 * i + 1], t[3 * i + 2]}; }

// The probes of a triangle set: corners, edge midpoints and centroids.
std::vector<Vec3> Probes(const std::vector<double>& t) {
  std::vector<Vec3> out;
  for (size_t i = 0; i + 9 <= t.size(); i += 9) {
    Vec3 c[3] = {Corner(t, i / 3), Corner(t, i / 3 + 1), Corner(t, i / 3 + 2)};
    for (int k = 0; k < 3; ++k) out.insert(out.end(), {c[k], (c[k] + c[(k + 1) % 3]) * 0.5});
    out.push_back((c[0] + c[1] + c[2]) * (1.0 / 3.0));
  }
  return out;
}

// The farthest probe of `from` from the surface `to`, by brute force.
double FarthestBrute(const std::vector<double>& from, const std::vector<double>& to) {
  double worst = 0;
  for (const Vec3& p : Probes(from)) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 9 <= to.size(); i += 9) {
      best = std::min(best, SquaredDistanceToTriangle(p, Corner(to, i / 3), Corner(to, i / 3 + 1), Corner(to, i / 3 + 2)));
    }
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

// The target's surface, measured by brute force when it is small.
struct Target {
  std::vector<double> triangles;
  std::unique_ptr<SurfaceDistance> tree;  // only for large targets
  explicit Target(std::vector<double> t) : triangles(std::move(t)) {
    if (triangles.size() / 9 > kSmall) tree = std::make_unique<SurfaceDistance>(triangles);
  }
};

// The larger one-sided distance between a copy and the target's surface.
// An upper bound of the distance between two triangle sets of one size,
// triangle by triangle: when each corner of one lies within d of a corner of
// the other's triangle (both ways), every point of the one lies within d of
// the other (a convex combination of the matched corners). Copies of one
// mesh list their triangles alike, so this settles most members at once.
double CornerBound(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (size_t i = 0; i + 9 <= a.size(); i += 9) {
    for (const auto& [x, y] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
      for (size_t k = 0; k < 3; ++k) {
        const Vec3 p = Corner(*x, i / 3 + k);
        double best = std::numeric_limits<double>::infinity();
        for (size_t j = 0; j < 3; ++j) best = std::min(best, geo::Length(p - Corner(*y, i / 3 + j)));
        worst = std::max(worst, best);
      }
    }
  }
  return worst;
}

// The distance between a copy and the target's surface (the larger one-sided
// distance), or, when that is at most `enough`, possibly an upper bound of it.
double Deviation(const std::vector<double>& copy, const Target& target, double enough = 0) {
  const double bound = CornerBound(copy, target.triangles);
  if (bound <= enough) return bound;
  if (!target.tree && copy.size() / 9 <= kSmall) {
    return std::max(FarthestBrute(copy, target.triangles), FarthestBrute(target.triangles, copy));
  }
  // The target's tree: the one it keeps when large, else one for this call.
  std::unique_ptr<SurfaceDistance> own;
  const SurfaceDistance* target_surface = target.tree.get();
  if (!target_surface) {
    own = std::make_unique<SurfaceDistance>(target.triangles);
    target_surface = own.get();
  }
  double out = target_surface->FarthestOf(copy);
  if (!std::isfinite(out)) return out;
  SurfaceDistance copy_surface(copy);
  return std::max(out, copy_surface.FarthestOf(target.triangles));
}

// A label's member that others are checked against, the label it gives
// them, and whether its shape is its own half turn (then a member's frame is
// defined up to a half turn, and every member's is taken facing the same way).
struct Leader {
  size_t component = 0;
  int label = 0;
  bool half_turn = false;
};

// Is a closed component its own half turn about the vertical, within `tol`?
// (An open one is not: turned, its faces would show their backs.)
bool HalfTurnSymmetric(const Model& m, const Component& c, double tol) {
  if (c.desc.boundary_loops != 0) return false;
  std::vector<uint32_t> verts = VerticesOf(m, c);
  Frame turned = FitFrame(m, verts, c.frame.yaw + 180);
  return Deviation(CarriedTriangles(m, c, turned), Target(TrianglesOf(m, c)), tol) <= tol;
}

// A half-turn symmetric member's frame, turned so that its x axis points
// within 90 degrees of the leader's: noise flips the cues that choose it.
void FaceLikeLeader(const Model& m, const Component& leader, Component& c) {
  if (std::fabs(WrapDegrees(c.frame.yaw - leader.frame.yaw)) <= 90) return;
  c.frame = FitFrame(m, VerticesOf(m, c), c.frame.yaw + 180);
}

}  // namespace

std::vector<double> CarriedTriangles(const Model& m, const Component& source, const Frame& frame) {
  std::vector<double> out;
  out.reserve(9 * source.triangles.size());
  const Frame& from = source.frame;
  for (uint32_t t : source.triangles) {
    for (uint32_t v : m.triangles[t]) {
      Vec3 l = from.ToLocal(m.positions[v]);
      Vec3 u;
      for (int k = 0; k < 3; ++k) u[k] = from.size[k] > 0 ? l[k] / from.size[k] * frame.size[k] : 0;
      Vec3 w = frame.ToWorld(u);
      out.insert(out.end(), {w.x, w.y, w.z});
    }
  }
  return out;
}

std::vector<double> TrianglesOf(const Model& m, const Component& c) {
  std::vector<double> out;
  out.reserve(9 * c.triangles.size());
  for (uint32_t t : c.triangles) {
    for (uint32_t v : m.triangles[t]) out.insert(out.end(), {m.positions[v].x, m.positions[v].y, m.positions[v].z});
  }
  return out;
}

double CopyDeviation(const Model& m, const Component& source, const Component& target, const Frame& frame) {
  return Deviation(CarriedTriangles(m, source, frame), Target(TrianglesOf(m, target)));
}

double NoiseFloor(const Model& m, const std::vector<std::array<uint32_t, 3>>& welded) {
  // Triangles across each welded edge, then the out-of-plane residual of the
  // far corner of each pair within 20 degrees of coplanar.
  std::vector<std::pair<uint64_t, uint32_t>> sides;  // (edge key, triangle), sorted
  sides.reserve(3 * welded.size());
  for (uint32_t t = 0; t < welded.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      uint64_t a = welded[t][static_cast<size_t>(k)], b = welded[t][static_cast<size_t>((k + 1) % 3)];
      if (a != b) sides.push_back({std::min(a, b) << 32 | std::max(a, b), t});
    }
  }
  std::sort(sides.begin(), sides.end());
  const double cos20 = std::cos(20.0 * M_PI / 180.0);
  std::vector<double> residuals;
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].first == sides[i].first) ++j;
    const size_t count = j - i, first = i;
    i = j;
    if (count != 2) continue;
    const auto& p = m.triangles[sides[first].second];
    const auto& q = m.triangles[sides[first + 1].second];
    Vec3 n = geo::Cross(m.positions[p[1]] - m.positions[p[0]], m.positions[p[2]] - m.positions[p[0]]);
    Vec3 o = geo::Cross(m.positions[q[1]] - m.positions[q[0]], m.positions[q[2]] - m.positions[q[0]]);
    double ln = geo::Length(n), lo = geo::Length(o);
    if (!(ln > 0) || !(lo > 0) || std::fabs(geo::Dot(n, o)) < cos20 * ln * lo) continue;
    double worst = 0;
    for (uint32_t v : q) worst = std::max(worst, std::fabs(geo::Dot(m.positions[v] - m.positions[p[0]], n)) / ln);
    residuals.push_back(worst);
  }
  if (residuals.empty()) return 0;
  std::nth_element(residuals.begin(), residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2), residuals.end());
  return residuals[residuals.size() / 2];
}

double CopyTolerance(const Model& m, const Component& c, double fit, double noise) {
  return std::max({fit * geo::Length(c.frame.size), kNoiseMultiple * noise, kOrderStep * m.diagonal});
}

void VerifyLabels(const Model& m, const std::vector<std::array<uint32_t, 3>>& welded, Segmentation& seg,
                  const Params& params) {
  const double fit = params[ParamId::Fit];
  seg.noise = NoiseFloor(m, welded);
  std::vector<std::vector<Leader>> leaders(static_cast<size_t>(seg.labels));
  int next_label = seg.labels;
  for (size_t i = 0; i < seg.components.size(); ++i) {
    Component& c = seg.components[i];
    std::vector<Leader>& mine = leaders[static_cast<size_t>(c.label)];
    c.deviation = 0;
    // Half the tolerance against the leader: discovery derives every member
    // from a representative that may be another member, and two members
    // within half of the leader are within the whole of each other.
    const double tol = 0.5 * CopyTolerance(m, c, fit, seg.noise);
    if (mine.empty()) {
      mine.push_back({i, c.label, HalfTurnSymmetric(m, c, tol)});
      continue;
    }
    Target target(TrianglesOf(m, c));
    std::vector<uint32_t> verts;
    bool placed = false;
    for (size_t l = 0; l < mine.size() && l < kMaxLeaders && !placed; ++l) {
      const Component& source = seg.components[mine[l].component];
      // The frame it has, then its half turn and quarter turns (frame cues
      // that a near-symmetric part leaves undecided, or decides wrongly).
      for (double turn : {0.0, 180.0, 90.0, -90.0}) {
        Frame frame = c.frame;
        if (turn != 0) {
          if (verts.empty()) verts = VerticesOf(m, c);
          frame = FitFrame(m, verts, c.frame.yaw + turn);
        }
        double d = Deviation(CarriedTriangles(m, source, frame), target, tol);
        if (d > tol) continue;
        if (turn != 0) ++seg.refitted;
        c.frame = frame;
        c.label = mine[l].label;
        c.deviation = d;
        if (mine[l].half_turn) FaceLikeLeader(m, source, c);
        placed = true;
        break;
      }
    }
    if (!placed) {
      if (mine.size() < kMaxLeaders) mine.push_back({i, next_label, HalfTurnSymmetric(m, c, tol)});
      c.label = next_label++;
      ++seg.relabelled;
    }
  }
  seg.labels = next_label;
}

}  // namespace sg::extract
