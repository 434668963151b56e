// Any bytes as a point cloud (the first byte picks PLY, XYZ or PTS): reading
// answers or refuses with a reason, never crashes or reads past its input;
// what it reads is sound (arrays sized to the points, finite coordinates,
// unit normals), and a small cloud written back reads again alike.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "runtime/points/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* kNames[] = {"fuzz.ply", "fuzz.xyz", "fuzz.pts"};
  std::string name = kNames[data[0] % 3];
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  sg::points::PointCloud c;
  std::string error;
  sg::points::CloudLimits limits;
  limits.max_points = 200'000;
  if (!sg::points::ReadPointCloudBytes(bytes, name, c, error, limits)) {
    if (error.empty() || c.size() != 0) __builtin_trap();
    return 0;
  }
  const size_t n = c.size();
  if (n == 0 || (!c.normal.empty() && c.normal.size() != n) || (!c.color.empty() && c.color.size() != n)) __builtin_trap();
  for (const auto& a : c.attributes)
    if (a.values.size() != n) __builtin_trap();
  for (const auto& p : c.xyz)
    for (float v : p)
      if (!std::isfinite(v)) __builtin_trap();
  for (const auto& q : c.normal) {
    double l = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2]);
    if (!(std::abs(l - 1) < 1e-3)) __builtin_trap();
  }
  if (n <= 256) {
    std::string path = (std::filesystem::temp_directory_path() / ("fuzz_points_" + std::to_string(::getpid()) + ".ply")).string();
    if (!sg::points::WritePointCloud(path, c, error)) __builtin_trap();
    sg::points::PointCloud again;
    if (!sg::points::ReadPointCloud(path, again, error) || again.size() != n || again.xyz != c.xyz) __builtin_trap();
    std::filesystem::remove(path);
  }
  return 0;
}
