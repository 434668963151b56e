#include "extractor/verify.h"

#include <algorithm>
#include <cmath>

#include "runtime/compare/compare.h"

namespace sg::extract {

namespace {

using geo::Vec3;

std::vector<uint32_t> VerticesOf(const Model& m, const Component& c) {
  std::vector<uint32_t> verts;
  for (uint32_t t : c.triangles) {
    for (uint32_t v : m.triangles[t]) verts.push_back(v);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  return verts;
}

// The larger one-sided distance between a copy and the target's surface.
double Deviation(const std::vector<double>& copy, const std::vector<double>& target, const SurfaceDistance& target_surface) {
  double out = target_surface.FarthestOf(copy);
  if (!std::isfinite(out)) return out;
  SurfaceDistance copy_surface(copy);
  return std::max(out, copy_surface.FarthestOf(target));
}

// A label's member that others are checked against, and the label it gives them.
struct Leader {
  size_t component = 0;
  int label = 0;
};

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
  std::vector<double> tt = TrianglesOf(m, target);
  SurfaceDistance surface(tt);
  return Deviation(CarriedTriangles(m, source, frame), tt, surface);
}

double CopyTolerance(const Model& m, const Component& c, double fit) {
  return std::max(fit * geo::Length(c.frame.size), kOrderStep * m.diagonal);
}

void VerifyLabels(const Model& m, Segmentation& seg, const Params& params) {
  const double fit = params[ParamId::Fit];
  std::vector<std::vector<Leader>> leaders(static_cast<size_t>(seg.labels));
  int next_label = seg.labels;
  for (size_t i = 0; i < seg.components.size(); ++i) {
    Component& c = seg.components[i];
    std::vector<Leader>& mine = leaders[static_cast<size_t>(c.label)];
    c.deviation = 0;
    if (mine.empty()) {
      mine.push_back({i, c.label});
      continue;
    }
    // Half the tolerance against the leader: discovery derives every member
    // from a representative that may be another member, and two members
    // within half of the leader are within the whole of each other.
    const double tol = 0.5 * CopyTolerance(m, c, fit);
    std::vector<double> target = TrianglesOf(m, c);
    SurfaceDistance surface(target);
    std::vector<uint32_t> verts;
    bool placed = false;
    for (const Leader& leader : mine) {
      const Component& source = seg.components[leader.component];
      // The frame it has, then its half turn and quarter turns (frame cues
      // that a near-symmetric part leaves undecided, or decides wrongly).
      for (double turn : {0.0, 180.0, 90.0, -90.0}) {
        Frame frame = c.frame;
        if (turn != 0) {
          if (verts.empty()) verts = VerticesOf(m, c);
          frame = FitFrame(m, verts, c.frame.yaw + turn);
        }
        double d = Deviation(CarriedTriangles(m, source, frame), target, surface);
        if (d > tol) continue;
        if (turn != 0) ++seg.refitted;
        c.frame = frame;
        c.label = leader.label;
        c.deviation = d;
        placed = true;
        break;
      }
      if (placed) break;
    }
    if (!placed) {
      mine.push_back({i, next_label});
      c.label = next_label++;
      ++seg.relabelled;
    }
  }
  seg.labels = next_label;
}

}  // namespace sg::extract
