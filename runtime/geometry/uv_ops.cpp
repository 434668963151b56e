#include "runtime/geometry/uv_ops.h"

#include <algorithm>
#include <cmath>

namespace sg::geo {

namespace {
// scope.xy, xz, yx, yz, zx, zy: the axes of u and v.
constexpr int kAxes[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
}  // namespace

int ProjectionAxis(int axes, int which) { return kAxes[((axes % 6) + 6) % 6][which]; }

bool SetupProjection(const Scope& scope, int axes, double width, double height, double width_offset,
                     double height_offset, UvProjection& out) {
  if (!std::isfinite(width) || !std::isfinite(height) || std::fabs(width) < 1e-12 || std::fabs(height) < 1e-12 ||
      !std::isfinite(width_offset) || !std::isfinite(height_offset)) {
    return false;
  }
  const bool world = axes >= 6;
  const int a = ProjectionAxis(axes, 0), b = ProjectionAxis(axes, 1);
  const Vec3 world_axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  out.origin = world ? Vec3{} : scope.origin;
  out.u_axis = (world ? world_axes[a] : scope.axis[a]) * (1 / width);
  out.v_axis = (world ? world_axes[b] : scope.axis[b]) * (1 / height);
  out.u0 = width_offset / width;
  out.v0 = height_offset / height;
  return true;
}

void ProjectUV(Geometry& g, const Scope& scope, const UvProjection& p) {
  g.uvs.resize(2 * static_cast<size_t>(g.verts.size()));
  for (uint32_t i = 0; i < g.verts.size(); ++i) {
    Vec3 w = scope.ToWorld(g.verts[i]) - p.origin;
    g.uvs[2 * i] = static_cast<float>(Dot(w, p.u_axis) + p.u0);
    g.uvs[2 * i + 1] = static_cast<float>(Dot(w, p.v_axis) + p.v0);
  }
}

void ScaleUV(Geometry& g, double u, double v) {
  for (size_t i = 0; i + 1 < g.uvs.size(); i += 2) {
    g.uvs[i] = static_cast<float>(g.uvs[i] * u);
    g.uvs[i + 1] = static_cast<float>(g.uvs[i + 1] * v);
  }
}

bool MeasureUV(const Geometry& g, UvExtent& out) {
  out = UvExtent{};
  double weight = 0, sum[2] = {0, 0};
  bool any = false;
  for (const Face& f : g.faces) {
    const float* uv = g.FaceUvs(f);
    if (uv == nullptr) continue;
    const Vec3* p = g.FaceVerts(f);
    for (uint32_t i = 0; i < f.count; ++i) {
      for (int k = 0; k < 2; ++k) {
        const double c = uv[2 * i + k];
        out.lo[k] = any ? std::min(out.lo[k], c) : c;
        out.hi[k] = any ? std::max(out.hi[k], c) : c;
      }
      any = true;
    }
    // Each triangle of the fan: p = p0 + u' dP/du + v' dP/dv.
    for (uint32_t i = 1; i + 1 < f.count; ++i) {
      const Vec3 e1 = p[i] - p[0], e2 = p[i + 1] - p[0];
      const double du1 = uv[2 * i] - uv[0], dv1 = uv[2 * i + 1] - uv[1];
      const double du2 = uv[2 * i + 2] - uv[0], dv2 = uv[2 * i + 3] - uv[1];
      const double det = du1 * dv2 - du2 * dv1, area = 0.5 * Length(Cross(e1, e2));
      if (std::fabs(det) < 1e-12 || area < 1e-12) continue;
      const Vec3 dpdu = (e1 * dv2 - e2 * dv1) * (1 / det), dpdv = (e2 * du1 - e1 * du2) * (1 / det);
      sum[0] += area * Length(dpdu);
      sum[1] += area * Length(dpdv);
      weight += area;
    }
  }
  if (weight <= 0) return false;
  for (int k = 0; k < 2; ++k) out.metres_per[k] = sum[k] / weight;
  return std::isfinite(out.metres_per[0]) && std::isfinite(out.metres_per[1]) && std::isfinite(out.hi[0] - out.lo[0]) &&
         std::isfinite(out.hi[1] - out.lo[1]);
}

void NormalizeUV(Geometry& g, UvNormalize mode, bool per_face) {
  auto normalize = [&](size_t first, size_t count) {
    if (count == 0 || g.uvs.size() < 2 * (first + count)) return;
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (size_t i = first; i < first + count; ++i) {
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], static_cast<double>(g.uvs[2 * i + k]));
        hi[k] = std::max(hi[k], static_cast<double>(g.uvs[2 * i + k]));
      }
    }
    double scale[2] = {hi[0] - lo[0], hi[1] - lo[1]};
    if (mode == UvNormalize::UvUniform) scale[0] = scale[1] = std::max(scale[0], scale[1]);
    const bool touch[2] = {mode != UvNormalize::V, mode != UvNormalize::U};
    for (size_t i = first; i < first + count; ++i) {
      for (int k = 0; k < 2; ++k) {
        // A range of zero is put at 0.
        if (touch[k]) {
          g.uvs[2 * i + k] = static_cast<float>(scale[k] > 1e-12 ? (g.uvs[2 * i + k] - lo[k]) / scale[k] : 0);
        }
      }
    }
  };
  if (!per_face) {
    normalize(0, g.uvs.size() / 2);
    return;
  }
  // A face's vertices are its own (faces share none), so each face's
  // coordinates are its entries.
  for (const Face& f : g.faces) normalize(f.first, f.count);
}

void TranslateUV(Geometry& g, double u, double v) {
  for (size_t i = 0; i + 1 < g.uvs.size(); i += 2) {
    g.uvs[i] = static_cast<float>(g.uvs[i] + u);
    g.uvs[i + 1] = static_cast<float>(g.uvs[i + 1] + v);
  }
}

void RotateUV(Geometry& g, double degrees) {
  const double r = degrees * 3.14159265358979323846 / 180, c = std::cos(r), s = std::sin(r);
  for (size_t i = 0; i + 1 < g.uvs.size(); i += 2) {
    double u = g.uvs[i], v = g.uvs[i + 1];
    g.uvs[i] = static_cast<float>(c * u - s * v);
    g.uvs[i + 1] = static_cast<float>(s * u + c * v);
  }
}

}  // namespace sg::geo
