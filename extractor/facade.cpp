#include "extractor/facade.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace sg::extract {

namespace {

class Splitter {
 public:
  Splitter(const std::vector<FacadeItem>& items, double eps, const std::vector<double>* floor_lines = nullptr)
      : items_(items), eps_(eps), floor_lines_(floor_lines) {}

  // Whether the floor lines given were the top cuts (every one clear of the parts).
  bool used_floor_lines = false;

  // Cuts nest at most this deep (a leaf holds what is left): the recursion
  // stays bounded whatever the input.
  static constexpr int kMaxDepth = 48;

  FacadeCell Build(const double lo[2], const double hi[2], std::vector<int> inside, int prefer, int depth = 0) {
    FacadeCell cell;
    for (int k = 0; k < 2; ++k) {
      cell.lo[k] = lo[k];
      cell.hi[k] = hi[k];
    }
    if (inside.empty()) {
      cell.signature = Signature(cell);
      return cell;
    }
    for (int attempt = 0; attempt < 2 && depth < kMaxDepth; ++attempt) {
      const int axis = attempt == 0 ? prefer : 1 - prefer;
      std::vector<double> cuts = Cuts(inside, axis, lo[axis], hi[axis]);
      bool storeys = false;
      // The face's top cut across y along the storey lines of another face,
      // when none of its parts crosses one of them.
      if (depth == 0 && axis == 1 && floor_lines_) {
        std::vector<double> lines;
        bool clear = true;
        for (double c : *floor_lines_) {
          if (c <= lo[1] + eps_ || c >= hi[1] - eps_) continue;
          for (int it : inside) {
            const FacadeItem& f = items_[static_cast<size_t>(it)];
            clear = clear && !(f.lo[1] < c - eps_ && f.hi[1] > c + eps_);
          }
          lines.push_back(c);
        }
        if (clear && !lines.empty()) {
          cuts = lines;
          used_floor_lines = true;
          storeys = true;
        }
      }
      if (cuts.empty()) continue;
      cell.axis = axis;
      std::vector<double> ends;
      ends.push_back(lo[axis]);
      for (double c : cuts) ends.push_back(c);
      ends.push_back(hi[axis]);
      for (size_t i = 0; i + 1 < ends.size(); ++i) {
        std::vector<int> part;
        for (int it : inside) {
          const double c = 0.5 * (items_[static_cast<size_t>(it)].lo[axis] + items_[static_cast<size_t>(it)].hi[axis]);
          const bool last = i + 2 == ends.size();
          if (c >= ends[i] && (c < ends[i + 1] || last)) part.push_back(it);
        }
        double plo[2] = {lo[0], lo[1]}, phi[2] = {hi[0], hi[1]};
        plo[axis] = ends[i];
        phi[axis] = ends[i + 1];
        // Two walls in a row are one.
        if (part.empty() && !cell.parts.empty() && cell.parts.back().wall()) {
          cell.parts.back().hi[axis] = ends[i + 1];
          cell.parts.back().signature = Signature(cell.parts.back());
          continue;
        }
        // A storey above the ground floor cut along storey lines is cut
        // across y first, as the storeys of the face the lines came from
        // were (sill, row, head).
        cell.parts.push_back(Build(plo, phi, std::move(part), storeys && i > 0 ? 1 : 1 - axis, depth + 1));
      }
      GroupBetweenWalls(cell);
      cell.signature = Signature(cell);
      return cell;
    }
    cell.items = std::move(inside);
    std::sort(cell.items.begin(), cell.items.end(), [&](int a, int b) {
      const FacadeItem &x = items_[static_cast<size_t>(a)], &y = items_[static_cast<size_t>(b)];
      return std::tie(x.lo[0], x.lo[1], x.label) < std::tie(y.lo[0], y.lo[1], y.label);
    });
    cell.signature = Signature(cell);
    return cell;
  }

 private:
  // Cells side by side with no wall between them, in a split that has walls,
  // are one cell split again along the same axis: a window's frame, pane and
  // frame are one window between the walls, so that windows can repeat.
  void GroupBetweenWalls(FacadeCell& cell) const {
    bool walls = false;
    for (const FacadeCell& p : cell.parts) walls |= p.wall();
    if (!walls) return;
    std::vector<FacadeCell> out;
    for (size_t i = 0; i < cell.parts.size();) {
      size_t j = i;
      while (j < cell.parts.size() && !cell.parts[j].wall()) ++j;
      if (j - i >= 2) {
        FacadeCell group;
        for (int k = 0; k < 2; ++k) {
          group.lo[k] = cell.lo[k];
          group.hi[k] = cell.hi[k];
        }
        group.axis = cell.axis;
        group.lo[cell.axis] = cell.parts[i].lo[cell.axis];
        group.hi[cell.axis] = cell.parts[j - 1].hi[cell.axis];
        for (size_t k = i; k < j; ++k) group.parts.push_back(std::move(cell.parts[k]));
        group.signature = Signature(group);
        out.push_back(std::move(group));
        i = j;
      } else {
        out.push_back(std::move(cell.parts[i++]));  // a wall, or a cell alone between walls
      }
    }
    cell.parts = std::move(out);
  }

  // Lines across `axis` strictly inside (lo, hi) that no item crosses: the
  // items' edges, those within eps of each other merged.
  std::vector<double> Cuts(const std::vector<int>& inside, int axis, double lo, double hi) const {
    std::vector<double> edges;
    for (int it : inside) {
      edges.push_back(items_[static_cast<size_t>(it)].lo[axis]);
      edges.push_back(items_[static_cast<size_t>(it)].hi[axis]);
    }
    std::sort(edges.begin(), edges.end());
    std::vector<double> merged;
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      double sum = 0;
      while (j < edges.size() && edges[j] - edges[i] <= eps_) sum += edges[j++];
      merged.push_back(sum / static_cast<double>(j - i));
      i = j;
    }
    std::vector<double> out;
    for (double c : merged) {
      if (c <= lo + eps_ || c >= hi - eps_) continue;
      bool crossed = false;
      for (int it : inside) {
        const FacadeItem& f = items_[static_cast<size_t>(it)];
        if (f.lo[axis] < c - eps_ && f.hi[axis] > c + eps_) {
          crossed = true;
          break;
        }
      }
      if (!crossed) out.push_back(c);
    }
    return out;
  }

  long long Q(double v) const { return std::llround(v / (4 * eps_)); }

  std::string Signature(const FacadeCell& c) const {
    std::string s = fmt::format("{}x{}", Q(c.Size(0)), Q(c.Size(1)));
    if (c.wall()) return s + "W";
    if (c.axis < 0) {
      s += "L{";
      for (int it : c.items) {
        const FacadeItem& f = items_[static_cast<size_t>(it)];
        s += fmt::format("{}@{},{},{},{};", f.label, Q(f.lo[0] - c.lo[0]), Q(f.lo[1] - c.lo[1]), Q(f.hi[0] - c.lo[0]),
                         Q(f.hi[1] - c.lo[1]));
      }
      return s + "}";
    }
    s += fmt::format("S{}[", c.axis);
    for (const FacadeCell& p : c.parts) s += p.signature + "|";
    return s + "]";
  }

  const std::vector<FacadeItem>& items_;
  double eps_;
  const std::vector<double>* floor_lines_;
};

}  // namespace

FacadeCell SplitFacade(const std::vector<FacadeItem>& items, double width, double height, double eps, int first_axis,
                       const std::vector<double>* floor_lines, bool* used_floor_lines) {
  std::vector<int> all;
  for (size_t i = 0; i < items.size(); ++i) all.push_back(static_cast<int>(i));
  const double lo[2] = {0, 0}, hi[2] = {width, height};
  Splitter splitter(items, eps, floor_lines);
  FacadeCell cell = splitter.Build(lo, hi, std::move(all), first_axis);
  if (used_floor_lines) *used_floor_lines = splitter.used_floor_lines;
  return cell;
}

void ForEachCell(const FacadeCell& root, const std::function<void(const FacadeCell&)>& fn) {
  std::vector<const FacadeCell*> todo{&root};
  while (!todo.empty()) {
    const FacadeCell* c = todo.back();
    todo.pop_back();
    fn(*c);
    for (auto it = c->parts.rbegin(); it != c->parts.rend(); ++it) todo.push_back(&*it);
  }
}

namespace {

// The shortest period from parts[i]: 2-8 parts that begin and end with a
// cell (two cells at least, walls among them), repeated back to back or with
// one wall between repeats, each repeat's parts with the first's signatures,
// the repeats one step apart (within eps). Its count is 1 when there is none.
FacadeRun PeriodRun(const std::vector<FacadeCell>& parts, size_t i, int k, double eps) {
  FacadeRun run;
  run.first = i;
  run.count = 1;
  for (size_t p = 2; p <= 8 && i + 2 * p <= parts.size(); ++p) {
    if (parts[i + p - 1].wall()) continue;
    size_t cells = 0;
    for (size_t q = 0; q < p; ++q) cells += !parts[i + q].wall();
    if (cells < 2) continue;
    for (size_t gap = 0; gap <= 1; ++gap) {
      const size_t stride = p + gap;
      if (i + stride + p > parts.size() || (gap && !parts[i + p].wall())) continue;
      const double step = parts[i + stride].lo[k] - parts[i].lo[k];
      size_t count = 1;
      for (size_t base = i + stride; base + p <= parts.size(); base += stride) {
        bool same =
            std::fabs(parts[base].lo[k] - parts[base - stride].lo[k] - step) <= eps && (!gap || parts[base - 1].wall());
        for (size_t q = 0; q < p && same; ++q) same = parts[base + q].signature == parts[i + q].signature;
        if (!same) break;
        ++count;
      }
      if (count < 2) continue;
      run.count = count;
      run.stride = stride;
      run.span = p;
      run.step = step;
      return run;
    }
  }
  return run;
}

}  // namespace

double RunWidth(const FacadeCell& split, const FacadeRun& run) {
  return split.parts[run.first + run.span - 1].hi[split.axis] - split.parts[run.first].lo[split.axis];
}

std::vector<FacadeRun> FindRuns(const FacadeCell& split, double eps, size_t min_count) {
  std::vector<FacadeRun> runs;
  if (split.axis < 0) return runs;
  const int k = split.axis;
  const auto& parts = split.parts;
  auto centre = [&](size_t i) { return 0.5 * (parts[i].lo[k] + parts[i].hi[k]); };
  auto wall_size = [&](size_t i) { return i < parts.size() && parts[i].wall() ? parts[i].Size(k) : 0.0; };
  // How much of each wall the runs so far have taken.
  std::vector<double> taken(parts.size(), 0.0);
  size_t i = 0;
  while (i < parts.size()) {
    if (parts[i].wall()) {
      ++i;
      continue;
    }
    FacadeRun run;
    run.first = i;
    run.count = 1;
    // The next equal cell: adjacent, or past one wall.
    for (size_t stride = 1; stride <= 2 && run.count == 1; ++stride) {
      if (stride == 2 && !(i + 1 < parts.size() && parts[i + 1].wall())) break;
      size_t j = i + stride;
      if (j >= parts.size() || parts[j].signature != parts[i].signature) continue;
      const double step = centre(j) - centre(i);
      run.stride = stride;
      run.step = step;
      run.count = 2;
      for (size_t n = j + stride; n < parts.size(); n += stride) {
        if (parts[n].signature != parts[i].signature || (stride == 2 && !parts[n - 1].wall())) break;
        if (std::fabs(centre(n) - centre(n - stride) - step) > eps) break;
        ++run.count;
      }
    }
    // Else a period of several cells.
    if (run.count == 1) {
      FacadeRun period = PeriodRun(parts, i, k, eps);
      if (period.count >= std::max<size_t>(min_count, 2)) run = period;
    }
    const double w = RunWidth(split, run);
    if (run.count == 1) run.step = w;
    const double gap = run.step - w;
    const size_t last = run.Last();
    const double before = run.first > 0 ? wall_size(run.first - 1) - taken[run.first - 1] : 0.0;
    const double after = wall_size(last + 1);
    if (run.count >= min_count && gap >= -eps) {
      // Where the cell sits in its tile: centred (bays), else taking the
      // whole wall before it (floors from the ground up), else the wall after;
      // first of all, where the tiles then reach the split's start or end
      // (storeys up to the eaves, not a strip of wall left above them).
      bool ok = gap <= eps;
      run.offset = 0;
      const bool first_wall = run.first == 1 && parts[0].wall(),
                 last_wall = last + 2 == parts.size() && parts[last + 1].wall();
      const double candidates[] = {gap / 2, std::min(before, gap), gap - std::min(after, gap)};
      for (int reach = 1; reach >= 0 && !ok; --reach) {
        for (double o : candidates) {
          const bool fits = o <= before + eps && gap - o <= after + eps;
          const bool reaches =
              (first_wall && std::fabs(o - before) <= eps) || (last_wall && std::fabs(gap - o - after) <= eps);
          if (fits && (reaches || !reach)) {
            ok = true;
            run.offset = o;
            break;
          }
        }
      }
      if (ok) {
        run.start = parts[run.first].lo[k] - run.offset;
        run.end = run.start + static_cast<double>(run.count) * run.step;
        if (run.first > 0 && run.offset > 0) taken[run.first - 1] += run.offset;
        if (last + 1 < parts.size()) taken[last + 1] += run.step - w - run.offset;
        runs.push_back(run);
      }
    }
    i = last + 1;
  }
  std::stable_sort(runs.begin(), runs.end(), [](const FacadeRun& a, const FacadeRun& b) { return a.count > b.count; });
  return runs;
}

}  // namespace sg::extract
