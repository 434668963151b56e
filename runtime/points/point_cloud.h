// Point clouds: scans as read from PLY (ASCII and binary, either byte order),
// PCD (through PCL, in points_pcd.cpp only), XYZ and PTS; every per-point
// property a file has is kept. Coordinates stay in the file's frame: the
// consumers (segmentation, completion, comparison) do not depend on which axis
// is up, and a cloud written back is where it was read.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sg::points {

using Point = std::array<float, 3>;

struct PointCloud {
  std::vector<Point> xyz;
  // Unit normals, one per point, or empty when the file has none.
  std::vector<Point> normal;
  // sRGB colour, one per point, or empty.
  std::vector<std::array<uint8_t, 3>> color;
  // Every other per-point property, by the file's name for it (a PLY
  // property, a PCD field, a PTS intensity), one value per point.
  struct Attribute {
    std::string name;
    std::vector<double> values;
  };
  std::vector<Attribute> attributes;
  // What the reader noticed and worked around (normals it had to drop).
  std::vector<std::string> warnings;

  size_t size() const { return xyz.size(); }
  bool has_normals() const { return !normal.empty(); }
  const Attribute* Find(const std::string& name) const;
  // A new attribute, or the existing one, sized to the points. Adding one may
  // move the others: a reference from an earlier Add does not outlive it.
  Attribute& Add(const std::string& name);
};

// Limits a reader checks before it allocates; beyond them the file is refused.
struct CloudLimits {
  uint64_t max_points = 50'000'000;
  uint64_t max_bytes = 4ull << 30;
};

// The kinds of file read here, by extension (.ply is also a mesh format:
// IsPointCloudFile opens its header).
enum class CloudFormat { Ply, Pcd, Xyz, Pts, Unknown };
CloudFormat CloudFormatOf(const std::string& path);

// True for .pcd, .xyz and .pts files, and for a PLY whose header declares
// vertices and no faces (a PLY with faces is a mesh).
bool IsPointCloudFile(const std::string& path);

// Reads a point cloud; false with a message naming the file (and the line, or
// line:column, where there is one) when it is missing, malformed, over the
// limits or holds a coordinate that is not finite. Normals that are zero or
// not finite are refused too, since every consumer divides by their length.
bool ReadPointCloud(const std::string& path, PointCloud& out, std::string& error, const CloudLimits& limits = {});

// Reads from memory (the fuzzer's entry point); `name` stands for the file in
// messages and decides the format.
bool ReadPointCloudBytes(const std::string& bytes, const std::string& name, PointCloud& out, std::string& error,
                         const CloudLimits& limits = {});

// Writes binary little-endian PLY with normals, colours and every attribute
// (attributes as double), atomically: a failed write leaves no file.
bool WritePointCloud(const std::string& path, const PointCloud& cloud, std::string& error);

// PCD through PCL (points_pcd.cpp): ASCII, binary and binary_compressed.
bool ReadPcd(const std::string& path, PointCloud& out, std::string& error, const CloudLimits& limits);

// Axis-aligned bounds of the points; the diagonal is 0 for an empty cloud.
struct CloudBounds {
  Point min{0, 0, 0}, max{0, 0, 0};
  double Diagonal() const;
};
CloudBounds BoundsOf(const std::vector<Point>& pts);

}  // namespace sg::points
