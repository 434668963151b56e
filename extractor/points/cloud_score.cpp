// The adjusted Rand index (Hubert & Arabie 1985) and best-match IoU of a
// segmentation against a ground truth.
#include <algorithm>
#include <map>
#include <unordered_map>

#include "extractor/points/cloud_segment.h"

namespace sg::extract::points {
namespace {

double Pairs(double n) { return n * (n - 1) / 2; }

// ARI over the points `keep` selects; the labels are any integers (a found
// -1, unassigned, is one class like any other).
double Ari(const std::vector<int>& found, const std::vector<int>& truth, const std::vector<char>& keep) {
  std::map<std::pair<int, int>, double> joint;
  std::map<int, double> rows, cols;
  double n = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (!keep[i]) continue;
    ++joint[{truth[i], found[i]}];
    ++rows[truth[i]];
    ++cols[found[i]];
    ++n;
  }
  if (n < 2) return 0;
  double index = 0, a = 0, b = 0;
  for (const auto& [k, v] : joint) index += Pairs(v);
  for (const auto& [k, v] : rows) a += Pairs(v);
  for (const auto& [k, v] : cols) b += Pairs(v);
  double expected = a * b / Pairs(n), max = (a + b) / 2;
  if (max == expected) return 1;  // both a single class
  return (index - expected) / (max - expected);
}

}  // namespace

SegmentationScore ScoreSegmentation(const std::vector<int>& found, const std::vector<int>& truth) {
  SegmentationScore s;
  size_t n = std::min(found.size(), truth.size());
  std::vector<char> assigned(n), all(n, 1);
  for (size_t i = 0; i < n; ++i) assigned[i] = truth[i] >= 0;
  std::vector<int> f(found.begin(), found.begin() + long(n)), t(truth.begin(), truth.begin() + long(n));
  s.ari = Ari(f, t, assigned);
  std::vector<int> t_all = t, f_all = f;
  for (int& v : t_all) v = std::max(v, -1);
  for (int& v : f_all) v = std::max(v, -1);
  s.ari_with_unassigned = Ari(f_all, t_all, all);
  std::map<int, std::map<int, size_t>> overlap;
  std::map<int, size_t> truth_size, found_size;
  for (size_t i = 0; i < n; ++i) {
    if (f[i] >= 0) ++found_size[f[i]];
    if (t[i] < 0) continue;
    ++truth_size[t[i]];
    if (f[i] >= 0) ++overlap[t[i]][f[i]];
    ++s.scored_points;
  }
  s.truth_segments = truth_size.size();
  s.found_segments = found_size.size();
  int top = truth_size.empty() ? -1 : truth_size.rbegin()->first;
  s.best_iou.assign(size_t(top + 1), 0.0);
  for (const auto& [ts, size] : truth_size) {
    double best = 0;
    for (const auto& [fs, inter] : overlap[ts]) {
      double uni = double(size + found_size[fs] - inter);
      best = std::max(best, double(inter) / uni);
    }
    s.best_iou[size_t(ts)] = best;
    s.mean_iou += best;
  }
  if (!truth_size.empty()) s.mean_iou /= double(truth_size.size());
  return s;
}

}  // namespace sg::extract::points
