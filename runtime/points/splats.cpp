#include "runtime/points/splats.h"

#include <cmath>
#include <map>

#include "compiler/ir/eval.h"
#include "runtime/points/point_index.h"

namespace sg::points {
namespace {

std::array<float, 3> Palette(long v) {
  if (v < 0) return {0.35f, 0.35f, 0.35f};
  // Golden-angle hues: neighbouring labels differ.
  double rgb[3];
  ir::HsvToRgb(double(v) * 137.50776, 0.65, 0.9, rgb);
  return {float(rgb[0]), float(rgb[1]), float(rgb[2])};
}

}  // namespace

Mesh SplatMesh(const PointCloud& cloud, const SplatOptions& options) {
  Mesh m;
  const size_t n = cloud.size();
  double side = options.size;
  if (!(side > 0)) {
    PointIndex index(cloud.xyz);
    side = 1.6 * MedianSpacing(cloud.xyz, index);
  }
  if (!(side > 0)) side = 1e-3 * std::max(1e-9, BoundsOf(cloud.xyz).Diagonal());
  const PointCloud::Attribute* attr = options.color_by.empty() ? nullptr : cloud.Find(options.color_by);
  const bool completed = options.color_by == "completed";
  std::map<long, uint32_t> group_of;
  auto group = [&](size_t i) -> uint32_t {
    long key = 0;
    std::array<float, 3> colour{0.7f, 0.7f, 0.7f};
    if (attr) {
      key = long(std::lround(attr->values[i]));
      colour = completed ? (key == 0 ? std::array<float, 3>{0.7f, 0.7f, 0.7f}
                                     : key == 1 ? std::array<float, 3>{0.15f, 0.45f, 0.95f}
                                                : std::array<float, 3>{0.95f, 0.5f, 0.1f})
                         : Palette(key);
    } else if (!cloud.color.empty()) {
      const auto& c = cloud.color[i];
      key = long(c[0] >> 3) << 10 | long(c[1] >> 3) << 5 | long(c[2] >> 3);  // 32 levels a channel
      colour = {float(c[0] >> 3) / 31.0f, float(c[1] >> 3) / 31.0f, float(c[2] >> 3) / 31.0f};
    }
    auto it = group_of.find(key);
    if (it != group_of.end()) return it->second;
    MeshMaterial mat;
    mat.color = colour;
    mat.name = attr ? options.color_by + "_" + std::to_string(key) : "points";
    m.materials.push_back(mat);
    m.symbols.push_back({mat.name, "", "", 0});
    m.symbol_instances.push_back(0);
    m.groups.push_back({uint32_t(m.symbols.size() - 1), uint32_t(m.materials.size() - 1)});
    return group_of[key] = uint32_t(m.groups.size() - 1);
  };
  auto up = [&](const Point& p) { return options.y_up ? p : Point{p[0], p[2], -p[1]}; };  // z-up → y-up
  for (size_t i = 0; i < n; ++i) {
    Point c = up(cloud.xyz[i]);
    Point nn = cloud.has_normals() ? up(cloud.normal[i]) : Point{0, 1, 0};
    // Two axes across the normal.
    Point a = std::abs(nn[1]) < 0.9 ? Point{0, 1, 0} : Point{1, 0, 0};
    Point u{a[1] * nn[2] - a[2] * nn[1], a[2] * nn[0] - a[0] * nn[2], a[0] * nn[1] - a[1] * nn[0]};
    float lu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (float& x : u) x /= lu;
    Point v{nn[1] * u[2] - nn[2] * u[1], nn[2] * u[0] - nn[0] * u[2], nn[0] * u[1] - nn[1] * u[0]};
    const float h = float(side / 2);
    uint32_t base = uint32_t(m.vertex_count());
    for (int k = 0; k < 4; ++k) {
      float su = (k == 1 || k == 2) ? h : -h, sv = k >= 2 ? h : -h;
      for (int d = 0; d < 3; ++d) m.positions.push_back(c[d] + su * u[d] + sv * v[d]);
      for (int d = 0; d < 3; ++d) m.normals.push_back(nn[d]);
    }
    uint32_t g = group(i);
    for (uint32_t t : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + t);
    m.triangle_group.push_back(g);
    m.triangle_group.push_back(g);
  }
  return m;
}

}  // namespace sg::points
