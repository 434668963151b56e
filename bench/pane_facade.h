// The toy facade of the paper's Figure 7 (issue #6): a wall with floors of
// double windows, each window a frame with a mullion cross and 2 x 2 glass
// panes. Panes sit `pane_gap` inside their openings and the two windows of a
// pair `pair_gap` apart, so the decomposition depends on the segmentation:
// welding less than the pane gap gives panes as components (windows are
// rules made of a frame and panes), welding more gives windows, and more than
// the pair gap gives double windows. ClassifyPaneFacade tells which of these
// a grammar has. Shared by the unit tests and bench/guide_experiments.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "extractor/discover.h"
#include "runtime/interp/assets.h"

namespace sg {

struct PaneFacade {
  int floors = 3;
  int pairs = 3;  // double windows per floor
  double width = 10, floor_height = 3, wall_depth = 0.3;
  double window_width = 1.2, window_height = 1.5, sill = 0.9;
  double frame = 0.06, mullion = 0.04, frame_depth = 0.08, proud = 0.04;
  double pane_gap = 0.001, pane_thickness = 0.02, pair_gap = 0.006;
};

namespace pane_facade_detail {

// A slab in the plane z in [z0, z1] over a grid of cells xs x ys, with the
// cells where solid(i, j) is false left open: front and back faces of the
// solid cells and side faces wherever a solid cell meets an open one or the
// outside. Grid vertices are shared, so the slab is one connected surface.
template <typename Solid>
void Slab(IndexedMesh& m, const std::vector<double>& xs, const std::vector<double>& ys, double z0, double z1,
          Solid solid) {
  const size_t nx = xs.size(), ny = ys.size();
  auto vertex = [&](size_t i, size_t j, int k) {
    return static_cast<uint32_t>(m.positions.size() - 2 * nx * ny + 2 * (j * nx + i) + static_cast<size_t>(k));
  };
  for (size_t j = 0; j < ny; ++j) {
    for (size_t i = 0; i < nx; ++i) {
      m.positions.push_back({xs[i], ys[j], z0});
      m.positions.push_back({xs[i], ys[j], z1});
    }
  }
  auto quad = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    m.face_first.push_back(static_cast<uint32_t>(m.face_indices.size()));
    m.face_indices.insert(m.face_indices.end(), {a, b, c, d});
    m.face_part.push_back(0);
  };
  auto is_solid = [&](long i, long j) {
    return i >= 0 && j >= 0 && i + 1 < static_cast<long>(nx) && j + 1 < static_cast<long>(ny) &&
           solid(static_cast<size_t>(i), static_cast<size_t>(j));
  };
  for (size_t j = 0; j + 1 < ny; ++j) {
    for (size_t i = 0; i + 1 < nx; ++i) {
      if (!is_solid(static_cast<long>(i), static_cast<long>(j))) continue;
      quad(vertex(i, j, 1), vertex(i + 1, j, 1), vertex(i + 1, j + 1, 1), vertex(i, j + 1, 1));  // front (+z)
      quad(vertex(i, j, 0), vertex(i, j + 1, 0), vertex(i + 1, j + 1, 0), vertex(i + 1, j, 0));  // back
      long si = static_cast<long>(i), sj = static_cast<long>(j);
      if (!is_solid(si - 1, sj)) quad(vertex(i, j, 0), vertex(i, j, 1), vertex(i, j + 1, 1), vertex(i, j + 1, 0));
      if (!is_solid(si + 1, sj))
        quad(vertex(i + 1, j, 0), vertex(i + 1, j + 1, 0), vertex(i + 1, j + 1, 1), vertex(i + 1, j, 1));
      if (!is_solid(si, sj - 1)) quad(vertex(i, j, 0), vertex(i + 1, j, 0), vertex(i + 1, j, 1), vertex(i, j, 1));
      if (!is_solid(si, sj + 1))
        quad(vertex(i, j + 1, 0), vertex(i, j + 1, 1), vertex(i + 1, j + 1, 1), vertex(i + 1, j + 1, 0));
    }
  }
}

inline void Box(IndexedMesh& m, double x0, double x1, double y0, double y1, double z0, double z1) {
  Slab(m, {x0, x1}, {y0, y1}, z0, z1, [](size_t, size_t) { return true; });
}

}  // namespace pane_facade_detail

// The facade as one mesh part (as a modeller exports one object), y up.
inline IndexedMesh MakePaneFacade(const PaneFacade& f) {
  using pane_facade_detail::Box;
  using pane_facade_detail::Slab;
  IndexedMesh m;
  m.part_names = {"facade"};
  const double height = f.floors * f.floor_height;
  Box(m, 0, f.width, 0, height, 0, f.wall_depth);
  const double pair = 2 * f.window_width + f.pair_gap;
  const double spacing = (f.width - f.pairs * pair) / (f.pairs + 1);
  // The windows stand `proud` in front of the wall's front face (z = 0; the
  // front is the -z side, as for derived buildings and `render --view front`).
  const double z0 = -f.proud, z1 = z0 + f.frame_depth;
  const double w = f.window_width, h = f.window_height, a = f.frame, b = f.mullion;
  // Window grid lines: frame, opening, mullion, opening, frame.
  const std::vector<double> gx = {0, a, w / 2 - b / 2, w / 2 + b / 2, w - a, w};
  const std::vector<double> gy = {0, a, h / 2 - b / 2, h / 2 + b / 2, h - a, h};
  for (int fl = 0; fl < f.floors; ++fl) {
    for (int p = 0; p < f.pairs; ++p) {
      for (int k = 0; k < 2; ++k) {
        double x = spacing + p * (pair + spacing) + k * (w + f.pair_gap);
        double y = fl * f.floor_height + f.sill;
        std::vector<double> xs, ys;
        for (double v : gx) xs.push_back(x + v);
        for (double v : gy) ys.push_back(y + v);
        Slab(m, xs, ys, z0, z1, [](size_t i, size_t j) { return i % 2 == 0 || j % 2 == 0; });
        for (size_t i : {1u, 3u}) {
          for (size_t j : {1u, 3u}) {
            Box(m, xs[i] + f.pane_gap, xs[i + 1] - f.pane_gap, ys[j] + f.pane_gap, ys[j + 1] - f.pane_gap, z0,
                z0 + f.pane_thickness);
          }
        }
      }
    }
  }
  return m;
}

// Wavefront OBJ text of an indexed mesh (one object per part).
inline std::string ObjText(const IndexedMesh& m) {
  std::string s;
  s.reserve(m.positions.size() * 40 + m.face_indices.size() * 8);
  char buf[96];
  for (const geo::Vec3& p : m.positions) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    s += buf;
  }
  uint32_t part = UINT32_MAX;
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    if (m.face_part[f] != part) {
      part = m.face_part[f];
      s += "o " + m.part_names[part] + "\n";
    }
    s += "f";
    for (uint32_t k = 0; k < m.FaceSize(f); ++k) s += " " + std::to_string(m.face_indices[m.face_first[f] + k] + 1);
    s += "\n";
  }
  return s;
}

enum class PaneDecomposition { Panes, Windows, DoubleWindows, Other };

inline const char* PaneDecompositionName(PaneDecomposition d) {
  switch (d) {
    case PaneDecomposition::Panes: return "panes (windows are rules)";
    case PaneDecomposition::Windows: return "windows";
    case PaneDecomposition::DoubleWindows: return "double windows";
    case PaneDecomposition::Other: break;
  }
  return "other";
}

// Which decomposition the grammar extracted with `params` has: its most
// repeated terminal by size (a pane, a window or a double window of the
// default PaneFacade); panes count only when a window-sized rule places them
// in a 2 x 2 grid, windows and double windows only when a pattern places them.
inline PaneDecomposition ClassifyPaneFacade(const extract::Model& m, const extract::Params& params, std::string& why) {
  extract::Segmentation seg = extract::Segment(m, params);
  extract::Discovery d = extract::Discover(m, seg, params);
  const PaneFacade f;
  const double pane_w = f.window_width / 2 - f.frame - f.mullion / 2 - 2 * f.pane_gap;
  const double double_w = 2 * f.window_width + f.pair_gap;
  auto width = [](const geo::Vec3& s) { return std::max(s.x, s.z); };
  const std::vector<int> reach = extract::ReachableLabels(d);
  const extract::LabelRule* most = nullptr;
  for (int l : reach) {
    const extract::LabelRule& r = d.rules[static_cast<size_t>(l)];
    if (l != d.root_label && r.terminal() && (most == nullptr || r.instances > most->instances)) most = &r;
  }
  if (most == nullptr) {
    why = "no terminal";
    return PaneDecomposition::Other;
  }
  const double w = width(most->mean_size);
  why = fmt::format("most repeated terminal {} ({} instances) {:.3f} wide", most->name, most->instances, w);
  bool grid2x2 = false, repeated = false;
  for (int l : reach) {
    const extract::LabelRule& r = d.rules[static_cast<size_t>(l)];
    for (const extract::Pattern& p : r.patterns) {
      if (p.label != most->label) continue;
      repeated = true;
      grid2x2 |= p.dims == 2 && p.count[0] == 2 && p.count[1] == 2 && std::fabs(width(r.mean_size) - f.window_width) < 0.01;
    }
  }
  if (std::fabs(w - pane_w) < 0.01) {
    if (grid2x2) return PaneDecomposition::Panes;
    why += ", but no window rule places them 2 x 2";
    return PaneDecomposition::Other;
  }
  if (!repeated) {
    why += ", placed by no pattern";
    return PaneDecomposition::Other;
  }
  if (std::fabs(w - f.window_width) < 0.01) return PaneDecomposition::Windows;
  if (std::fabs(w - double_w) < 0.01) return PaneDecomposition::DoubleWindows;
  return PaneDecomposition::Other;
}

}  // namespace sg
