// How children follow a resized parent: the per-axis maps of attach.h.
#include "extractor/attach.h"

#include <algorithm>
#include <cmath>

namespace sg::extract::detail {

namespace {

// Sorted, clipped to [0, length], and merged where they overlap or lie
// within eps of each other.
std::vector<Interval> Merged(std::vector<Interval> in, double length, double eps) {
  std::vector<Interval> out;
  for (Interval& i : in) {
    i.lo = std::max(i.lo, 0.0);
    i.hi = std::min(i.hi, length);
  }
  in.erase(std::remove_if(in.begin(), in.end(), [&](const Interval& i) { return i.hi < i.lo - eps; }), in.end());
  std::sort(in.begin(), in.end(), [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
  for (const Interval& i : in) {
    if (!out.empty() && i.lo <= out.back().hi + eps) {
      out.back().hi = std::max(out.back().hi, i.hi);
    } else {
      out.push_back({i.lo, std::max(i.lo, i.hi)});
    }
  }
  return out;
}

}  // namespace

AxisMap::AxisMap(double length, const std::vector<Interval>& rigid, const std::vector<Interval>& tiled,
                 const std::vector<Interval>& stretching, double eps)
    : length_(length) {
  if (length <= eps) return;
  const std::vector<Interval> blocks = Merged(rigid, length, eps);
  // The tiled spans, less what a rigid child covers: their length shares the resize.
  for (const Interval& t : Merged(tiled, length, eps)) {
    double lo = t.lo;
    for (const Interval& b : blocks) {
      if (b.hi <= lo || b.lo >= t.hi) continue;
      if (b.lo > lo) zones_.push_back({lo, b.lo, b.lo - lo});
      lo = std::max(lo, b.hi);
    }
    if (t.hi > lo) zones_.push_back({lo, t.hi, t.hi - lo});
  }
  for (const Zone& z : zones_) total_ += z.weight;
  if (total_ > eps) {
    linear_ = false;
    return;
  }
  zones_.clear();
  total_ = 0;
  if (blocks.empty()) {
    // Only stretching children: what all of them cover takes the resize (a
    // panel 0.3 in from both sides of a wall stays 0.3 in, beams 180 long
    // beside ones 185 long keep their 5 short); children that only meet
    // end to end cover nothing in common, and then the margins they all
    // leave at the scope's ends are fixed and the rest scales.
    double first = 0, last = length;
    for (const Interval& i : stretching) first = std::max(first, i.lo), last = std::min(last, i.hi);
    if (last - first <= eps) {
      first = length, last = 0;
      for (const Interval& i : stretching) first = std::min(first, i.lo), last = std::max(last, i.hi);
    }
    first = std::clamp(first, 0.0, length), last = std::clamp(last, 0.0, length);
    linear_ = first <= eps && last >= length - eps;
    if (linear_ || last - first <= eps) first = 0, last = length, linear_ = true;
    zones_.push_back({first, last, 1});
    total_ = 1;
    return;
  }
  // The gaps between the rigid blocks and the scope's ends; the widest (and
  // those as wide, within eps) share the resize equally.
  std::vector<Interval> gaps;
  double at = 0;
  for (const Interval& b : blocks) {
    gaps.push_back({at, b.lo});
    at = std::max(at, b.hi);
  }
  gaps.push_back({at, length});
  double widest = 0;
  for (const Interval& g : gaps) widest = std::max(widest, g.hi - g.lo);
  if (widest <= eps) {
    crowded_ = true;
    zones_.push_back({0, length, 1});
    total_ = 1;
    return;
  }
  linear_ = false;
  for (const Interval& g : gaps) {
    if (g.hi - g.lo >= widest - eps) zones_.push_back({g.lo, g.hi, 1});
  }
  total_ = static_cast<double>(zones_.size());
}

double AxisMap::Share(double x) const {
  if (total_ <= 0) return 0;
  double s = 0;
  for (const Zone& z : zones_) {
    if (x >= z.hi) {
      s += z.weight;
    } else if (x > z.lo) {
      s += z.weight * (x - z.lo) / (z.hi - z.lo);
    }
  }
  // Four decimals, and 0, 1/2 or 1 within a hundredth: a coordinate's share
  // is a function of it, so two children that touch still get one share.
  s = std::round(s / total_ * 1e4) / 1e4;
  for (double snap : {0.0, 0.5, 1.0}) {
    if (std::fabs(s - snap) <= 0.01) return snap;
  }
  return s;
}

std::array<AxisMap, 3> AxisMaps(const std::vector<Box6>& box, const std::vector<Axes>& can,
                                const std::vector<Axes>& tiled, const geo::Vec3& L, double tiny, double large,
                                std::vector<Axes>& stretch) {
  std::array<AxisMap, 3> maps;
  stretch.assign(box.size(), {false, false, false});
  for (int k = 0; k < 3; ++k) {
    const size_t a = static_cast<size_t>(k);
    if (L[k] <= tiny) continue;
    const double eps = std::max(tiny, 1e-3 * L[k]);
    std::vector<Interval> rigid, zones, stretching;
    for (size_t i = 0; i < box.size(); ++i) {
      const double lo = box[i][a], hi = box[i][3 + a];
      const double inside = std::min(hi, L[k]) - std::max(lo, 0.0);
      if (tiled[i][a]) {
        zones.push_back({lo, hi});
      } else if (can[i][a] && hi - lo >= large * L[k] - eps && inside >= 0.5 * (hi - lo)) {
        stretch[i][a] = true;
        stretching.push_back({lo, hi});
      } else {
        rigid.push_back({lo, hi});
      }
    }
    maps[a] = AxisMap(L[k], rigid, zones, stretching, eps);
    if (maps[a].crowded() && large < 1) {
      for (size_t i = 0; i < box.size(); ++i) stretch[i][a] = can[i][a] && !tiled[i][a];
    }
  }
  return maps;
}

}  // namespace sg::extract::detail
