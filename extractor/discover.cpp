#include "extractor/discover.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

namespace sg::extract {

using geo::Vec3;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Rotates a vector of a child frame (yaw relative to the parent) into the parent's frame.
Vec3 Turn(const Vec3& v, double yaw) {
  double c = std::cos(yaw * kDeg), s = std::sin(yaw * kDeg);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

Vec3 Center(const Placement& p) { return p.Centre(); }

// Is the oriented box `in` inside the oriented box `out` (within tol)? Both
// turn only about the vertical, so this is the tight containment the paper's
// bounding boxes mean, also for parts that are not axis-aligned.
bool Inside(const Frame& in, const Frame& out, double con) {
  // Per axis of the parent: a fraction of the child's extent (at least a
  // quarter of its largest), so a thin slab may not stray far up or down.
  double big = std::max({in.size.x, in.size.y, in.size.z});
  Vec3 ext{std::fabs(geo::Dot(out.Axis(0), in.Axis(0))) * in.size.x + std::fabs(geo::Dot(out.Axis(0), in.Axis(2))) * in.size.z,
           in.size.y,
           std::fabs(geo::Dot(out.Axis(2), in.Axis(0))) * in.size.x + std::fabs(geo::Dot(out.Axis(2), in.Axis(2))) * in.size.z};
  for (int corner = 0; corner < 8; ++corner) {
    Vec3 local{(corner & 1) ? in.size.x : 0, (corner & 2) ? in.size.y : 0, (corner & 4) ? in.size.z : 0};
    Vec3 p = out.ToLocal(in.ToWorld(local));
    for (int k = 0; k < 3; ++k) {
      double tol = con * std::max(ext[k], 0.25 * big) + 1e-9 * big;
      if (p[k] < -tol || p[k] > out.size[k] + tol) return false;
    }
  }
  return true;
}

double Volume(const Frame& f) { return f.size.x + f.size.y + f.size.z; }

Placement Place(const Discovery& d, int child) {
  const Node& c = d.nodes[static_cast<size_t>(child)];
  const Node& p = d.nodes[static_cast<size_t>(c.parent)];
  Placement pl;
  pl.node = child;
  pl.origin = p.frame.ToLocal(c.frame.origin);
  pl.yaw = WrapDegrees(c.frame.yaw - p.frame.yaw);
  pl.size = c.frame.size;
  return pl;
}

// Sorted child labels of a node.
std::vector<int> ChildLabels(const Discovery& d, int n) {
  std::vector<int> out;
  for (int c : d.nodes[static_cast<size_t>(n)].children) out.push_back(d.nodes[static_cast<size_t>(c)].label);
  std::sort(out.begin(), out.end());
  return out;
}

double MultisetDifference(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty() && b.empty()) return 0;
  size_t i = 0, j = 0, common = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) {
      ++common;
      ++i;
      ++j;
    } else if (a[i] < b[j]) {
      ++i;
    } else {
      ++j;
    }
  }
  return 1.0 - static_cast<double>(common) / static_cast<double>(std::max(a.size(), b.size()));
}

// The largest extent of two nodes' boxes: what θ_box and θ_sym are fractions of.
double LargestExtent(const Node& a, const Node& b) {
  Vec3 ea = a.frame.size, eb = b.frame.size;
  return std::max({ea.x, ea.y, ea.z, eb.x, eb.y, eb.z, 1e-12});
}

// How far apart two children (of two nodes) are: the largest difference of
// their centres along an axis, in their parents' frames; infinite when their
// labels differ.
double PlaceDistance(const Discovery& d, int x, int y) {
  if (d.nodes[static_cast<size_t>(x)].label != d.nodes[static_cast<size_t>(y)].label) return HUGE_VAL;
  Vec3 px = Center(Place(d, x)), py = Center(Place(d, y));
  return std::max({std::fabs(px.x - py.x), std::fabs(px.y - py.y), std::fabs(px.z - py.z)});
}

// Absolute slack on the relative tolerances of discovery: what floats blur
// on the model, and on a noisy scan its noise (the segmentation's noise
// floor, a median residual: box centres stray by up to about 8 of it, box
// sizes by twice that). Zero noise on a clean model, so nothing changes there.
struct Slack {
  double size = 0, place = 0;
  Slack(double diagonal, double noise) : size(1e-6 * diagonal + 16 * noise), place(1e-5 * diagonal + 8 * noise) {}
};

// Are two boxes the same size, within θ_fit of the size (and what floats
// blur)? The grammar derives a pattern's members, and a label's children, at
// one size.
bool SameSize(const Vec3& a, const Vec3& b, double fit, const Slack& slack) {
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(a[k] - b[k]) > fit * std::max(a[k], b[k]) + slack.size) return false;
  }
  return true;
}

// Placements split into classes of one size: a pattern derives its members
// at one size, so sizes that stand apart, by more than θ_fit from every
// other member's (a brick 0.55 wide and one 0.575 wide), are searched apart.
// Linked by single linkage, so noisy sizes, a continuum whose neighbours are
// close, stay one class however widely they spread.
std::vector<std::vector<Placement>> SizeClasses(std::vector<Placement> pls, double fit, const Slack& slack) {
  // Equal sizes first (thousands of copies of one window are one size), then
  // links between distinct sizes, sorted along x so that each meets only
  // those within θ_fit along x.
  std::map<std::array<double, 3>, uint32_t> index;
  std::vector<Vec3> sizes;
  std::vector<uint32_t> size_of(pls.size());
  for (size_t i = 0; i < pls.size(); ++i) {
    const Vec3& v = pls[i].size;
    auto [it, fresh] = index.emplace(std::array<double, 3>{v.x, v.y, v.z}, static_cast<uint32_t>(sizes.size()));
    if (fresh) sizes.push_back(v);
    size_of[i] = it->second;
  }
  std::vector<uint32_t> order(sizes.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return sizes[a].x < sizes[b].x; });
  UnionFind classes(sizes.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const Vec3& a = sizes[order[i]];
    for (size_t j = i + 1; j < order.size(); ++j) {
      const Vec3& b = sizes[order[j]];
      if (b.x - a.x > fit * b.x + slack.size) break;  // sorted: no later one is near
      if (SameSize(a, b, fit, slack)) classes.Unite(order[i], order[j]);
    }
  }
  std::map<uint32_t, std::vector<Placement>> by_class;
  for (size_t i = 0; i < pls.size(); ++i) by_class[classes.Find(size_of[i])].push_back(pls[i]);
  std::vector<std::vector<Placement>> out;
  for (auto& [root, members] : by_class) out.push_back(std::move(members));
  return out;
}

// Do two children have one label and centres within `tol` along every axis?
bool SamePlace(const Discovery& d, int x, int y, double tol) { return PlaceDistance(d, x, y) <= tol; }

// Are two nodes of one label alike as subtrees (θ_sub, θ_sym, θ_ele, θ_box)?
bool SimilarSubtrees(const Discovery& d, const Segmentation& seg, int a, int b, const Params& params) {
  const Node& na = d.nodes[static_cast<size_t>(a)];
  const Node& nb = d.nodes[static_cast<size_t>(b)];
  Vec3 ea = na.frame.size, eb = nb.frame.size;
  double s = LargestExtent(na, nb);
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(ea[k] - eb[k]) / std::max({ea[k], eb[k], 0.05 * s}) > params[ParamId::Box]) return false;
  }
  double ta = static_cast<double>(seg.components[static_cast<size_t>(na.component)].triangles.size());
  double tb = static_cast<double>(seg.components[static_cast<size_t>(nb.component)].triangles.size());
  if (params[ParamId::Ele] < 1 && std::fabs(ta - tb) / std::max(ta, tb) > params[ParamId::Ele]) return false;
  std::vector<int> la = ChildLabels(d, a), lb = ChildLabels(d, b);
  if (MultisetDifference(la, lb) > params[ParamId::Sub]) return false;
  if (la.empty() && lb.empty()) return true;
  // Children in the same places: the fraction of each node's children with a
  // child of the other, of the same label, within θ_sym of the parent's size.
  auto matched = [&](int x, int y) {
    const Node& nx = d.nodes[static_cast<size_t>(x)];
    const Node& ny = d.nodes[static_cast<size_t>(y)];
    size_t hits = 0;
    for (int cx : nx.children) {
      for (int cy : ny.children) {
        if (SamePlace(d, cx, cy, params[ParamId::Sym] * s)) {
          ++hits;
          break;
        }
      }
    }
    return nx.children.empty() ? 1.0 : static_cast<double>(hits) / static_cast<double>(nx.children.size());
  };
  return matched(a, b) >= 1 - params[ParamId::Sub] && matched(b, a) >= 1 - params[ParamId::Sub];
}

// Values along one axis grouped with tolerance `tol`: cluster means and members.
struct Clusters {
  std::vector<double> means;
  std::vector<int> of;  // cluster of each input
};

Clusters Cluster(const std::vector<double>& v, double tol) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  Clusters c;
  c.of.assign(v.size(), -1);
  std::vector<double> sum;
  std::vector<int> n;
  double last = 0;
  for (size_t i : order) {
    if (c.means.empty() || v[i] - last > tol) {
      c.means.push_back(0);
      sum.push_back(0);
      n.push_back(0);
    }
    sum.back() += v[i];
    ++n.back();
    last = v[i];
    c.of[i] = static_cast<int>(c.means.size()) - 1;
  }
  for (size_t k = 0; k < c.means.size(); ++k) c.means[k] = sum[k] / n[k];
  return c;
}

// The least-squares line means[i] = start + i * step through values in
// ascending order (each an index of the run): the step and start that
// spread noise over the whole run instead of the first and last values.
void FitLine(const std::vector<double>& means, double& start, double& step) {
  const double n = static_cast<double>(means.size());
  double mi = 0.5 * (n - 1), mv = 0;
  for (double v : means) mv += v / n;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < means.size(); ++i) {
    sxy += (static_cast<double>(i) - mi) * (means[i] - mv);
    sxx += (static_cast<double>(i) - mi) * (static_cast<double>(i) - mi);
  }
  step = sxx > 0 ? sxy / sxx : 0;
  start = mv - step * mi;
}

// Is the row evenly spaced: every value within `tol` of the least-squares
// line through them (a residual, not a difference of neighbours, so noise
// of each value counts once), with a step beyond `tol`?
bool EvenlySpaced(const std::vector<double>& means, double tol, double& step) {
  if (means.size() < 2) return false;
  double start = 0;
  FitLine(means, start, step);
  if (step <= tol) return false;
  for (size_t i = 0; i < means.size(); ++i) {
    if (std::fabs(means[i] - start - step * static_cast<double>(i)) > tol) return false;
  }
  return true;
}

// Patterns among placements of one label and one yaw; what is left goes to `singles`.
void FindPatterns(std::vector<Placement> pls, int label, const Params& params, const Slack& slack,
                  std::vector<Pattern>& patterns, std::vector<Placement>& singles, int depth = 0) {
  const int min_count = static_cast<int>(params[ParamId::Pat]);
  // Every recursion below searches fewer placements or a lower depth, but a
  // bound keeps a pathological layout from exhausting the stack.
  if (static_cast<int>(pls.size()) < min_count || depth > 32) {
    singles.insert(singles.end(), pls.begin(), pls.end());
    return;
  }
  double extent = 0;
  for (const Placement& p : pls) extent = std::max({extent, p.size.x, p.size.y, p.size.z});
  // Tolerance per axis: a fraction of the instances' extent along it (a
  // rafter is long but thin across its row).
  double tols[3];
  for (int k = 0; k < 3; ++k) {
    double e = 0;
    for (const Placement& p : pls) e += 2 * p.HalfExtent(k);
    e /= static_cast<double>(pls.size());
    tols[k] = std::max(params[ParamId::Ins] * std::max(e, 0.05 * extent), 1e-9) + slack.place;
  }
  Clusters cl[3];
  std::vector<int> varying;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const Placement& p : pls) v.push_back(Center(p)[k]);
    cl[k] = Cluster(v, tols[k]);
    if (cl[k].means.size() > 1) varying.push_back(k);
  }
  auto make = [&](int dims, int a, int b) {
    Pattern pat;
    pat.label = label;
    pat.dims = dims;
    pat.axis[0] = a;
    pat.axis[1] = b;
    pat.count[0] = static_cast<int>(cl[a].means.size());
    pat.count[1] = dims == 2 ? static_cast<int>(cl[b].means.size()) : 1;
    EvenlySpaced(cl[a].means, tols[a], pat.step[0]);
    if (dims == 2) EvenlySpaced(cl[b].means, tols[b], pat.step[1]);
    // The first instance: lowest cell; its placement is the average of all
    // members moved back to the first cell (the paper's averaged rule).
    Placement first;
    first.node = -1;
    Vec3 sum_origin, sum_size;
    size_t first_index = 0;
    for (size_t i = 0; i < pls.size(); ++i) {
      int ia = cl[a].of[i], ib = dims == 2 ? cl[b].of[i] : 0;
      Vec3 o = pls[i].origin;
      o[a] -= ia * pat.step[0];
      if (dims == 2) o[b] -= ib * pat.step[1];
      sum_origin += o;
      sum_size += pls[i].size;
      if (ia == 0 && ib == 0) first_index = i;
      pat.members.push_back(pls[i].node);
    }
    double n = static_cast<double>(pls.size());
    first.origin = sum_origin * (1.0 / n);
    first.size = sum_size * (1.0 / n);
    first.yaw = pls[first_index].yaw;
    first.node = pls[first_index].node;
    pat.first = first;
    patterns.push_back(std::move(pat));
  };
  double step = 0;
  if (varying.size() == 1) {
    int a = varying[0];
    const std::vector<double>& v = cl[a].means;
    if (v.size() == pls.size() && static_cast<int>(pls.size()) >= min_count && EvenlySpaced(v, tols[a], step)) {
      make(1, a, a);
      return;
    }
    // Not one regular row: the longest regular run among them (a row of
    // rafters with an extra one at each end) becomes a pattern, and the rest
    // is searched again.
    if (v.size() == pls.size() && v.size() <= 512) {
      std::vector<size_t> best;
      for (size_t i = 0; i < v.size(); ++i) {
        for (size_t j = i + 1; j < v.size(); ++j) {
          double d = v[j] - v[i];
          const double tol = tols[a];
          if (d <= tol) continue;
          if (!best.empty() && (v.back() - v[i]) / d + 1.5 < static_cast<double>(best.size())) break;
          std::vector<size_t> chain = {i, j};
          std::vector<double> at = {v[i], v[j]};
          double start = v[i], pitch = d;
          size_t k = j + 1;
          while (k < v.size()) {
            // Predicted by the line fitted to the run so far, so that noise
            // does not accumulate from one step to the next.
            double want = start + pitch * static_cast<double>(chain.size());
            while (k < v.size() && v[k] < want - tol) ++k;
            if (k < v.size() && std::fabs(v[k] - want) <= tol) {
              chain.push_back(k);
              at.push_back(v[k]);
              FitLine(at, start, pitch);
              ++k;
            } else {
              break;
            }
          }
          if (chain.size() > best.size()) best = std::move(chain);
        }
      }
      // (A run of all of them that EvenlySpaced rejected, its spacing
      // drifting by less than the tolerance per step but more overall, is
      // not searched again: that would find the same run forever.)
      if (best.size() >= 3 && static_cast<int>(best.size()) >= min_count && best.size() < v.size()) {
        std::vector<Placement> run, rest;
        std::vector<bool> in_run(v.size(), false);
        for (size_t c : best) in_run[c] = true;
        for (size_t i = 0; i < pls.size(); ++i) {
          (in_run[static_cast<size_t>(cl[a].of[i])] ? run : rest).push_back(pls[i]);
        }
        FindPatterns(std::move(run), label, params, slack, patterns, singles, depth + 1);
        FindPatterns(std::move(rest), label, params, slack, patterns, singles, depth + 1);
        return;
      }
    }
  }
  if (varying.size() == 2) {
    // Outer axis: up (rows are floors) when it varies, else the second one.
    int b = varying[0] == 1 || varying[1] == 1 ? 1 : varying[1];
    int a = varying[0] == b ? varying[1] : varying[0];
    size_t na = cl[a].means.size(), nb = cl[b].means.size();
    double sa = 0, sb = 0;
    if (na * nb == pls.size() && static_cast<int>(na) >= min_count && static_cast<int>(nb) >= min_count &&
        EvenlySpaced(cl[a].means, tols[a], sa) && EvenlySpaced(cl[b].means, tols[b], sb)) {
      std::set<std::pair<int, int>> cells;
      for (size_t i = 0; i < pls.size(); ++i) cells.insert({cl[a].of[i], cl[b].of[i]});
      if (cells.size() == pls.size()) {
        make(2, a, b);
        return;
      }
    }
  }
  if (varying.size() >= 2 && depth < 3) {
    // Partition along one axis (rows along y, columns along x, facades along
    // z) and search each part; keep the partition that explains the
    // placements with the fewest patterns and single placements.
    size_t best_cost = pls.size() + 1;
    std::vector<Pattern> best_patterns;
    std::vector<Placement> best_singles;
    for (int r : {1, 0, 2}) {
      if (std::find(varying.begin(), varying.end(), r) == varying.end()) continue;
      std::map<int, std::vector<Placement>> rows;
      for (size_t i = 0; i < pls.size(); ++i) rows[cl[r].of[i]].push_back(pls[i]);
      if (rows.size() == pls.size()) continue;
      std::vector<Pattern> ps;
      std::vector<Placement> ss;
      for (auto& [_, row] : rows) FindPatterns(std::move(row), label, params, slack, ps, ss, depth + 1);
      size_t cost = ps.size() + ss.size();
      if (cost < best_cost) {
        best_cost = cost;
        best_patterns = std::move(ps);
        best_singles = std::move(ss);
      }
    }
    if (best_cost <= pls.size()) {
      for (Pattern& p : best_patterns) patterns.push_back(std::move(p));
      singles.insert(singles.end(), best_singles.begin(), best_singles.end());
      return;
    }
  }
  singles.insert(singles.end(), pls.begin(), pls.end());
}

// A row that turns: one varying axis, a constant yaw step, each instance the
// first turned about its own slab's centre (what repeat(..., rx, ry, rz) does).
bool FindTurningRow(const std::vector<Placement>& pls, int label, const Vec3& parent_size, const Params& params,
                    Pattern& out) {
  const int min_count = static_cast<int>(params[ParamId::Pat]);
  if (static_cast<int>(pls.size()) < std::max(3, min_count)) return false;
  double extent = 0;
  for (const Placement& p : pls) extent = std::max({extent, p.size.x, p.size.y, p.size.z});
  double tol = std::max(params[ParamId::Ins] * extent, 1e-9);
  int axis = -1;
  Clusters cl;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const Placement& p : pls) v.push_back(Center(p)[k]);
    Clusters c = Cluster(v, tol);
    if (c.means.size() == 1) continue;
    if (axis >= 0) return false;
    axis = k;
    cl = c;
  }
  if (axis < 0 || cl.means.size() != pls.size()) return false;
  double step = 0;
  if (!EvenlySpaced(cl.means, tol, step)) return false;
  std::vector<Placement> sorted(pls.size());
  for (size_t i = 0; i < pls.size(); ++i) sorted[static_cast<size_t>(cl.of[i])] = pls[i];
  // Frames of near-square parts are defined up to quarter turns; unwrap by them.
  const Vec3& s0 = sorted[0].size;
  double period = std::fabs(s0.x - s0.z) < 0.02 * std::max(s0.x, s0.z) ? 90.0 : 180.0;
  std::vector<double> yaw(sorted.size());
  yaw[0] = sorted[0].yaw;
  double guess = WrapDegrees(sorted[1].yaw - sorted[0].yaw);
  guess -= period * std::round(guess / period);
  for (size_t i = 1; i < sorted.size(); ++i) {
    double want = yaw[i - 1] + guess;
    double y = sorted[i].yaw;
    y += period * std::round((want - y) / period);
    yaw[i] = y;
  }
  double ystep = (yaw.back() - yaw.front()) / static_cast<double>(yaw.size() - 1);
  double ytol = params[ParamId::Ins] * 90.0;
  if (std::fabs(ystep) < 1e-6) return false;
  for (size_t i = 0; i < yaw.size(); ++i) {
    if (std::fabs(yaw[i] - (yaw[0] + ystep * static_cast<double>(i))) > ytol) return false;
  }
  // Each instance must be the first turned about the slab centre.
  Vec3 pivot = parent_size * 0.5;
  Vec3 c0 = Center(sorted[0]);
  for (size_t i = 0; i < sorted.size(); ++i) {
    Vec3 p = pivot;
    p[axis] = c0[axis];
    Vec3 predicted = Turn(c0 - p, ystep * static_cast<double>(i)) + p;
    predicted[axis] += step * static_cast<double>(i);
    Vec3 got = Center(sorted[i]);
    for (int k = 0; k < 3; ++k) {
      if (std::fabs(predicted[k] - got[k]) > tol) return false;
    }
  }
  out = Pattern();
  out.label = label;
  out.dims = 1;
  out.axis[0] = out.axis[1] = axis;
  out.count[0] = static_cast<int>(sorted.size());
  out.step[0] = step;
  out.yaw_step = ystep;
  out.first = sorted[0];
  Vec3 size_sum;
  for (const Placement& p : sorted) {
    size_sum += p.size;
    out.members.push_back(p.node);
  }
  out.first.size = size_sum * (1.0 / static_cast<double>(sorted.size()));
  // Keep the first instance's centre where it is with the averaged size.
  out.first.origin = c0 - Turn(out.first.size * 0.5, out.first.yaw);
  return true;
}

// A rule name from the input's part names: the deepest path segment that is
// not a container (`$Rel...`, IfcMappedItem), its type word for IFC names
// (`IfcWindow_Fenster_..` -> Window), else without trailing numbers
// (`window_frame_3` -> WindowFrame).
std::string NameToken(const std::string& path) {
  std::vector<std::string> segs;
  size_t p = 0;
  while (p <= path.size()) {
    size_t e = path.find('/', p);
    if (e == std::string::npos) e = path.size();
    if (e > p) segs.push_back(path.substr(p, e - p));
    p = e + 1;
  }
  static const std::set<std::string> kGeneric = {"mappeditem", "meshes", "mesh", "node", "defaultobject", "object", "default",
                                                 "root", "scene", "rootnode", "group", "model", "geometry"};
  auto is_file_name = [](std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    for (const char* ext : {".obj", ".glb", ".gltf", ".ply", ".off", ".stl", ".dae", ".fbx", ".3ds", ".ifc"}) {
      size_t n = std::strlen(ext);
      if (s.size() > n && s.compare(s.size() - n, n, ext) == 0) return true;
    }
    return false;
  };
  for (auto it = segs.rbegin(); it != segs.rend(); ++it) {
    std::string s = *it;
    // Containers (`$RelAggregates`) and the file's own name (assimp names the root after it).
    if (s.empty() || s[0] == '$' || is_file_name(s)) continue;
    // Words split at _ - space and .
    std::vector<std::string> words;
    std::string w;
    for (char ch : s) {
      if (ch == '_' || ch == '-' || ch == ' ' || ch == '.') {
        if (!w.empty()) words.push_back(w);
        w.clear();
      } else {
        w += ch;
      }
    }
    if (!w.empty()) words.push_back(w);
    if (words.empty()) continue;
    if (words[0].rfind("Ifc", 0) == 0 && words[0].size() > 3) words = {words[0].substr(3)};
    // Trailing numbers, and the `_lineN` splitgram's own exports add.
    auto numeric = [](const std::string& x) {
      std::string t = x.rfind("line", 0) == 0 ? x.substr(4) : x;
      return !t.empty() && std::all_of(t.begin(), t.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)) != 0; });
    };
    while (words.size() > 1 && numeric(words.back())) {
      words.pop_back();
    }
    if (words.empty()) continue;
    std::string lower;
    for (const std::string& x : words) {
      for (char ch : x) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
    if (kGeneric.count(lower)) continue;
    std::string name;
    for (const std::string& x : words) {
      bool start = true;
      for (char ch : x) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) continue;
        name += start ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
        start = false;
      }
    }
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    if (name.size() > 40) name.resize(40);
    return name;
  }
  return "";
}

std::string ShapeName(const Descriptor& d, bool has_children) {
  const Vec3& e = d.extent;
  double big = std::max({e.x, e.y, e.z, 1e-12});
  bool flat_z = e.z < 0.02 * big, flat_y = e.y < 0.02 * big;
  if (flat_y) return has_children ? "Deck" : "Slab";
  if (flat_z) return has_children ? "Facade" : "Panel";
  if (e.y > 3 * e.x && e.y > 3 * e.z) return "Post";
  if (e.x > 3 * e.y && e.x > 3 * e.z) return "Beam";
  return has_children ? "Block" : "Element";
}

}  // namespace

// The representative of each label: the member whose size is nearest the
// label's mean size (the first such node on ties).
std::map<int, int> Representatives(const Discovery& d) {
  std::map<int, std::pair<Vec3, int>> sums;
  for (size_t i = 0; i < d.nodes.size(); ++i) {
    auto& [sum, n] = sums[d.nodes[i].label];
    sum += d.nodes[i].frame.size;
    ++n;
  }
  std::map<int, int> rep;
  std::map<int, double> best;
  for (size_t i = 0; i < d.nodes.size(); ++i) {
    int l = d.nodes[i].label;
    const auto& [sum, n] = sums[l];
    double dist = geo::Length(d.nodes[i].frame.size - sum * (1.0 / n));
    auto it = best.find(l);
    if (it == best.end() || dist < it->second - 1e-12) {
      best[l] = dist;
      rep[l] = static_cast<int>(i);
    }
  }
  return rep;
}

namespace {

// How far apart two children alike are (the largest difference of their
// centres along an axis, as PlaceDistance), or infinite when they are not
// alike: same label, same size, and centres within θ_fit of the children's
// extent along each axis of their parents' frames (a thin wall piece may not
// slide across its thickness by a fraction of its height).
double AlikeDistance(const Discovery& d, int x, int y, double fit, const Slack& slack) {
  if (d.nodes[static_cast<size_t>(x)].label != d.nodes[static_cast<size_t>(y)].label) return HUGE_VAL;
  if (!SameSize(d.nodes[static_cast<size_t>(x)].frame.size, d.nodes[static_cast<size_t>(y)].frame.size, fit, slack)) {
    return HUGE_VAL;
  }
  Placement px = Place(d, x), py = Place(d, y);
  Vec3 cx = px.Centre(), cy = py.Centre();
  double far = 0;
  for (int k = 0; k < 3; ++k) {
    double gap = std::fabs(cx[k] - cy[k]);
    if (gap > fit * 2 * std::max(px.HalfExtent(k), py.HalfExtent(k)) + slack.place) return HUGE_VAL;
    far = std::max(far, gap);
  }
  return far;
}

// Members of one label may differ as subtrees (within θ_sub and θ_sym), yet
// the grammar gives every member its representative's children: a child that
// not every member has would be lost at some members, or appear at others
// where the input has nothing, and one that a member has elsewhere, or at
// another size, would be derived in the representative's place and size. So
// each label keeps as its children only the core, the representative's
// children that every member has alike (AlikeDistance: same label, size and
// same place within θ_fit; these are copied, not averaged as a
// pattern's places are within θ_ins, so the difference is an error in the
// derived model). The other children of every member move to the root,
// which places them where they are. Returns how many moved.
int LiftUncommonChildren(Discovery& d, double fit, const Slack& slack) {
  const std::map<int, int> reps = Representatives(d);
  std::map<int, std::vector<int>> members;
  for (size_t i = 1; i < d.nodes.size(); ++i) members[d.nodes[i].label].push_back(static_cast<int>(i));
  // For member m, the child matching each of the representative's children
  // (-1: none): the nearest unused one in the same place.
  auto correspond = [&](int rep, int m) {
    const Node& r = d.nodes[static_cast<size_t>(rep)];
    const Node& n = d.nodes[static_cast<size_t>(m)];
    std::vector<int> match(r.children.size(), -1);
    std::vector<bool> used(n.children.size(), false);
    for (size_t i = 0; i < r.children.size(); ++i) {
      int rc = r.children[i];
      if (m == rep) {
        match[i] = rc;
        continue;
      }
      double best = HUGE_VAL;
      size_t best_j = 0;
      for (size_t j = 0; j < n.children.size(); ++j) {
        if (used[j]) continue;
        double dist = AlikeDistance(d, rc, n.children[j], fit, slack);
        if (dist < best) {
          best = dist;
          best_j = j;
        }
      }
      if (best < HUGE_VAL) {
        used[best_j] = true;
        match[i] = n.children[best_j];
      }
    }
    return match;
  };
  std::vector<int> lift;
  for (const auto& [label, ms] : members) {
    if (ms.size() < 2) continue;
    int rep = reps.at(label);
    std::vector<std::vector<int>> matches;
    std::vector<bool> core(d.nodes[static_cast<size_t>(rep)].children.size(), true);
    for (int m : ms) {
      matches.push_back(correspond(rep, m));
      for (size_t i = 0; i < core.size(); ++i) core[i] = core[i] && matches.back()[i] >= 0;
    }
    for (size_t k = 0; k < ms.size(); ++k) {
      std::set<int> keep;
      for (size_t i = 0; i < core.size(); ++i) {
        if (core[i]) keep.insert(matches[k][i]);
      }
      for (int c : d.nodes[static_cast<size_t>(ms[k])].children) {
        if (!keep.count(c)) lift.push_back(c);
      }
    }
  }
  for (int c : lift) {
    Node& n = d.nodes[static_cast<size_t>(c)];
    std::vector<int>& siblings = d.nodes[static_cast<size_t>(n.parent)].children;
    siblings.erase(std::remove(siblings.begin(), siblings.end(), c), siblings.end());
    n.parent = 0;
    d.nodes[0].children.push_back(c);
  }
  return static_cast<int>(lift.size());
}

}  // namespace

Vec3 Placement::Centre() const { return origin + Turn(size * 0.5, yaw); }

double Placement::HalfExtent(int k) const {
  double c = std::fabs(std::cos(yaw * kDeg)), s = std::fabs(std::sin(yaw * kDeg));
  if (k == 1) return 0.5 * size.y;
  return k == 0 ? 0.5 * (c * size.x + s * size.z) : 0.5 * (s * size.x + c * size.z);
}

std::vector<int> ReachableLabels(const Discovery& d) {
  std::vector<int> out = {d.root_label};
  std::vector<bool> seen(d.rules.size(), false);
  seen[static_cast<size_t>(d.root_label)] = true;
  for (size_t i = 0; i < out.size(); ++i) {
    const LabelRule& r = d.rules[static_cast<size_t>(out[i])];
    auto visit = [&](int l) {
      if (!seen[static_cast<size_t>(l)]) {
        seen[static_cast<size_t>(l)] = true;
        out.push_back(l);
      }
    };
    for (const Pattern& p : r.patterns) visit(p.label);
    for (const Placement& p : r.singles) visit(d.nodes[static_cast<size_t>(p.node)].label);
  }
  return out;
}

Discovery Discover(const Model& model, const Segmentation& seg, const Params& params) {
  const Slack slack(model.diagonal, seg.noise);
  Discovery d;
  d.labels_before = seg.labels;
  // The root: the model's box in the world's axes.
  Node root;
  root.frame.origin = model.bounds.min;
  root.frame.size = model.bounds.max - model.bounds.min;
  d.nodes.push_back(root);
  // Components by decreasing size, each under the tightest node that
  // contains it, in an order that does not depend on the file's (OrderKey):
  // it is the nodes' order, which subtree similarity's leaders, the
  // representatives and the yaw groups of patterns follow on ties.
  std::vector<size_t> order(seg.components.size());
  std::iota(order.begin(), order.end(), size_t{0});
  {
    const double quantum = std::max(kOrderStep * model.diagonal, 1e-12);
    std::vector<PlaceKey> keys;
    for (const Component& c : seg.components) keys.push_back(OrderKey(c, Volume(c.frame), quantum));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return keys[a] < keys[b]; });
  }
  const double tol = params[ParamId::Con];
  const double tie = kOrderStep * model.diagonal;
  // Candidate parents come from a hash grid of the placed nodes' world boxes
  // (a parent's box overlaps its child's), so the tree costs about n, not n².
  std::vector<double> extents;
  for (const Component& c : seg.components) {
    Vec3 e = c.box.max - c.box.min;
    extents.push_back(std::max({e.x, e.y, e.z}));
  }
  std::nth_element(extents.begin(), extents.begin() + static_cast<long>(extents.size() / 2), extents.end());
  const double cell = std::max({extents.empty() ? 0.0 : 2 * extents[extents.size() / 2], model.diagonal / 256, 1e-9});
  constexpr int64_t kMaxCells = 512;
  std::unordered_map<uint64_t, std::vector<int>> grid;
  std::vector<int> big;  // nodes covering too many cells: always candidates
  auto cells_of = [&](const geo::Bounds& b, int64_t lo[3], int64_t hi[3]) {
    int64_t count = 1;
    for (int k = 0; k < 3; ++k) {
      lo[k] = static_cast<int64_t>(std::floor((b.min[k] - model.bounds.min[k]) / cell)) - 1;
      hi[k] = static_cast<int64_t>(std::floor((b.max[k] - model.bounds.min[k]) / cell)) + 1;
      count *= hi[k] - lo[k] + 1;
    }
    return count;
  };
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x & 0x1fffff) << 42) | (static_cast<uint64_t>(y & 0x1fffff) << 21) |
           static_cast<uint64_t>(z & 0x1fffff);
  };
  std::vector<size_t> seen(seg.components.size() + 1, 0);
  size_t stamp = 0;
  for (size_t ci : order) {
    const Component& c = seg.components[ci];
    Node n;
    n.component = static_cast<int>(ci);
    n.label = c.label;
    n.frame = c.frame;
    int best = 0;
    double best_size = 1e300;
    auto consider = [&](int j) {
      if (seen[static_cast<size_t>(j)] == stamp) return;
      seen[static_cast<size_t>(j)] = stamp;
      const Node& cand = d.nodes[static_cast<size_t>(j)];
      // Sizes within float noise tie, and a tie goes to the node first in the
      // nodes' order (two roof slabs of one size both contain the ridge beam;
      // in the model and in the mesh derived from its grammar, noise makes
      // one or the other a micrometre smaller).
      double sz = Volume(cand.frame);
      bool better = best == 0 || sz < best_size - tie || (sz <= best_size + tie && j < best);
      if (better && Inside(c.frame, cand.frame, tol)) {
        best_size = sz;
        best = j;
      }
    };
    ++stamp;
    int64_t lo[3], hi[3];
    const bool large = cells_of(c.box, lo, hi) > kMaxCells;
    if (large) {
      for (size_t j = 1; j < d.nodes.size(); ++j) consider(static_cast<int>(j));
    } else {
      for (int j : big) consider(j);
      for (int64_t x = lo[0]; x <= hi[0]; ++x) {
        for (int64_t y = lo[1]; y <= hi[1]; ++y) {
          for (int64_t z = lo[2]; z <= hi[2]; ++z) {
            auto it = grid.find(key(x, y, z));
            if (it == grid.end()) continue;
            for (int j : it->second) consider(j);
          }
        }
      }
    }
    int self = static_cast<int>(d.nodes.size());
    if (large) {
      big.push_back(self);
    } else {
      for (int64_t x = lo[0]; x <= hi[0]; ++x) {
        for (int64_t y = lo[1]; y <= hi[1]; ++y) {
          for (int64_t z = lo[2]; z <= hi[2]; ++z) grid[key(x, y, z)].push_back(self);
        }
      }
    }
    n.parent = best;
    d.nodes.push_back(n);
    d.nodes[static_cast<size_t>(best)].children.push_back(static_cast<int>(d.nodes.size()) - 1);
  }
  // Subtree similarity: split labels whose nodes differ as subtrees, until stable.
  int next_label = seg.labels;
  for (int round = 0; round < 16; ++round) {
    std::map<int, std::vector<int>> by_label;
    for (size_t i = 1; i < d.nodes.size(); ++i) by_label[d.nodes[i].label].push_back(static_cast<int>(i));
    bool changed = false;
    for (auto& [label, members] : by_label) {
      std::vector<int> leaders = {members[0]};
      std::vector<int> leader_label = {label};
      for (size_t m = 1; m < members.size(); ++m) {
        int n = members[m];
        int chosen = -1;
        for (size_t l = 0; l < leaders.size(); ++l) {
          if (SimilarSubtrees(d, seg, leaders[l], n, params)) {
            chosen = static_cast<int>(l);
            break;
          }
        }
        if (chosen < 0) {
          leaders.push_back(n);
          leader_label.push_back(next_label++);
          chosen = static_cast<int>(leaders.size()) - 1;
        }
        if (d.nodes[static_cast<size_t>(n)].label != leader_label[static_cast<size_t>(chosen)]) {
          d.nodes[static_cast<size_t>(n)].label = leader_label[static_cast<size_t>(chosen)];
          changed = true;
          ++d.relabelled;
        }
      }
    }
    if (!changed) break;
  }
  // A label whose representative contains (directly or further down) a node
  // of the same label would be a rule that calls itself for ever. Such a
  // node gets a label of its own, until the rules form no cycle.
  for (int guard = 0; guard < static_cast<int>(d.nodes.size()); ++guard) {
    std::map<int, int> rep = Representatives(d);
    int offender = -1;
    std::map<int, int> state;  // 1 on the stack, 2 done
    std::function<void(int)> dfs = [&](int label) {
      state[label] = 1;
      auto it = rep.find(label);
      if (it != rep.end()) {
        for (int c : d.nodes[static_cast<size_t>(it->second)].children) {
          if (offender >= 0) return;
          int cl = d.nodes[static_cast<size_t>(c)].label;
          if (state[cl] == 1) {
            offender = c;
            return;
          }
          if (state[cl] == 0) dfs(cl);
        }
      }
      state[label] = 2;
    };
    for (int c : d.nodes[0].children) {
      int cl = d.nodes[static_cast<size_t>(c)].label;
      if (offender < 0 && state[cl] == 0) dfs(cl);
    }
    if (offender < 0) break;
    // Every node of the offending label under the same parent label is moved with it.
    d.nodes[static_cast<size_t>(offender)].label = next_label++;
    ++d.relabelled;
  }
  // Compact labels to 0..L-1 in order of first node; the root gets the last.
  std::map<int, int> remap;
  for (size_t i = 1; i < d.nodes.size(); ++i) {
    remap.emplace(d.nodes[i].label, static_cast<int>(remap.size()));
  }
  for (size_t i = 1; i < d.nodes.size(); ++i) d.nodes[i].label = remap[d.nodes[i].label];
  d.root_label = static_cast<int>(remap.size());
  d.nodes[0].label = d.root_label;
  d.rules.resize(remap.size() + 1);
  d.lifted = LiftUncommonChildren(d, params[ParamId::Fit], slack);
  // Representatives: the member whose size is nearest the label's mean.
  std::vector<std::vector<int>> members(d.rules.size());
  for (size_t i = 0; i < d.nodes.size(); ++i) members[static_cast<size_t>(d.nodes[i].label)].push_back(static_cast<int>(i));
  const std::map<int, int> reps = Representatives(d);
  for (size_t l = 0; l < d.rules.size(); ++l) {
    LabelRule& r = d.rules[l];
    r.label = static_cast<int>(l);
    r.instances = static_cast<int>(members[l].size());
    Vec3 sum;
    for (int n : members[l]) sum += d.nodes[static_cast<size_t>(n)].frame.size;
    r.mean_size = sum * (1.0 / std::max<size_t>(1, members[l].size()));
    r.representative = reps.at(static_cast<int>(l));
  }
  // Patterns under each representative.
  for (LabelRule& r : d.rules) {
    const Node& rep = d.nodes[static_cast<size_t>(r.representative)];
    std::map<int, std::vector<Placement>> by_label;
    for (int c : rep.children) by_label[d.nodes[static_cast<size_t>(c)].label].push_back(Place(d, c));
    for (auto& [label, pls] : by_label) {
      Pattern turning;
      if (FindTurningRow(pls, label, rep.frame.size, params, turning)) {
        r.patterns.push_back(std::move(turning));
        continue;
      }
      // Same yaw (within θ_ins quarter turns, and on a noisy scan the angle
      // its noise turns the part's footprint by) first.
      std::vector<std::vector<Placement>> groups;
      std::vector<double> group_yaw;
      for (const Placement& p : pls) {
        const double reach = std::max({p.size.x, p.size.z, 1e-12});
        const double ytol = params[ParamId::Ins] * 90.0 + std::atan2(slack.place, reach) / kDeg;
        size_t g = 0;
        while (g < groups.size() && std::fabs(WrapDegrees(p.yaw - group_yaw[g])) > ytol) ++g;
        if (g == groups.size()) {
          groups.emplace_back();
          group_yaw.push_back(p.yaw);
        }
        groups[g].push_back(p);
      }
      for (auto& g : groups) {
        for (auto& sized : SizeClasses(std::move(g), params[ParamId::Fit], slack)) {
          FindPatterns(std::move(sized), label, params, slack, r.patterns, r.singles);
        }
      }
    }
    std::sort(r.singles.begin(), r.singles.end(), [](const Placement& a, const Placement& b) { return a.node < b.node; });
  }
  // Names: the input's word for most members, else a word for the shape.
  std::map<std::string, int> used;
  for (LabelRule& r : d.rules) {
    std::string name;
    if (r.label == d.root_label) {
      name = "Building";
    } else {
      std::map<std::string, int> votes;
      for (int n : members[static_cast<size_t>(r.label)]) {
        const Component& c = seg.components[static_cast<size_t>(d.nodes[static_cast<size_t>(n)].component)];
        ++votes[NameToken(model.part_names[c.main_part])];
      }
      int best = 0;
      for (const auto& [tok, n] : votes) {
        if (!tok.empty() && n > best && 2 * n >= r.instances) {
          best = n;
          name = tok;
        }
      }
      if (name.empty() || name == "Building") {
        const Component& c = seg.components[static_cast<size_t>(d.nodes[static_cast<size_t>(r.representative)].component)];
        name = ShapeName(c.desc, !r.terminal());
      }
    }
    std::string unique = name;
    for (int n = 2; used.count(unique); ++n) unique = name + std::to_string(n);
    used[unique] = 1;
    r.name = unique;
  }
  return d;
}

}  // namespace sg::extract
